"""Greedy task policy on a graph's traversed edges, built from its saved tables.

Training-time evaluation and `graphrl evaluate` build the same policy (from the graph, or
from its saved tables: the same arrays), so a reloaded run re-executes exactly the path its
last evaluation took.
"""

from __future__ import annotations

import numpy as np
import pyarrow as pa

from graphrl import arrow
from graphrl.agents.common import neighbours
from graphrl.agents.common.arrival import ArrivalTracker
from graphrl.agents.common.shortest_paths import cost_to_terminal, edge_cost, reverse_csr
from graphrl.kdtree import kd_tree
from graphrl.tasks.base import Prior

NODE_COORD = "x{}"
# how many nearest nodes `_nearest_with_path` tries when noise left the policy at a node
# with no traversed way on: noise moves the state only a little off the policy's own path,
# so one of its nodes is among the nearest few; the bound keeps the kd-tree query cheap,
# and past it the policy waits (no target) instead of searching the whole graph
NEAREST_WITH_PATH = 32


def graph_tables(graph, value: np.ndarray, value_exp: np.ndarray, path_value: np.ndarray,
                 targets: dict, target_pos: np.ndarray) -> dict[str, pa.Table]:
    n = graph.n_nodes
    nodes = {"node": np.arange(n, dtype=np.int64)}
    for k in range(graph.dim):
        nodes[NODE_COORD.format(k)] = graph.positions[:, k].copy()
    nodes.update(in_goal=np.asarray(graph.in_goal, dtype=bool), value=value[:n],
                 value_exp=value_exp[:n], path_value=path_value[:n])
    live = graph.live_edges()
    edges = edge_columns(graph, live)
    edges["n_visits"] = np.asarray(graph.n_visits, dtype=np.int64)[live]
    tgt = {NODE_COORD.format(k): target_pos[:, k].copy() for k in range(graph.dim)}
    tgt.update(targets)
    # keys are the file stems a run directory stores them under
    return {"graph_nodes": arrow.table(nodes), "graph_edges": arrow.table(edges),
            "graph_targets": arrow.table(tgt)}


def edge_columns(graph, live: np.ndarray) -> dict[str, np.ndarray]:
    """The `live` edges' ends, rewards and visited flags: the policy's edge columns."""
    return {"src": np.asarray(graph.src, dtype=np.int64)[live],
            "dst": np.asarray(graph.dst, dtype=np.int64)[live],
            "reward": np.asarray(graph.reward, dtype=np.float64)[live],
            "visited": np.asarray(graph.visited, dtype=bool)[live]}


class GreedyGraphPolicy:
    """Best known path to the goal over visited edges only (no learning, no optimism)."""

    def __init__(self, positions: np.ndarray, in_goal: np.ndarray, src: np.ndarray,
                 dst: np.ndarray, reward: np.ndarray, prior: Prior) -> None:
        self.positions = positions
        self.prior = prior
        goals = np.flatnonzero(in_goal)
        reverse = reverse_csr(src, dst, edge_cost(reward), len(positions))
        dist, self.next_node = cost_to_terminal(reverse, goals, with_next=True)
        self.values = -dist
        self.values[goals] = 0.0  # +0, not the -0 of -dist
        self._tree = None  # a kd-tree, built only for a near-tie (see node_of)
        # arriving within δ of the node it steered to counts as being at that node, as it
        # does for the learning agent; otherwise the nearest node is where the policy is
        self._at = ArrivalTracker(positions, prior.controller.delta, self.node_of,
                                  distance=prior.distance)

    @classmethod
    def from_tables(cls, tables: dict[str, pa.Table], prior: Prior) -> GreedyGraphPolicy:
        nodes, edges = tables["graph_nodes"], tables["graph_edges"]
        col = arrow.values
        pos = np.column_stack([col(nodes[NODE_COORD.format(k)]) for k in range(prior.dim)])
        visited = col(edges["visited"])
        return cls(pos, col(nodes["in_goal"]), col(edges["src"])[visited],
                   col(edges["dst"])[visited], col(edges["reward"])[visited], prior)

    @classmethod
    def from_graph(cls, graph, prior: Prior) -> GreedyGraphPolicy:
        """The policy `from_tables` builds from this graph's tables, without building them
        (training evaluates it often; the tables also hold every planner's values)."""
        e = edge_columns(graph, graph.live_edges())
        visited = e["visited"]
        return cls(graph.positions.copy(), np.asarray(graph.in_goal, dtype=bool),
                   e["src"][visited], e["dst"][visited], e["reward"][visited], prior)

    def node_of(self, state: np.ndarray) -> int:
        """The nearest node, as the kd-tree answers (a compiled scan unless a near-tie)."""
        state = np.asarray(state, dtype=float)
        idx, ambiguous = neighbours.k_nearest(self.positions, state[None], 1)
        if ambiguous:
            return int(self._kd().query(state)[1])
        return int(idx[0, 0])

    def _kd(self):
        if self._tree is None:
            self._tree = kd_tree(self.positions)
        return self._tree

    def reset(self) -> None:
        self._at.aim(None)

    def act(self, state: np.ndarray) -> np.ndarray | None:
        """Next target state, or None when no traversed path leads to the goal."""
        delta = self.prior.controller.delta
        node = self._at.where(state)
        nxt = int(self.next_node[node])
        if nxt < 0 and self.values[node] == 0.0 and not bool(self.prior.in_goal(state)):
            # at a goal node but short of the goal region (noise stopped the controller
            # within δ of it, outside): the node itself counts as reached for the
            # controller, so step 2δ from here through it, into the region
            self._at.aim(None)
            away = self.positions[node] - state
            return state + away / max(float(np.linalg.norm(away)), 1e-12) * 2 * delta
        if nxt < 0:
            # noise pushed the state next to a node with no traversed way on: head for the
            # nearest node that has one (never happens on a deterministic task, where the
            # policy only visits nodes of its own path)
            nxt = self._nearest_with_path(state)
        self._at.aim(None if nxt < 0 else nxt)
        return None if nxt < 0 else self.positions[nxt]

    def _nearest_with_path(self, state: np.ndarray) -> int:
        """The nearest node with a path on that is farther than δ (so steering there
        moves), among the `NEAREST_WITH_PATH` nearest; -1 when none of them qualifies."""
        k = min(NEAREST_WITH_PATH, len(self.positions))
        state = np.asarray(state, dtype=float)
        idx, ambiguous = neighbours.k_nearest(self.positions, state[None], k)
        idx = self._kd().query(state, k=k)[1] if ambiguous else idx[0]
        for i in np.atleast_1d(idx):
            if np.isfinite(self.values[i]) and self.prior.distance(
                    state, self.positions[i]) > self.prior.controller.delta:
                return int(i)
        return -1
