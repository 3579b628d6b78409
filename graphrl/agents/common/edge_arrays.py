"""A directed graph's adjacency in flat arrays, for compiled code to walk.

Edges get ids in creation order and keep them; a removed edge stays in the per-edge arrays
(its id is never reused) but leaves its endpoints' lists.  Every node has a list of its
out-edges and one of its in-edges, both in insertion order, so a node's edges are
enumerated in the same order as the insertion-ordered dicts they mirror.

Each list is a contiguous block of a pool (CSR-like, but growable): the block holds the
neighbour, the flags and the cost of every edge inline, so a scan over a node's edges --
the planners' inner loop -- reads memory sequentially instead of chasing pointers.  A full
block moves to the pool's end with twice the room (the old block is left unused: at most
as much again as the live entries); removing an edge shifts the rest of its block down.
All arrays double in capacity when full.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# rows of `node_int` (per node): per direction the block's start, its used length and its
# room; OUT_START/IN_START + 1 is the length row, which is how the kernels find it
OUT_START, OUT_DEG, IN_START, IN_DEG, OUT_ROOM, IN_ROOM = range(6)
# rows of a pool's int array (per slot): the neighbour at the other end, the flags, the edge
NBR, FLAGS, EID = range(3)
# flag bits of a slot
VISITED, SRC_GOAL = 1, 2
_FIRST_BLOCK = 4  # slots of a node's first block in each direction


class EdgeArrays:
    """Nodes (with a goal flag) and directed edges with a cost and a visited flag.

    ``out_int``/``out_cost`` and ``in_int``/``in_cost`` are the two pools; ``node_int``
    says where each node's blocks are.  Per edge: ``src``, ``dst`` and its slot in each
    pool (``out_slot``, ``in_slot``; -1 once removed).
    """

    def __init__(self, node_capacity: int = 1024, edge_capacity: int = 4096) -> None:
        self.n_nodes = 0
        self.n_edge_ids = 0  # edge ids handed out, removed ones included
        self.node_int = np.zeros((6, node_capacity), dtype=np.int64)
        self.goal = np.zeros(node_capacity, dtype=np.bool_)
        self.edge_int = np.full((4, edge_capacity), -1, dtype=np.int64)  # rows: _E_*
        self.out_int = np.zeros((3, 2 * edge_capacity), dtype=np.int64)
        self.out_cost = np.zeros(2 * edge_capacity)
        self.in_int = np.zeros((3, 2 * edge_capacity), dtype=np.int64)
        self.in_cost = np.zeros(2 * edge_capacity)
        self._used = {"out": 0, "in": 0}  # slots of each pool handed to blocks

    # per-edge views, for callers and tests
    @property
    def src(self) -> np.ndarray:
        return self.edge_int[_E_SRC, : self.n_edge_ids]

    @property
    def dst(self) -> np.ndarray:
        return self.edge_int[_E_DST, : self.n_edge_ids]

    def add_node(self, goal: bool) -> int:
        n = self.n_nodes
        if n == self.goal.shape[0]:
            self.node_int = _grow(self.node_int, 0)
            self.goal = _grow(self.goal, False)
        self.goal[n] = goal
        for start, room, pool in ((OUT_START, OUT_ROOM, "out"), (IN_START, IN_ROOM, "in")):
            self.node_int[start, n] = self._allocate(pool, _FIRST_BLOCK)
            self.node_int[start + 1, n] = 0
            self.node_int[room, n] = _FIRST_BLOCK
        self.n_nodes = n + 1
        return n

    def add_edge(self, u: int, v: int, cost: float, visited: bool) -> int:
        """Append edge u -> v to u's out-list and v's in-list; returns its id."""
        return self.add_edges(np.array([u]), np.array([v]), np.array([cost]), visited)

    def add_edges(self, us: np.ndarray, vs: np.ndarray, costs: np.ndarray,
                  visited: bool) -> int:
        """`add_edge` for every (us[t], vs[t], costs[t]) in turn, in one compiled pass (a
        new node brings dozens of edges at once); returns the first new id."""
        us = np.ascontiguousarray(us, dtype=np.int64)
        vs = np.ascontiguousarray(vs, dtype=np.int64)
        costs = np.ascontiguousarray(costs, dtype=float)
        e0, m = self.n_edge_ids, len(us)
        while e0 + m > self.edge_int.shape[1]:
            self.edge_int = _grow(self.edge_int, -1)
        flags = np.where(self.goal[us], SRC_GOAL, 0) | (VISITED if visited else 0)
        used = np.array([self._used["out"], self._used["in"]], dtype=np.int64)
        t = 0
        while True:
            t, full = _append_edges(t, us, vs, costs, flags.astype(np.int64), e0,
                                    self.node_int, self.edge_int, self.out_int,
                                    self.out_cost, self.in_int, self.in_cost, used)
            if t == m:
                break
            pool = "out" if full == 0 else "in"  # a block move found that pool full
            ints, cost = self._pool(pool)
            self._set_pool(pool, _grow(ints, 0), _grow(cost, 0.0))
        self._used["out"], self._used["in"] = int(used[0]), int(used[1])
        self.n_edge_ids = e0 + m
        return e0

    def remove_edge(self, e: int) -> None:
        self.remove_edges(np.array([e], dtype=np.int64))

    def remove_edges(self, edges: np.ndarray) -> None:
        """Remove live edges, one after another in the given order (one compiled call)."""
        _remove_edges(np.asarray(edges, dtype=np.int64), self.node_int, self.out_int,
                      self.out_cost, self.in_int, self.in_cost, self.edge_int)

    def set_cost(self, e: int, cost: float) -> None:
        self.out_cost[self.edge_int[_E_OUT, e]] = cost
        self.in_cost[self.edge_int[_E_IN, e]] = cost

    def set_visited(self, e: int) -> None:
        self.out_int[FLAGS, self.edge_int[_E_OUT, e]] |= VISITED
        self.in_int[FLAGS, self.edge_int[_E_IN, e]] |= VISITED

    def edges_of(self, node: int, pool: str) -> np.ndarray:
        """Edge ids of node's out- ("out") or in-list ("in"), in list order."""
        start = OUT_START if pool == "out" else IN_START
        s, d = self.node_int[start, node], self.node_int[start + 1, node]
        return self._pool(pool)[0][EID, s: s + d]

    def out_list(self, node: int) -> tuple[np.ndarray, np.ndarray]:
        """Node's out-list as views: the successors and the edges' costs, in list order."""
        s = self.node_int[OUT_START, node]
        d = self.node_int[OUT_DEG, node]
        return self.out_int[NBR, s: s + d], self.out_cost[s: s + d]

    def out_visited(self, edges: np.ndarray) -> np.ndarray:
        """Whether each (live) edge is visited, read from its out-pool slot."""
        return (self.out_int[FLAGS, self.edge_int[_E_OUT, edges]] & VISITED) != 0

    # pools ------------------------------------------------------------------------------
    def _pool(self, pool: str) -> tuple[np.ndarray, np.ndarray]:
        return (self.out_int, self.out_cost) if pool == "out" else (self.in_int, self.in_cost)

    def _set_pool(self, pool: str, ints: np.ndarray, cost: np.ndarray) -> None:
        if pool == "out":
            self.out_int, self.out_cost = ints, cost
        else:
            self.in_int, self.in_cost = ints, cost

    def _allocate(self, pool: str, size: int) -> int:
        """First slot of a fresh block of `size` slots at the pool's end."""
        first = self._used[pool]
        ints, cost = self._pool(pool)
        while first + size > cost.shape[0]:
            ints, cost = _grow(ints, 0), _grow(cost, 0.0)
        self._set_pool(pool, ints, cost)
        self._used[pool] = first + size
        return first


