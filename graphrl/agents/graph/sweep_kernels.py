"""Compiled kernels of `PrioritizedSweeping`: the lookahead and the replan loop.

Pure functions over arrays (numba, no classes): the planner's state is two 2-D arrays,
``fs`` (float rows, see F_*) and ``hs`` (int rows, see H_*), one column per node; the
graph is an `EdgeArrays`: ``node_int`` and two pools of edge slots.  A planner's *view*
is which pool holds its successors (``s_*``: the out-pool, or the in-pool for the graph
read backwards) and which its predecessors (``p_*``: the other one), plus a slot filter:
a slot is seen iff ``flags & mask == want`` (e.g. visited edges only, or no edge out of a
goal node).  ``*_start`` is the `node_int` row of the blocks' starts; the row after it
holds their lengths.

A distance is a (cost, hops) pair compared lexicographically, spelled out as two scalars
(``_less``); see `planning.py` for why.  Every candidate is formed as ``cost + g(v)``,
the same float sum the pure-Python planner formed, so values are bit-identical.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from graphrl.agents.common.edge_arrays import FLAGS, NBR

# rows of fs (float64): g and rhs cost parts, exit cost (inf: non-terminal), queued key cost
F_G, F_RHS, F_EXIT, F_Q = range(4)
# rows of hs (int64): g and rhs hop counts, queued key hops, place in the heap (-1: none),
# and a mark for the nodes a partial sweep is asked for (see `sweep`)
H_G, H_RHS, H_Q, H_POS, H_MARK = range(5)
NOT_QUEUED = -1


@njit(cache=True, inline="always")
def _less(c1: float, h1: int, c2: float, h2: int) -> bool:
    return c1 < c2 or (c1 == c2 and h1 < h2)


@njit(cache=True)
def lookahead(u, fs, hs, node_int, s_int, s_cost, s_start, mask, want):
    """rhs(u) = min(exit(u), min over successors c + g(v)) and its argmin (-1: the exit).

    The exit is (exit, 0), and a non-terminal's exit is (inf, 0) = "no path"; (inf, k)
    never beats it, so unreachable successors are skipped.  Successors are scanned in
    list order and a later one must be strictly better, so the first of equals wins.
    """
    bc = fs[F_EXIT, u]
    bh = 0
    best = -1
    first = node_int[s_start, u]
    for k in range(first, first + node_int[s_start + 1, u]):
        if (s_int[FLAGS, k] & mask) == want:
            v = s_int[NBR, k]
            s = s_cost[k] + fs[F_G, v]
            h = hs[H_G, v] + 1
            if _less(s, h, bc, bh):
                best, bc, bh = v, s, h
    return best, bc, bh


# The queue is an indexed binary min-heap of nodes (``heap``, with each node's place in
# hs[H_POS]) ordered by the node's key (fs[F_Q], hs[H_Q]) and then its id, so every node is
# in it at most once and never more than n entries are needed.  It pops in the same order
# as a heapq of ((cost, hops), node) tuples with lazy deletion: the live entries are the
# same, and ties in key go to the smaller id in both.

@njit(cache=True, inline="always")
def _before(a, b, fs, hs) -> bool:
    ac, bc = fs[F_Q, a], fs[F_Q, b]
    if ac != bc:
        return ac < bc
    ah, bh = hs[H_Q, a], hs[H_Q, b]
    if ah != bh:
        return ah < bh
    return a < b


@njit(cache=True)
def _sift_up(heap, i, fs, hs):
    u = heap[i]
    while i > 0:
        parent = (i - 1) >> 1
        w = heap[parent]
        if not _before(u, w, fs, hs):
            break
        heap[i] = w
        hs[H_POS, w] = i
        i = parent
    heap[i] = u
    hs[H_POS, u] = i


@njit(cache=True)
def _sift_down(heap, size, i, fs, hs):
    u = heap[i]
    while True:
        child = 2 * i + 1
        if child >= size:
            break
        if child + 1 < size and _before(heap[child + 1], heap[child], fs, hs):
            child += 1
        w = heap[child]
        if not _before(w, u, fs, hs):
            break
        heap[i] = w
        hs[H_POS, w] = i
        i = child
    heap[i] = u
    hs[H_POS, u] = i


@njit(cache=True)
def _remove(heap, size, u, fs, hs):
    # take u out of the heap; returns the new size
    i = hs[H_POS, u]
    hs[H_POS, u] = NOT_QUEUED
    size -= 1
    if i < size:
        # the last entry fills the hole and moves up or down to its place
        last = heap[size]
        heap[i] = last
        _sift_up(heap, i, fs, hs)
        _sift_down(heap, size, hs[H_POS, last], fs, hs)
    return size


@njit(cache=True)
def _requeue(u, fs, hs, heap, size):
    # queue u under min(g, rhs) iff it is inconsistent; returns the new heap size
    gc, gh = fs[F_G, u], hs[H_G, u]
    rc, rh = fs[F_RHS, u], hs[H_RHS, u]
    queued = hs[H_POS, u] >= 0
    if gc == rc and gh == rh:
        if queued:
            size = _remove(heap, size, u, fs, hs)
        return size
    if _less(gc, gh, rc, rh):
        kc, kh = gc, gh
    else:
        kc, kh = rc, rh
    if not queued:
        fs[F_Q, u], hs[H_Q, u] = kc, kh
        heap[size] = u
        _sift_up(heap, size, fs, hs)
        return size + 1
    if not (fs[F_Q, u] == kc and hs[H_Q, u] == kh):
        fs[F_Q, u], hs[H_Q, u] = kc, kh
        i = hs[H_POS, u]
        _sift_up(heap, i, fs, hs)
        _sift_down(heap, size, hs[H_POS, u], fs, hs)
    return size


@njit(cache=True)
def replan(pending, fs, hs, heap, node_int, s_int, s_cost, s_start, p_int, p_cost,
           p_start, mask, want):
    """Re-evaluate rhs of the ``pending`` nodes, then sweep until all are consistent.

    Returns the number of backups (pops).  ``heap`` (room for every node) is empty on
    entry and on return: every node is consistent then, so nothing is queued in between.
    """
    size = absorb(pending, fs, hs, heap, 0, node_int, s_int, s_cost, s_start, mask, want)
    pops, size = sweep(fs, hs, heap, size, node_int, s_int, s_cost, s_start, p_int, p_cost,
                       p_start, mask, want, pending[:0])
    return pops


@njit(cache=True)
def absorb(pending, fs, hs, heap, size, node_int, s_int, s_cost, s_start, mask, want):
    """Re-evaluate rhs of the ``pending`` nodes and queue the inconsistent ones; returns the
    new heap size (``size`` nodes are queued on entry)."""
    for i in range(pending.shape[0]):
        u = pending[i]
        _, fs[F_RHS, u], hs[H_RHS, u] = lookahead(u, fs, hs, node_int, s_int, s_cost,
                                                  s_start, mask, want)
        size = _requeue(u, fs, hs, heap, size)
    return size


@njit(cache=True)
def settled(queries, fs, hs, heap, size) -> bool:
    """Whether every node of ``queries`` has its final g: it is consistent and no queued key
    is below it (keys popped never decrease, so nothing left can lower or raise it).  An
    empty ``queries`` asks for every node, i.e. an empty queue."""
    if size == 0:
        return True
    if queries.shape[0] == 0:
        return False
    top = heap[0]
    tc, th = fs[F_Q, top], hs[H_Q, top]
    for i in range(queries.shape[0]):
        q = queries[i]
        if hs[H_POS, q] >= 0 or _less(tc, th, fs[F_G, q], hs[H_G, q]):
            return False
    return True


@njit(cache=True)
def _bound(queries, fs, hs):
    # the largest of the queries' keys (their g if consistent): while the top key is below
    # it, the queries cannot all be settled, so the sweep pops without checking them
    bc, bh = -np.inf, 0
    for i in range(queries.shape[0]):
        q = queries[i]
        if hs[H_POS, q] >= 0:
            c, h = fs[F_Q, q], hs[H_Q, q]
        else:
            c, h = fs[F_G, q], hs[H_G, q]
        if _less(bc, bh, c, h):
            bc, bh = c, h
    return bc, bh


@njit(cache=True)
def _backup(fs, hs, heap, size, node_int, s_int, s_cost, s_start, p_int, p_cost, p_start,
            mask, want):
    """Pop the smallest key and back it up; returns (the node popped, the new heap size)."""
    u = heap[0]
    size = _remove(heap, size, u, fs, hs)
    old_gc, old_gh = fs[F_G, u], hs[H_G, u]
    first = node_int[p_start, u]
    last = first + node_int[p_start + 1, u]
    if _less(fs[F_RHS, u], hs[H_RHS, u], old_gc, old_gh):
        # overconsistent: rhs is final (a Dijkstra step); a predecessor's rhs can
        # only fall to c + g(u), no rescan needed ...
        gc, gh = fs[F_RHS, u], hs[H_RHS, u]
        fs[F_G, u], hs[H_G, u] = gc, gh
        for k in range(first, last):
            if (p_int[FLAGS, k] & mask) == want:
                p = p_int[NBR, k]
                s = p_cost[k] + gc
                if _less(s, gh + 1, fs[F_RHS, p], hs[H_RHS, p]):
                    fs[F_RHS, p], hs[H_RHS, p] = s, gh + 1
                    size = _requeue(p, fs, hs, heap, size)
                elif (fs[F_RHS, p] == p_cost[k] + old_gc
                      and hs[H_RHS, p] == old_gh + 1):
                    # ... except in float rounding: a lower g(u) with more hops can
                    # give the same sum c + g(u), so c + g(u) with its hops is *above*
                    # the rhs that rested on u's old g. That rhs no longer exists;
                    # kept, a later raise of g(u) would not recognise p as resting on
                    # u (the test below) and p would keep a cost too low
                    _, fs[F_RHS, p], hs[H_RHS, p] = lookahead(
                        p, fs, hs, node_int, s_int, s_cost, s_start, mask, want)
                    size = _requeue(p, fs, hs, heap, size)
    else:
        # underconsistent: the old g lost its support; raise it to inf, re-evaluate u
        # and the predecessors whose rhs rested on u
        fs[F_G, u], hs[H_G, u] = np.inf, 0
        _, fs[F_RHS, u], hs[H_RHS, u] = lookahead(u, fs, hs, node_int, s_int, s_cost,
                                                  s_start, mask, want)
        size = _requeue(u, fs, hs, heap, size)
        for k in range(first, last):
            if (p_int[FLAGS, k] & mask) == want:
                p = p_int[NBR, k]
                if fs[F_RHS, p] == p_cost[k] + old_gc and hs[H_RHS, p] == old_gh + 1:
                    _, fs[F_RHS, p], hs[H_RHS, p] = lookahead(
                        p, fs, hs, node_int, s_int, s_cost, s_start, mask, want)
                    size = _requeue(p, fs, hs, heap, size)
    return u, size


@njit(cache=True)
def sweep(fs, hs, heap, size, node_int, s_int, s_cost, s_start, p_int, p_cost, p_start,
          mask, want, queries):
    """Pop the smallest key until the ``queries`` are settled (all nodes if empty).

    Returns (pops, new heap size): what is still queued stays queued for a later sweep.
    """
    pops = 0
    full = queries.shape[0] == 0
    for i in range(queries.shape[0]):
        hs[H_MARK, queries[i]] = 1
    bc, bh = _bound(queries, fs, hs)
    while size > 0:
        u = heap[0]
        if not full and not _less(fs[F_Q, u], hs[H_Q, u], bc, bh):
            if settled(queries, fs, hs, heap, size):
                break
        u, size = _backup(fs, hs, heap, size, node_int, s_int, s_cost, s_start, p_int,
                          p_cost, p_start, mask, want)
        pops += 1
        if hs[H_MARK, u]:
            bc, bh = _bound(queries, fs, hs)  # a query's g moved: so may the bound
    for i in range(queries.shape[0]):
        hs[H_MARK, queries[i]] = 0
    return pops, size


@njit(cache=True)
def sweep_best(fs, hs, heap, size, node_int, s_int, s_cost, s_start, p_int, p_cost,
               p_start, mask, want, ends, ends_cost, item_value, moving):
    """Pop the smallest key until the best option of line 13 is decided, not every value.

    The options are an edge to each of ``ends`` (cost ``ends_cost``), valued
    (-cost) + (-g(end)), then items of known value ``item_value``; only those with
    ``moving`` count. The best is the first option of largest finite value, as
    `selection._best_moving` finds it from the settled values. A node not settled (see
    `settled`) ends with g >= the top key K, so its option ends <= (-cost) + (-K) (float
    sums are monotone): once no such bound can beat, or tie from an earlier place, the
    best known option, more pops cannot change the answer. Returns (best or -1, pops,
    new heap size).
    """
    n_edges = ends.shape[0]
    best_item, item_best = -1, -np.inf
    for j in range(item_value.shape[0]):
        v = item_value[j]
        if moving[n_edges + j] and np.isfinite(v) and (best_item < 0 or v > item_best):
            best_item, item_best = n_edges + j, v
    pops = 0
    while True:
        if size:
            top = heap[0]
            kc, kh = fs[F_Q, top], hs[H_Q, top]
        else:
            kc, kh = np.inf, 0
        best, best_v = -1, -np.inf
        for i in range(n_edges):  # the settled edge options, then the items (all known)
            u = ends[i]
            if (moving[i] and (size == 0 or (hs[H_POS, u] < 0
                                             and not _less(kc, kh, fs[F_G, u], hs[H_G, u])))):
                v = (-ends_cost[i]) + (-fs[F_G, u])
                if np.isfinite(v) and (best < 0 or v > best_v):
                    best, best_v = i, v
        if best_item >= 0 and (best < 0 or item_best > best_v):
            best, best_v = best_item, item_best
        decided = True
        if size:
            for i in range(n_edges):
                u = ends[i]
                if moving[i] and (hs[H_POS, u] >= 0 or _less(kc, kh, fs[F_G, u], hs[H_G, u])):
                    bound = (-ends_cost[i]) + (-kc)
                    if np.isfinite(bound) and (best < 0 or bound > best_v
                                               or (bound == best_v and i < best)):
                        decided = False
                        break
        if decided:
            return best, pops, size
        _, size = _backup(fs, hs, heap, size, node_int, s_int, s_cost, s_start, p_int,
                          p_cost, p_start, mask, want)
        pops += 1
