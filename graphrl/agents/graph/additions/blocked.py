"""Additions for moves the controller could not make at all (blocked at once, e.g. an arm
pressed against an obstacle): an attempt is knowledge, so the exploration looks elsewhere.

* BlockedCones (§4.1, §4.3): from nodes near where a move stopped dead, every move into a
  cone around the blocked direction is dropped: candidates, items of Q and untried edges.
  An obstacle that stops a move dead stops every move into it from nearby states, and the
  blocked directions there form (locally) a half-space around the one observed.
* DeadEndVariance (§4.2): the targets of such moves count as known states, so var_σ of
  candidates there is low (not novel).

Both learn from one event, `blocked(origin, target)`: a move that left the agent within δ
of where it started.

* Contact cones (`contact_angle`, BlockedCones.stopped): a move stopped part way by contact
  rules out, from nodes near where it started, the moves into the same cone that go past
  where it stopped (their projection on its direction longer than its progress), and
  nothing shorter. The obstacle it met lies, locally, beyond a plane at that distance.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from graphrl.agents.common import neighbours
from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.graph.additions.params import BlockedConeParams
from graphrl.agents.graph.exploration import local_gp
from graphrl.agents.graph.hooks import Addition, MoveOutcome
from graphrl.agents.graph.planners import GraphPlanners
from graphrl.agents.graph.queue import ExplorationQueue
from graphrl.kdtree import kd_tree
from graphrl.tasks.norms import axis_norms

# below this length a step has no direction (guards the division that normalises it)
MIN_STEP_LENGTH = 1e-12


def _unit(step: np.ndarray) -> np.ndarray:
    return step / max(float(np.linalg.norm(step)), MIN_STEP_LENGTH)


class BlockedCones(Addition):
    def __init__(self, graph: StateGraph, queue: ExplorationQueue, planners: GraphPlanners,
                 radius: float, angle_deg: float, contact_angle_deg: float | None = None) -> None:
        self.graph, self.queue, self.planners = graph, queue, planners
        self.radius, self.angle_deg = radius, angle_deg
        # the cone of a move stopped part way (None: such moves teach nothing)
        self.contact_angle_deg = contact_angle_deg
        dim = graph.dim
        self.blocked_from = np.zeros((0, dim))  # where a move was blocked at once
        self.blocked_dir = np.zeros((0, dim))   # ... and its unit direction
        # ... and how far along it the move got: 0 for a move blocked at once, its
        # progress for one stopped part way (contact_cones)
        self.blocked_reach = np.zeros(0)
        self._tree = None  # a cKDTree
        self.recorded = 0  # blocked moves seen
        self.pruned = 0    # Q items and untried edges dropped

    @classmethod
    def build(cls, agent: Any, params: BlockedConeParams) -> Addition:
        return cls(agent.graph, agent.queue, agent.planners, params.radius, params.angle,
                   params.contact_angle)

    # hooks: the candidates of §4.1, Q's items and untried edges, a move's outcome
    def keep_candidates(self, here: np.ndarray, candidates: np.ndarray, keep: np.ndarray,
                        fallback: bool) -> np.ndarray:
        # at a node where nothing known leads anywhere (`fallback`) and every candidate is
        # in a cone, they stay: the agent would otherwise press into the same obstacle
        free = keep & ~self.in_cone(here, candidates)
        return free if free.any() or not fallback else keep

    def candidates_queued(self, x: int) -> None:
        self.prune(x)

    def move_outcome(self, o: MoveOutcome) -> None:
        if o.blocked:
            self.blocked(o.origin, o.target)
        elif o.short and self.contact_angle_deg is not None:
            self.stopped(o.origin, o.target, o.reached)

    def blocked(self, origin: np.ndarray, target: np.ndarray) -> None:
        self._record(origin, _unit(target - origin), 0.0)

    def stopped(self, origin: np.ndarray, target: np.ndarray, reached: np.ndarray) -> None:
        """Contact cones: the move from origin to target stopped part way, at `reached`."""
        direction = _unit(target - origin)
        self._record(origin, direction, float((reached - origin) @ direction))

    def _record(self, origin: np.ndarray, direction: np.ndarray, reach: float) -> None:
        self.blocked_from = np.vstack([self.blocked_from, origin[None]])
        self.blocked_dir = np.vstack([self.blocked_dir, direction[None]])
        self.blocked_reach = np.append(self.blocked_reach, reach)
        self.recorded += 1

    def in_cone(self, origin: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Whether moving from `origin` to each target repeats a move seen blocked at once,
        or goes past where a move into the same cone stopped (contact cones)."""
        blocked = np.zeros(len(targets), dtype=bool)
        if not len(self.blocked_from) or not len(targets):
            return blocked
        near = self._near(origin)
        if not len(near):
            return blocked
        step = targets - origin
        length = axis_norms(step, axis=1, keepdims=True)
        cos = (step / np.maximum(length, MIN_STEP_LENGTH)) @ self.blocked_dir[near].T
        reach = self.blocked_reach[near]
        if not reach.any():  # only moves blocked at once: every length in the cone
            return (cos > np.cos(np.radians(self.angle_deg))).any(axis=1)
        # a move stopped part way: its own cone, and only the moves that go past its stop
        inside = cos > np.where(reach > 0.0, np.cos(np.radians(self.contact_angle_deg)),
                                np.cos(np.radians(self.angle_deg)))
        return (inside & (step @ self.blocked_dir[near].T > reach)).any(axis=1)

    def _near(self, origin: np.ndarray) -> np.ndarray:
        """The blocked moves that started within the radius of `origin`, by a compiled scan
        (a new one is recorded between most queries, and each would rebuild a kd-tree);
        the kd-tree decides only where a point lies on the sphere within rounding."""
        near, ambiguous = neighbours.within(self.blocked_from, np.asarray(origin, dtype=float),
                                            float(self.radius))
        if ambiguous:
            if self._tree is None or self._tree.n != len(self.blocked_from):
                self._tree = kd_tree(self.blocked_from)
            return np.asarray(sorted(self._tree.query_ball_point(origin, self.radius)),
                              dtype=np.int64)
        return near

    def prune(self, x: int) -> None:
        """Drop the untried moves from x into a direction seen blocked at once nearby:
        exploration targets leave Q, optimistic edges leave the graph (as if tried)."""
        if not len(self.blocked_from):
            return
        g, q = self.graph, self.queue
        here = g.positions[x]
        ids = q.live_items(x)
        if len(ids):
            # a node item's target is its own position, an edge item's the edge's end
            pos = q.pos[ids].copy()
            ends = q.item_ends(ids, g.arrays.dst)
            pos[ends >= 0] = g.positions[ends[ends >= 0]]
            dead = ids[self.in_cone(here, pos)]
            if len(dead):
                q.deactivate(dead)
                self.pruned += len(dead)
        # x's successors over untried edges, in the order of g.succ[x] (its out-list)
        out = g.arrays.edges_of(x, "out")
        untried = g.arrays.dst[out[~g.arrays.out_visited(out)]].tolist()
        if untried:
            dead_ends = np.array(untried)[self.in_cone(here, g.positions[untried])].tolist()
            g.remove_edges(x, dead_ends)
            self.planners.edges_changed([x] * len(dead_ends), dead_ends, visited=False)
            self.pruned += len(dead_ends)


