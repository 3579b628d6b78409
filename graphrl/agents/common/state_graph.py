"""The adaptive state graph: visited states (nodes) joined by local-controller edges."""

from __future__ import annotations

import math

import numpy as np

from graphrl.agents.common import neighbours
from graphrl.agents.common.edge_arrays import EdgeArrays
from graphrl.kdtree import kd_tree


class _EdgeEnds(list):
    """Edge id -> node (the sources or the destinations): a plain list to Python, and to
    numpy the same ints read from the `EdgeArrays` mirror.

    ``np.asarray`` of a list converts it element by element: milliseconds per call at 10^5
    edges, which callers pay every step. `EdgeArrays` stores the same endpoints by the same
    edge ids (never removed or reused), so the array is a copy of its row.
    """

    def __init__(self, arrays: EdgeArrays, row: str) -> None:
        super().__init__()
        self._arrays, self._row = arrays, row

    def __array__(self, dtype=None, copy=None) -> np.ndarray:
        ends = getattr(self._arrays, self._row)
        if len(ends) != len(self):  # never expected: then the list itself decides
            return np.array(list(self), dtype=dtype)
        return ends.astype(np.int64 if dtype is None else dtype, copy=True)


class StateGraph:
    """Nodes with coordinates, directed edges with a reward estimate and a visited flag.

    Adjacency is kept as per-node dicts (O(1) edge lookup while the graph grows) and
    mirrored, with each edge's cost (-reward) and visited flag, in `arrays` (an
    `EdgeArrays`, the same edges in the same order) for the compiled planners. Node queries
    scan the coordinates in compiled code; a kd-tree is built (lazily, once per insertion at
    most) only for the rare query whose answer hangs on a near-tie.
    """

    def __init__(self, dim: int, capacity: int = 1024) -> None:
        self.dim = dim
        self._pos = np.empty((capacity, dim))
        self.n_nodes = 0
        self.positions: np.ndarray = self._pos[:0]
        self.in_goal: list[bool] = []
        # the goal nodes' ids, ascending: the best return is read at them every step
        self.goal_ids = np.zeros(0, dtype=np.int64)
        self.succ: list[dict[int, int]] = []  # node -> {successor: edge id}
        self.pred: list[dict[int, int]] = []  # node -> {predecessor: edge id}
        # the same adjacency in arrays, edge ids shared: what the planners walk
        self.arrays = EdgeArrays(capacity)
        self.src: list[int] = _EdgeEnds(self.arrays, "src")
        self.dst: list[int] = _EdgeEnds(self.arrays, "dst")
        self.reward: list[float] = []
        self.visited: list[bool] = []
        self.n_visits: list[int] = []
        self.alive: list[bool] = []
        self.n_edges = 0
        self._tree = None  # a cKDTree, built only for a near-tie (see below)

    def add_node(self, x: np.ndarray, in_goal: bool) -> int:
        if self.n_nodes == len(self._pos):
            self._pos = np.concatenate([self._pos, np.empty_like(self._pos)])
        self._pos[self.n_nodes] = x
        self.n_nodes += 1
        # the nodes' coordinates, a view kept current here: read a dozen times a step
        self.positions = self._pos[: self.n_nodes]
        self.in_goal.append(bool(in_goal))
        if in_goal:
            self.goal_ids = np.append(self.goal_ids, self.n_nodes - 1)
        self.succ.append({})
        self.pred.append({})
        self.arrays.add_node(bool(in_goal))
        self._tree = None
        return self.n_nodes - 1

    def edge_id(self, i: int, j: int) -> int | None:
        return self.succ[i].get(j)

    def add_edge(self, i: int, j: int, reward: float, visited: bool) -> int:
        return self._add_edges([i], [j], [reward], visited)[0]

    def add_edge_pairs(self, i: int, js: list[int], rewards: np.ndarray,
                       visited: bool) -> list[int]:
        """`add_edge(i, j, r)` then `add_edge(j, i, r)` for each j and its reward r, in
        that order (the same ids, lists and arrays), in one batch; returns the edge ids."""
        us = [a for j in js for a in (i, j)]
        vs = [b for j in js for b in (j, i)]
        return self._add_edges(us, vs, [float(r) for r in rewards for _ in (0, 1)], visited)

    def _add_edges(self, us: list[int], vs: list[int], rewards: list[float],
                   visited: bool) -> list[int]:
        m = len(us)
        if not m:
            return []
        eid = len(self.src)
        ids = list(range(eid, eid + m))
        rewards = [float(r) for r in rewards]
        self.src.extend(us)
        self.dst.extend(vs)
        self.reward.extend(rewards)
        self.visited.extend([bool(visited)] * m)
        self.n_visits.extend([int(visited)] * m)
        self.alive.extend([True] * m)
        for u, v, e in zip(us, vs, ids, strict=True):
            self.succ[u][v] = e
            self.pred[v][u] = e
        self.arrays.add_edges(np.array(us, dtype=np.int64), np.array(vs, dtype=np.int64),
                              -np.array(rewards), bool(visited))
        self.n_edges += m
        return ids

    def remove_edge(self, i: int, j: int) -> None:
        self.remove_edges(i, [j])

    def remove_edges(self, i: int, js: list[int]) -> None:
        """Remove the edges i -> j for each j in turn (the arrays' part in one call)."""
        eids = [self.succ[i].pop(j) for j in js]
        for j in js:
            del self.pred[j][i]
        self.arrays.remove_edges(np.array(eids, dtype=np.int64))
        for e in eids:
            self.alive[e] = False
        self.n_edges -= len(eids)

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

    def _kdtree(self):
        if self._tree is None:
            self._tree = kd_tree(self.positions)
        return self._tree

    # The queries scan all nodes in compiled code (`neighbours`), which answers as the
    # kd-tree does unless a near-tie makes the answer hang on the last bit of a distance;
    # only then is the kd-tree built and asked (see graphrl/agents/common/neighbours.py).
    def within(self, x: np.ndarray, radius: float) -> list[int]:
        idx, ambiguous = neighbours.within(self.positions, np.asarray(x, dtype=float),
                                           float(radius))
        if ambiguous:
            return sorted(self._kdtree().query_ball_point(x, radius))
        return idx.tolist()

    def nearest(self, x: np.ndarray) -> tuple[int, float]:
        x = np.asarray(x, dtype=float)
        idx, ambiguous = neighbours.k_nearest(self.positions, x[None], 1)
        if ambiguous:
            d, i = self._kdtree().query(x)
            return int(i), float(d)
        i = int(idx[0, 0])
        # cKDTree's distance is the square root of the same sum of squared differences
        return i, math.sqrt(float(neighbours.sq_dist(self.positions[i:i + 1], x)[0]))

    def k_nearest_ids(self, points: np.ndarray, k: int) -> np.ndarray:
        """The indices of `k_nearest`, without their distances."""
        k = min(k, self.n_nodes)
        points = np.asarray(points, dtype=float)
        idx, ambiguous = neighbours.k_nearest(self.positions, points, k)
        if ambiguous:
            _, i = self._kdtree().query(points, k=k)
            return np.asarray(i).reshape(len(points), k)
        return idx

    def k_nearest(self, points: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
        k = min(k, self.n_nodes)
        points = np.asarray(points, dtype=float)
        idx, ambiguous = neighbours.k_nearest(self.positions, points, k)
        if ambiguous:
            d, i = self._kdtree().query(points, k=k)
            return np.asarray(d).reshape(len(points), k), np.asarray(i).reshape(len(points), k)
        diff = self.positions[idx] - points[:, None, :]
        # the kd-tree's distances: square roots of the sums of squared differences, in
        # coordinate order (the same floats, see neighbours.py)
        sq = diff[..., 0] * diff[..., 0]
        for j in range(1, self.dim):
            sq = sq + diff[..., j] * diff[..., j]
        return np.sqrt(sq), idx

    def live_edges(self) -> np.ndarray:
        return np.flatnonzero(np.asarray(self.alive, dtype=bool))
