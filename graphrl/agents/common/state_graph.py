"""The adaptive state graph: visited states (nodes) joined by local-controller edges."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from graphrl.agents.common.edge_arrays import EdgeArrays


class StateGraph:
    """Nodes with coordinates, directed edges with a reward estimate and a visited flag.

    Adjacency is kept as per-node dicts (O(1) edge lookup while the graph grows) and
    mirrored, with each edge's cost (-reward) and visited flag, in `arrays` (an
    `EdgeArrays`, the same edges in the same order) for the compiled planners; the kd-tree
    over node coordinates is rebuilt lazily, only when a query follows an insertion.
    """

    def __init__(self, dim: int, capacity: int = 1024) -> None:
        self.dim = dim
        self._pos = np.empty((capacity, dim))
        self.n_nodes = 0
        self.in_goal: list[bool] = []
        self.succ: list[dict[int, int]] = []  # node -> {successor: edge id}
        self.pred: list[dict[int, int]] = []  # node -> {predecessor: edge id}
        # the same adjacency in arrays, edge ids shared: what the planners walk
        self.arrays = EdgeArrays(capacity)
        self.src: list[int] = []
        self.dst: list[int] = []
        self.reward: list[float] = []
        self.visited: list[bool] = []
        self.n_visits: list[int] = []
        self.alive: list[bool] = []
        self.n_edges = 0
        self._tree: cKDTree | None = None

    @property
    def positions(self) -> np.ndarray:
        return self._pos[: self.n_nodes]

    def add_node(self, x: np.ndarray, in_goal: bool) -> int:
        if self.n_nodes == len(self._pos):
            self._pos = np.concatenate([self._pos, np.empty_like(self._pos)])
        self._pos[self.n_nodes] = x
        self.n_nodes += 1
        self.in_goal.append(bool(in_goal))
        self.succ.append({})
        self.pred.append({})
        self.arrays.add_node(bool(in_goal))
        self._tree = None
        return self.n_nodes - 1

    def edge_id(self, i: int, j: int) -> int | None:
        return self.succ[i].get(j)

    def add_edge(self, i: int, j: int, reward: float, visited: bool) -> int:
        eid = len(self.src)
        self.src.append(i)
        self.dst.append(j)
        self.reward.append(float(reward))
        self.visited.append(bool(visited))
        self.n_visits.append(int(visited))
        self.alive.append(True)
        self.succ[i][j] = eid
        self.pred[j][i] = eid
        self.arrays.add_edge(i, j, -self.reward[eid], self.visited[eid])
        self.n_edges += 1
        return eid

    def remove_edge(self, i: int, j: int) -> None:
        eid = self.succ[i].pop(j)
        del self.pred[j][i]
        self.arrays.remove_edge(eid)
        self.alive[eid] = False
        self.n_edges -= 1

    def observe_edge(self, eid: int, reward: float) -> None:
        """update_edge: replace the optimistic estimate by the running mean of observations."""
        if self.visited[eid]:
            n = self.n_visits[eid]
            self.reward[eid] += (reward - self.reward[eid]) / (n + 1)
        else:
            self.reward[eid] = float(reward)
            self.visited[eid] = True
        self.n_visits[eid] += 1
        self.arrays.set_cost(eid, -self.reward[eid])
        self.arrays.set_visited(eid)

    def _kdtree(self) -> cKDTree:
        if self._tree is None:
            self._tree = cKDTree(self.positions)
        return self._tree

    def within(self, x: np.ndarray, radius: float) -> list[int]:
        return sorted(self._kdtree().query_ball_point(x, radius))

    def nearest(self, x: np.ndarray) -> tuple[int, float]:
        d, i = self._kdtree().query(x)
        return int(i), float(d)

    def k_nearest(self, points: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        k = min(k, self.n_nodes)
        d, i = self._kdtree().query(points, k=k)
        return np.asarray(d).reshape(len(points), k), np.asarray(i).reshape(len(points), k)

    def live_edges(self) -> np.ndarray:
        return np.flatnonzero(np.asarray(self.alive, dtype=bool))
