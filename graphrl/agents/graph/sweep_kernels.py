"""Compiled kernels of `PrioritizedSweeping`: the lookahead and the replan loop.

Pure functions over arrays (numba, no classes): the planner's state is two 2-D arrays,
``fs`` (float rows, see F_*) and ``hs`` (int rows, see H_*), one column per node; the
graph is an `EdgeArrays`' ``edge_int``/``node_int``/``cost``/``visited``/``goal``.  A
*view* selects which edges the planner sees and in which direction:

* ``reverse``: a node's successors are the sources of its in-edges (the graph read
  backwards, for the path return from the start);
* ``visited_only``: only edges with the visited flag;
* ``no_goal_out``: no edge whose source is a goal node.

A distance is a (cost, hops) pair compared lexicographically, spelled out as two scalars
(``_less``); see `planning.py` for why.  Every candidate is formed as ``cost[e] + g(v)``,
the same float sum the pure-Python planner formed, so values are bit-identical.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from graphrl.agents.common.edge_arrays import (
    DST,
    IN_HEAD,
    IN_NEXT,
    OUT_HEAD,
    OUT_NEXT,
    SRC,
)

# rows of fs (float64): g and rhs cost parts, exit cost (inf: non-terminal), queued key cost
F_G, F_RHS, F_EXIT, F_Q = range(4)
# rows of hs (int64): g and rhs hop counts, queued key hops (-1: not queued)
H_G, H_RHS, H_Q = range(3)
NOT_QUEUED = -1
_HEAP_START = 64  # entries; the replan loop's heap doubles when full


@njit(cache=True, inline="always")
def _less(c1: float, h1: int, c2: float, h2: int) -> bool:
    return c1 < c2 or (c1 == c2 and h1 < h2)


@njit(cache=True, inline="always")
def _in_view(e, edge_int, visited, goal, visited_only, no_goal_out) -> bool:
    if visited_only and not visited[e]:
        return False
    if no_goal_out and goal[edge_int[SRC, e]]:
        return False
    return True


@njit(cache=True)
def lookahead(u, fs, hs, edge_int, node_int, cost, visited, goal,
              reverse, visited_only, no_goal_out):
    """rhs(u) = min(exit(u), min over successors c + g(v)) and its argmin (-1: the exit).

    The exit is (exit, 0), and a non-terminal's exit is (inf, 0) = "no path"; (inf, k)
    never beats it, so unreachable successors are skipped.  Successors are scanned in
    list order and a later one must be strictly better, so the first of equals wins.
    """
    bc = fs[F_EXIT, u]
    bh = 0
    best = -1
    if reverse:
        e, nxt, other = node_int[IN_HEAD, u], IN_NEXT, SRC
    else:
        e, nxt, other = node_int[OUT_HEAD, u], OUT_NEXT, DST
    while e >= 0:
        if _in_view(e, edge_int, visited, goal, visited_only, no_goal_out):
            v = edge_int[other, e]
            s = cost[e] + fs[F_G, v]
            h = hs[H_G, v] + 1
            if _less(s, h, bc, bh):
                best, bc, bh = v, s, h
        e = edge_int[nxt, e]
    return best, bc, bh


@njit(cache=True, inline="always")
def _push(heap_c, heap_h, heap_n, size, c, h, n):
    # binary min-heap on (cost, hops, node): ties in key go to the smaller node id, as
    # with heapq over ((cost, hops), node) tuples
    if size == heap_c.shape[0]:
        nc = np.empty(2 * size)
        nh = np.empty(2 * size, np.int64)
        nn = np.empty(2 * size, np.int64)
        nc[:size] = heap_c
        nh[:size] = heap_h
        nn[:size] = heap_n
        heap_c, heap_h, heap_n = nc, nh, nn
    i = size
    while i > 0:
        p = (i - 1) >> 1
        pc, ph, pn = heap_c[p], heap_h[p], heap_n[p]
        if pc < c or (pc == c and (ph < h or (ph == h and pn < n))):
            break
        heap_c[i], heap_h[i], heap_n[i] = pc, ph, pn
        i = p
    heap_c[i], heap_h[i], heap_n[i] = c, h, n
    return heap_c, heap_h, heap_n, size + 1


@njit(cache=True, inline="always")
def _pop(heap_c, heap_h, heap_n, size):
    # returns the smallest entry and the new size; the last entry sifts down from the root
    top_c, top_h, top_n = heap_c[0], heap_h[0], heap_n[0]
    size -= 1
    c, h, n = heap_c[size], heap_h[size], heap_n[size]
    i = 0
    while True:
        k = 2 * i + 1
        if k >= size:
            break
        r = k + 1
        if r < size:
            kc, kh, kn = heap_c[k], heap_h[k], heap_n[k]
            rc, rh, rn = heap_c[r], heap_h[r], heap_n[r]
            if rc < kc or (rc == kc and (rh < kh or (rh == kh and rn < kn))):
                k = r
        kc, kh, kn = heap_c[k], heap_h[k], heap_n[k]
        if c < kc or (c == kc and (h < kh or (h == kh and n < kn))):
            break
        heap_c[i], heap_h[i], heap_n[i] = kc, kh, kn
        i = k
    if size > 0:
        heap_c[i], heap_h[i], heap_n[i] = c, h, n
    return top_c, top_h, top_n, size


@njit(cache=True, inline="always")
def _requeue(u, fs, hs, heap_c, heap_h, heap_n, size):
    # queue u under min(g, rhs) iff it is inconsistent; an entry whose key differs from
    # the node's current key is stale and skipped on pop (lazy deletion)
    gc, gh = fs[F_G, u], hs[H_G, u]
    rc, rh = fs[F_RHS, u], hs[H_RHS, u]
    if gc == rc and gh == rh:
        hs[H_Q, u] = NOT_QUEUED
        return heap_c, heap_h, heap_n, size
    if _less(gc, gh, rc, rh):
        kc, kh = gc, gh
    else:
        kc, kh = rc, rh
    if not (fs[F_Q, u] == kc and hs[H_Q, u] == kh):
        fs[F_Q, u] = kc
        hs[H_Q, u] = kh
        heap_c, heap_h, heap_n, size = _push(heap_c, heap_h, heap_n, size, kc, kh, u)
    return heap_c, heap_h, heap_n, size


@njit(cache=True)
def replan(pending, fs, hs, edge_int, node_int, cost, visited, goal,
           reverse, visited_only, no_goal_out):
    """Re-evaluate rhs of the ``pending`` nodes, then sweep until all are consistent.

    Returns the number of backups (non-stale pops).  The heap lives only inside this
    call: every node is consistent when it returns, so nothing is queued in between.
    """
    heap_c = np.empty(_HEAP_START)
    heap_h = np.empty(_HEAP_START, np.int64)
    heap_n = np.empty(_HEAP_START, np.int64)
    size = 0
    for i in range(pending.shape[0]):
        u = pending[i]
        _, fs[F_RHS, u], hs[H_RHS, u] = lookahead(u, fs, hs, edge_int, node_int, cost,
                                                  visited, goal, reverse, visited_only,
                                                  no_goal_out)
        heap_c, heap_h, heap_n, size = _requeue(u, fs, hs, heap_c, heap_h, heap_n, size)
    # predecessors in the view: the other list of each node, read at the other end
    if reverse:
        pred_row, pred_next, pred_other = OUT_HEAD, OUT_NEXT, DST
    else:
        pred_row, pred_next, pred_other = IN_HEAD, IN_NEXT, SRC
    pops = 0
    while size > 0:
        kc, kh, u, size = _pop(heap_c, heap_h, heap_n, size)
        if not (fs[F_Q, u] == kc and hs[H_Q, u] == kh):
            continue  # stale entry: node was re-keyed or became consistent
        hs[H_Q, u] = NOT_QUEUED
        pops += 1
        old_gc, old_gh = fs[F_G, u], hs[H_G, u]
        if _less(fs[F_RHS, u], hs[H_RHS, u], old_gc, old_gh):
            # overconsistent: rhs is final (a Dijkstra step); a predecessor's rhs can
            # only fall to c + g(u), no rescan needed
            gc, gh = fs[F_RHS, u], hs[H_RHS, u]
            fs[F_G, u], hs[H_G, u] = gc, gh
            e = node_int[pred_row, u]
            while e >= 0:
                if _in_view(e, edge_int, visited, goal, visited_only, no_goal_out):
                    p = edge_int[pred_other, e]
                    s = cost[e] + gc
                    if _less(s, gh + 1, fs[F_RHS, p], hs[H_RHS, p]):
                        fs[F_RHS, p], hs[H_RHS, p] = s, gh + 1
                        heap_c, heap_h, heap_n, size = _requeue(p, fs, hs, heap_c, heap_h,
                                                                heap_n, size)
                e = edge_int[pred_next, e]
        else:
            # underconsistent: the old g lost its support; raise it to inf, re-evaluate u
            # and the predecessors whose rhs rested on u
            fs[F_G, u], hs[H_G, u] = np.inf, 0
            _, fs[F_RHS, u], hs[H_RHS, u] = lookahead(u, fs, hs, edge_int, node_int, cost,
                                                      visited, goal, reverse, visited_only,
                                                      no_goal_out)
            heap_c, heap_h, heap_n, size = _requeue(u, fs, hs, heap_c, heap_h, heap_n, size)
            e = node_int[pred_row, u]
            while e >= 0:
                if _in_view(e, edge_int, visited, goal, visited_only, no_goal_out):
                    p = edge_int[pred_other, e]
                    if fs[F_RHS, p] == cost[e] + old_gc and hs[H_RHS, p] == old_gh + 1:
                        _, fs[F_RHS, p], hs[H_RHS, p] = lookahead(
                            p, fs, hs, edge_int, node_int, cost, visited, goal, reverse,
                            visited_only, no_goal_out)
                        heap_c, heap_h, heap_n, size = _requeue(p, fs, hs, heap_c, heap_h,
                                                                heap_n, size)
                e = edge_int[pred_next, e]
    return pops