class DeadEndVariance(Addition):
    """var_σ given the nearest dead ends (targets of moves blocked at once)."""

    def __init__(self, dim: int, beta: float, gp_neighbours: int, gp_noise: float) -> None:
        self.beta, self.gp_neighbours, self.gp_noise = beta, gp_neighbours, gp_noise
        self.dead_ends = np.zeros((0, dim))
        self._tree = None  # a cKDTree
        self.lowered = 0  # batches whose variance this rule bounded

    @classmethod
    def build(cls, agent: Any, params: Any) -> Addition:
        p = agent.p
        return cls(agent.prior.dim, p.beta, p.gp_neighbours, p.gp_noise)

    def move_outcome(self, o: MoveOutcome) -> None:
        if o.blocked:
            self.blocked(o.origin, o.target)

    def blocked(self, origin: np.ndarray, target: np.ndarray) -> None:
        del origin  # only the target is a dead end
        self.dead_ends = np.vstack([self.dead_ends, target[None]])

    def variance(self, points: np.ndarray, in_goal: np.ndarray,
                 var: np.ndarray) -> np.ndarray:
        if not len(self.dead_ends):
            return var
        self.lowered += 1
        return np.minimum(var, self.dead_end_variance(points))

    def dead_end_variance(self, points: np.ndarray) -> np.ndarray:
        """GP variance at each point given the nearest dead ends (a variance-only local GP)."""
        if self._tree is None or self._tree.n != len(self.dead_ends):
            self._tree = kd_tree(self.dead_ends)
        k = min(self.gp_neighbours, len(self.dead_ends))
        # the kd-tree, not a compiled scan: a move blocked again repeats its dead end, and
        # the order of those exact ties (the tree's) orders the GP's training points
        _, idx = self._tree.query(points, k=k)
        train = self.dead_ends[np.asarray(idx).reshape(len(points), k)]
        zeros = np.zeros(train.shape[:2])
        return local_gp(points, train, zeros, np.zeros(len(points)), zeros, self.beta,
                        self.gp_noise).var
