"""Greedy search on uniformly sampled nodes: the paper's "Uniform" baseline (Sec. 5.1).

`n_nodes` states are drawn once, uniformly in the box, plus the start node and goal nodes
(below); every pair within `radius` is joined both ways by the local controller, with the
optimistic reward -planned time until the edge is traversed, then the running mean of its
observed rewards (`StateGraph.observe_edge`, as the graph agent does). The agent always
follows its current best path to a goal node (shortest path over current estimates, goal
nodes terminal), recomputed after every step. A blocked edge is replaced exactly as in the
graph agent (Algorithm 1, lines 16-18): if the reached state is farther than δ from the
target node, the edge is deleted, a node is inserted at the reached state with the
traversed edge to it, and the new node is joined to its neighbours within the radius.

Goal nodes: sampled nodes inside the goal region, and (the goal location is part of the
prior, as the graph agent's goal bias uses it) for every node within `radius` of the goal
the nearest goal state inside the box, placed δ inside the region so arriving within δ of
it is arriving in the goal. Without them a small goal region could hold no sample, and the
agent would have nowhere to go. With an unknown goal, only visited states can be tested.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyarrow as pa

from graphrl.agents.common.idle import MAX_IDLE_STEPS, count_idle
from graphrl.agents.common.policy import GreedyGraphPolicy, graph_tables
from graphrl.agents.common.shortest_paths import (
    ZERO_COST,
    cost_to_terminal,
    edge_cost,
    reverse_csr,
)
from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.common.stats import EpisodeStats, EpisodeTally
from graphrl.kdtree import kd_tree
from graphrl.params import at_least, positive
from graphrl.tasks.base import EnvironmentInterface, Prior, Transition


@dataclass(frozen=True)
class UniformParams:
    """Values and reasons: graphrl/conf/agent/uniform_*.yaml (this is also their schema)."""

    name: str        # the curve's label
    n_nodes: int     # states drawn uniformly in the box
    radius: float    # nodes closer than this are joined both ways
    kind: str = "uniform"

    def __post_init__(self) -> None:
        at_least(self, "n_nodes", 1)
        positive(self, "radius")


class _ShortestPaths:
    """Best cost-to-goal over the graph's live edges, by Dijkstra whenever an edge changed.

    The reverse CSR matrix is rebuilt only when edges are added or deleted; a reward update
    (the common case) writes one entry of its data array in place. `slot[e]` is where edge
    e's cost sits in that array. An update that leaves the entry as it was (an edge
    traversed again from the same state: 92 % of the steps of `uniform_1000` on the maze,
    seed 0) keeps the last solution, which Dijkstra would return again.
    """

    def __init__(self, graph: StateGraph) -> None:
        self.g = graph
        self.dirty = True
        self._solution: tuple[np.ndarray, np.ndarray] | None = None

    def structure_changed(self) -> None:
        self.dirty = True
        self._solution = None

    def reward_changed(self, e: int) -> None:
        if not self.dirty:
            cost = max(-self.g.reward[e], ZERO_COST)
            if self.matrix.data[self.slot[e]] != cost:
                self.matrix.data[self.slot[e]] = cost
                self._solution = None

    def _rebuild(self) -> None:
        g = self.g
        live = g.live_edges()
        src = np.asarray(g.src, dtype=np.int64)[live]
        dst = np.asarray(g.dst, dtype=np.int64)[live]
        # build with the edge ids as data to learn where each edge lands in CSR order
        # (one live edge per (src, dst) pair, so no entries are summed)
        tagged = reverse_csr(src, dst, live + 1.0, g.n_nodes)
        self.slot = np.full(len(g.src), -1, dtype=np.int64)
        self.slot[tagged.data.astype(np.int64) - 1] = np.arange(len(tagged.data))
        cost = edge_cost(np.asarray(g.reward, dtype=float))
        tagged.data = cost[tagged.data.astype(np.int64) - 1]
        self.matrix = tagged
        self.dirty = False

    def solve(self) -> tuple[np.ndarray, np.ndarray]:
        """(cost-to-goal, next node on the best path; -1 at goals and unreachable nodes)."""
        if self.dirty:
            self._rebuild()
        if self._solution is None:
            goals = np.flatnonzero(np.asarray(self.g.in_goal, dtype=bool))
            self._solution = cost_to_terminal(self.matrix, goals, with_next=True)
        return self._solution


class UniformGraphAgent:
    name = "uniform"

    def __init__(self, prior: Prior, params: UniformParams, rng: np.random.Generator) -> None:
        self.prior, self.p, self.rng = prior, params, rng
        self.controller = prior.controller
        d = prior.dim
        self.graph = StateGraph(d, capacity=max(16, 2 * params.n_nodes))
        samples = rng.uniform(prior.lo, prior.hi, size=(params.n_nodes, d))
        points = np.vstack([prior.start[None], samples])
        if prior.goal_known:
            points = np.vstack([points, self._goal_points(points)])
        in_goal = (np.asarray(prior.in_goal(points), dtype=bool) if prior.goal_known
                   else np.zeros(len(points), dtype=bool))
        for x, g in zip(points, in_goal, strict=True):
            self.graph.add_node(x, bool(g))
        self._connect_all()
        self.paths = _ShortestPaths(self.graph)
        self.episode = 0
        self.training_time = 0.0

    def _goal_points(self, points: np.ndarray) -> np.ndarray:
        near = points[self.prior.goal.distance(points) <= self.p.radius]
        near = near[~np.asarray(self.prior.in_goal(near), dtype=bool)]
        if not len(near):
            return np.zeros((0, self.prior.dim))
        proj = self.prior.goal.nearest_point(near, margin=self.controller.delta)
        ok = self.prior.in_box(proj) & np.asarray(self.prior.in_goal(proj), dtype=bool)
        return proj[ok]

    def _connect_all(self) -> None:
        g = self.graph
        pairs = kd_tree(g.positions).query_pairs(self.p.radius, output_type="ndarray")
        pairs = pairs[np.lexsort((pairs[:, 1], pairs[:, 0]))]  # a fixed order, run to run
        dist = self.prior.distance(g.positions[pairs[:, 0]], g.positions[pairs[:, 1]])
        r_hat = -dist / self.prior.v_max
        # (i, j) then (j, i) for each pair in order: the pairs of one i, one batch
        firsts = pairs[:, 0]
        starts = np.flatnonzero(np.r_[True, firsts[1:] != firsts[:-1]])[: len(pairs)]
        for a, b in zip(starts, [*starts[1:], len(pairs)][: len(starts)], strict=True):
            g.add_edge_pairs(int(firsts[a]), pairs[a:b, 1].tolist(), r_hat[a:b],
                             visited=False)
        # a node with no neighbour in the radius (the start, in a sparse sample) still
        # gets its nearest node, so no sampled state is cut off from the start
        for i in range(g.n_nodes):
            if not g.succ[i] and g.n_nodes > 1:
                _, idx = g.k_nearest(g.positions[i][None], 2)
                j = int(idx[0, 1])
                self._link(i, j)

    def _link(self, i: int, j: int) -> None:
        g = self.graph
        r = -float(self.controller.planned_duration(g.positions[i], g.positions[j]))
        for a, b in ((i, j), (j, i)):
            if g.edge_id(a, b) is None:
                g.add_edge(a, b, r, visited=False)

    # the episode -------------------------------------------------------------------------
    def next_target(self, x: int, state: np.ndarray) -> tuple[np.ndarray, int | None]:
        """The next node on the best path, or (no path) the nearest goal state."""
        _, nxt = self.paths.solve()
        j = int(nxt[x])
        if j >= 0:
            return self.graph.positions[j], j
        if self.graph.in_goal[x]:
            # at a goal node but δ short of the region (only for nodes on its boundary)
            return self.prior.goal.nearest_point(state, margin=self.controller.delta), None
        if self.prior.goal_known:
            # no goal node reachable: head straight for the goal (what V̂ promises)
            goal = self.prior.goal.nearest_point(state, margin=self.controller.delta)
            return np.clip(goal, self.prior.lo, self.prior.hi), None
        # unknown goal and no path: try a random neighbour (or any node)
        succ = sorted(self.graph.succ[x]) or list(range(self.graph.n_nodes))
        j = int(succ[self.rng.integers(len(succ))])
        return self.graph.positions[j], j

    def train_episode(self, env: EnvironmentInterface, max_episode_time: float,
                      time_left: float) -> EpisodeStats:
        state = env.reset()
        x = 0  # the start node
        tally = EpisodeTally()
        idle = 0
        while (not bool(self.prior.in_goal(state)) and tally.duration < max_episode_time
               and tally.duration < time_left and idle <= MAX_IDLE_STEPS):
            target, node = self.next_target(x, state)
            tr = env.execute(self.controller, target)
            x = self.incorporate(x, node, target, tr)
            state = tr.state
            idle = count_idle(idle, tr.duration)
            tally.add(tr)
        self.episode += 1
        self.training_time += tally.duration
        return tally.stats(self.prior.in_goal(state))

    def incorporate(self, x: int, node: int | None, target: np.ndarray,
                    tr: Transition) -> int:
        """Edge update, or edge replacement when the target node was not reached."""
        g = self.graph
        delta = self.controller.delta
        reached = tr.state
        arrived_in_goal = bool(self.prior.in_goal(reached))
        if node is not None:
            if self.prior.distance(g.positions[node], reached) <= delta:
                self._update_edge(x, node, tr.reward)
                if g.in_goal[node] or not arrived_in_goal:
                    return node
                # in the goal, δ-close to a node outside it (noise, or an unknown goal):
                # the goal state itself becomes a node below, so the goal has a node
            elif g.edge_id(x, node) is not None:  # the controller cannot complete this edge
                g.remove_edge(x, node)
                self.paths.structure_changed()
        near, dist = g.nearest(reached)
        if dist <= delta and (g.in_goal[near] or not arrived_in_goal):
            if near != x:  # the reached state is a node we already have
                self._update_edge(x, near, tr.reward)
            return near
        new = self._insert_node(reached, came_from=x)
        self._update_edge(x, new, tr.reward)
        return new

    def _update_edge(self, x: int, y: int, reward: float) -> None:
        g = self.graph
        e = g.edge_id(x, y)
        if e is None:
            g.add_edge(x, y, reward, visited=True)
            self.paths.structure_changed()
        else:
            g.observe_edge(e, reward)
            self.paths.reward_changed(e)

    def _insert_node(self, x_new: np.ndarray, came_from: int) -> int:
        """A reached state becomes a node with optimistic edges to and from its neighbours
        (and the node it came from, so it is never a dead end)."""
        g = self.graph
        # with an unknown goal a visited state may be tested: it is where the agent is
        i = g.add_node(x_new, bool(self.prior.in_goal(x_new)))
        near = set(g.within(x_new, self.p.radius)) | {came_from}
        for j in sorted(near - {i}):
            self._link(i, j)
        self.paths.structure_changed()
        return i

    # outputs -----------------------------------------------------------------------------
    def greedy_policy(self) -> GreedyGraphPolicy:
        return GreedyGraphPolicy.from_tables(self.tables(), self.prior)

    def size(self) -> tuple[int, int]:
        return self.graph.n_nodes, self.graph.n_edges

    def tables(self) -> dict[str, pa.Table]:
        dist, _ = self.paths.solve()
        value = -dist
        d = self.prior.dim
        return graph_tables(self.graph, value=value, value_exp=value,
                            path_value=np.full(self.graph.n_nodes, np.nan),
                            targets={}, target_pos=np.zeros((0, d)))
