"""Least cost from every node to the nearest terminal node, by Dijkstra on the reverse graph.

Shared by the greedy graph policy, the uniform baseline and prioritized sweeping's greedy
policy. Costs are -reward (every reward is <= 0); the matrix is the reverse graph (entry
[dst, src] for the edge src -> dst), so one multi-source Dijkstra from the terminals gives
every node's cost-to-go, and its predecessor in the reverse graph is the node's successor
on a best path in the forward one.
"""

from __future__ import annotations

from typing import Literal, overload

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

# csgraph reads an explicit 0 in a sparse matrix as "no edge": a free step (reward 0)
# costs this instead, small enough to change no comparison between real costs
ZERO_COST = 1e-12

NO_NODE = -1  # next node of a terminal, and of a node no path leads from


def edge_cost(reward: np.ndarray) -> np.ndarray:
    """-reward, clamped to `ZERO_COST` so no edge disappears from the sparse matrix."""
    return np.maximum(-reward, ZERO_COST)


def reverse_csr(src: np.ndarray, dst: np.ndarray, data: np.ndarray, n: int) -> csr_matrix:
    """n x n matrix with data[e] at [dst[e], src[e]]; duplicate (src, dst) pairs are summed."""
    return csr_matrix((data, (dst, src)), shape=(n, n))


@overload
def cost_to_terminal(reverse: csr_matrix, terminals: np.ndarray | int,
                     with_next: Literal[False] = ...) -> np.ndarray: ...
@overload
def cost_to_terminal(reverse: csr_matrix, terminals: np.ndarray | int,
                     with_next: Literal[True]) -> tuple[np.ndarray, np.ndarray]: ...


def cost_to_terminal(reverse: csr_matrix, terminals: np.ndarray | int,
                     with_next: bool = False) -> np.ndarray | tuple[np.ndarray, np.ndarray]:
    """Cost from each node to its nearest terminal (inf where none is reachable, 0 at the
    terminals), and with `with_next` the next node on that path (`NO_NODE` at terminals
    and unreachable nodes)."""
    n = reverse.shape[0]
    if np.size(terminals) == 0:
        dist = np.full(n, np.inf)
        return (dist, np.full(n, NO_NODE, dtype=np.int64)) if with_next else dist
    if not with_next:
        return dijkstra(reverse, indices=terminals, min_only=True)
    dist, pred, _ = dijkstra(reverse, indices=terminals, min_only=True,
                             return_predecessors=True)
    # csgraph marks "no predecessor" with -9999
    return dist, np.where(pred >= 0, pred, NO_NODE).astype(np.int64)