@njit(cache=True)
def _remove_edges(edges, node_int, out_int, out_cost, in_int, in_cost, edge_int):
    """Each edge's slot leaves its source's out-block and its end's in-block; its slot
    numbers become -1 (removed)."""
    for t in range(edges.shape[0]):
        e = edges[t]
        _delete_slot(node_int, OUT_START, edge_int[_E_SRC, e], edge_int[_E_OUT, e], out_int,
                     out_cost, edge_int, _E_OUT)
        _delete_slot(node_int, IN_START, edge_int[_E_DST, e], edge_int[_E_IN, e], in_int,
                     in_cost, edge_int, _E_IN)
        edge_int[_E_OUT, e] = -1
        edge_int[_E_IN, e] = -1


@njit(cache=True)
def _delete_slot(node_int, start, node, k, ints, costs, edge_int, slot_row):
    """Remove slot k from node's block: the rest of the block shifts down one slot (the
    list keeps its order) and the moved edges' slot numbers follow."""
    end = node_int[start, node] + node_int[start + 1, node]
    for j in range(k, end - 1):
        for r in range(ints.shape[0]):
            ints[r, j] = ints[r, j + 1]
        costs[j] = costs[j + 1]
        edge_int[slot_row, ints[EID, j]] -= 1
    node_int[start + 1, node] -= 1


