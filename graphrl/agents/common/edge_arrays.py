"""A directed graph's adjacency in flat arrays, for compiled code to walk.

Edges get ids in creation order and keep them; a removed edge stays in the arrays (its
slot is never reused) but leaves its endpoints' lists.  Every node has a doubly linked
list of its out-edges and one of its in-edges, both in insertion order, so adding and
removing an edge is O(1) and a node's edges are enumerated in the same order as the
insertion-ordered dicts they mirror.  Arrays double in capacity when full.

The layout is a handful of 2-D arrays (rows named by the constants below) rather than one
array per field, so a compiled kernel takes few arguments: dispatch cost grows with them.
"""

from __future__ import annotations

import numpy as np

# rows of `edge_int` (per edge)
SRC, DST, OUT_NEXT, OUT_PREV, IN_NEXT, IN_PREV = range(6)
# rows of `node_int` (per node); -1 ends a list
OUT_HEAD, OUT_TAIL, IN_HEAD, IN_TAIL = range(4)
NIL = -1


class EdgeArrays:
    """Nodes (with a goal flag) and directed edges with a cost and a visited flag."""

    def __init__(self, node_capacity: int = 1024, edge_capacity: int = 4096) -> None:
        self.n_nodes = 0
        self.n_edge_ids = 0  # edge ids handed out, removed ones included
        self.node_int = np.full((4, node_capacity), NIL, dtype=np.int64)
        self.goal = np.zeros(node_capacity, dtype=np.bool_)
        self.edge_int = np.full((6, edge_capacity), NIL, dtype=np.int64)
        self.cost = np.zeros(edge_capacity)
        self.visited = np.zeros(edge_capacity, dtype=np.bool_)

    def add_node(self, goal: bool) -> int:
        n = self.n_nodes
        if n == self.goal.shape[0]:
            self.node_int = _grow(self.node_int, NIL)
            self.goal = _grow(self.goal, False)
        self.goal[n] = goal
        self.n_nodes = n + 1
        return n

    def add_edge(self, u: int, v: int, cost: float, visited: bool) -> int:
        """Append edge u -> v at the end of u's out-list and v's in-list; returns its id."""
        e = self.n_edge_ids
        if e == self.cost.shape[0]:
            self.edge_int = _grow(self.edge_int, NIL)
            self.cost = _grow(self.cost, 0.0)
            self.visited = _grow(self.visited, False)
        ei, ni = self.edge_int, self.node_int
        ei[SRC, e] = u
        ei[DST, e] = v
        self.cost[e] = cost
        self.visited[e] = visited
        _link(ei, ni, e, u, OUT_NEXT, OUT_PREV, OUT_HEAD, OUT_TAIL)
        _link(ei, ni, e, v, IN_NEXT, IN_PREV, IN_HEAD, IN_TAIL)
        self.n_edge_ids = e + 1
        return e

    def remove_edge(self, e: int) -> None:
        ei, ni = self.edge_int, self.node_int
        _unlink(ei, ni, e, int(ei[SRC, e]), OUT_NEXT, OUT_PREV, OUT_HEAD, OUT_TAIL)
        _unlink(ei, ni, e, int(ei[DST, e]), IN_NEXT, IN_PREV, IN_HEAD, IN_TAIL)

    def set_cost(self, e: int, cost: float) -> None:
        self.cost[e] = cost

    def set_visited(self, e: int, visited: bool = True) -> None:
        self.visited[e] = visited


def _grow(a: np.ndarray, fill) -> np.ndarray:
    """`a` with its last axis doubled, the new part set to `fill`."""
    shape = a.shape[:-1] + (2 * a.shape[-1],)
    new = np.full(shape, fill, dtype=a.dtype)
    new[..., : a.shape[-1]] = a
    return new


def _link(ei: np.ndarray, ni: np.ndarray, e: int, node: int, nxt: int, prv: int,
          head: int, tail: int) -> None:
    last = ni[tail, node]
    ei[prv, e] = last
    ei[nxt, e] = NIL
    if last == NIL:
        ni[head, node] = e
    else:
        ei[nxt, last] = e
    ni[tail, node] = e


def _unlink(ei: np.ndarray, ni: np.ndarray, e: int, node: int, nxt: int, prv: int,
            head: int, tail: int) -> None:
    a, b = ei[prv, e], ei[nxt, e]
    if a == NIL:
        ni[head, node] = b
    else:
        ei[nxt, a] = b
    if b == NIL:
        ni[tail, node] = a
    else:
        ei[prv, b] = a
    ei[prv, e] = ei[nxt, e] = NIL