# rows of `edge_int` (per edge id): endpoints and the edge's slot in each pool
_E_SRC, _E_DST, _E_OUT, _E_IN = range(4)
EDGE_OUT_SLOT = _E_OUT  # -1 once the edge is removed


@njit(cache=True)
def _append_slot(node_int, start, room, node, nbr, e, flag, cost, ints, costs, edge_int,
                 slot_row, used, p):
    """Append edge e (to or from nbr) to node's block in pool p (0 out, 1 in), whose room
    the caller checked; a full block first moves to the pool's end with twice the room."""
    s = node_int[start, node]
    d = node_int[start + 1, node]
    if d == node_int[room, node]:
        new = used[p]
        used[p] = new + 2 * d
        for j in range(d):
            for r in range(ints.shape[0]):
                ints[r, new + j] = ints[r, s + j]
            costs[new + j] = costs[s + j]
            edge_int[slot_row, ints[EID, new + j]] = new + j
        node_int[start, node] = new
        node_int[room, node] = 2 * d
        s = new
    k = s + d
    ints[NBR, k] = nbr
    ints[FLAGS, k] = flag
    ints[EID, k] = e
    costs[k] = cost
    node_int[start + 1, node] = d + 1
    return k


@njit(cache=True)
def _append_edges(t0, us, vs, costs, flags, e0, node_int, edge_int, out_int, out_cost,
                  in_int, in_cost, used):
    """Edges t0, t0+1, ... of a batch, in order; stops before an edge whose block move
    would overrun a pool, returning its index and that pool (0 out, 1 in) to grow."""
    for t in range(t0, len(us)):
        u, v = us[t], vs[t]
        d = node_int[OUT_DEG, u]
        if d == node_int[OUT_ROOM, u] and used[0] + 2 * d > out_cost.shape[0]:
            return t, 0
        d = node_int[IN_DEG, v]
        if d == node_int[IN_ROOM, v] and used[1] + 2 * d > in_cost.shape[0]:
            return t, 1
        e = e0 + t
        edge_int[_E_SRC, e] = u
        edge_int[_E_DST, e] = v
        edge_int[_E_OUT, e] = _append_slot(node_int, OUT_START, OUT_ROOM, u, v, e, flags[t],
                                           costs[t], out_int, out_cost, edge_int, _E_OUT,
                                           used, 0)
        edge_int[_E_IN, e] = _append_slot(node_int, IN_START, IN_ROOM, v, u, e, flags[t],
                                          costs[t], in_int, in_cost, edge_int, _E_IN, used, 1)
    return len(us), -1


def _grow(a: np.ndarray, fill) -> np.ndarray:
    """`a` with its last axis doubled, the new part set to `fill`."""
    shape = a.shape[:-1] + (2 * a.shape[-1],)
    new = np.full(shape, fill, dtype=a.dtype)
    new[..., : a.shape[-1]] = a
    return new
