"""Compiled kernels of prioritized sweeping: the queue, the backup and the sweep loop.

Pure functions over arrays (numba, no classes): the agent's values ``V``, its `_Queue`
(``prio`` and a binary heap in two arrays, ``key`` and ``cell``, with ``size`` entries)
and its `GridModel` (``next``, ``reward``, ``valid``; the predecessors the neighbour
structure does not find are linked lists over action codes c * A + a, one per next cell:
``head`` and ``link``, see `GridModel`).

The heap is CPython's `heapq` spelled out over (key, cell) = (-priority, cell), compared
as the tuples were: so it pops what the heapq of tuples popped, the largest priority
first and ties to the smaller cell.  Values are bit-identical to the pure-Python sweep:
every Q(s, a) is the same float sum R(s, a) + V(next(s, a)), and the max, |ΔV| and the
``change > theta`` test are exact.
"""

from __future__ import annotations

import numpy as np
from numba import njit

NEXT, PREV = 0, 1  # rows of `link` (per action code): the next and previous code, -1: none


@njit(cache=True, inline="always")
def _less(k1, c1, k2, c2) -> bool:
    return k1 < k2 or (k1 == k2 and c1 < c2)


@njit(cache=True)
def _sift_down(key, cell, start, pos):
    # heapq._siftdown: the entry at pos moves up towards start
    nk, nc = key[pos], cell[pos]
    while pos > start:
        parent = (pos - 1) >> 1
        pk, pc = key[parent], cell[parent]
        if not _less(nk, nc, pk, pc):
            break
        key[pos], cell[pos] = pk, pc
        pos = parent
    key[pos], cell[pos] = nk, nc


@njit(cache=True)
def _sift_up(key, cell, size, pos):
    # heapq._siftup: the smaller child moves up until a leaf, then the entry sifts back
    start = pos
    nk, nc = key[pos], cell[pos]
    child = 2 * pos + 1
    while child < size:
        right = child + 1
        if right < size and not _less(key[child], cell[child], key[right], cell[right]):
            child = right
        key[pos], cell[pos] = key[child], cell[child]
        pos = child
        child = 2 * pos + 1
    key[pos], cell[pos] = nk, nc
    _sift_down(key, cell, start, pos)


@njit(cache=True)
def push(prio, key, cell, size, c, p):
    """Queue c with priority p unless it is queued with at least p; returns (key, cell,
    size), the arrays reallocated at twice the room when full."""
    if p > prio[c]:
        prio[c] = p
        if size == key.shape[0]:
            grown_key = np.empty(2 * size, dtype=key.dtype)
            grown_cell = np.empty(2 * size, dtype=cell.dtype)
            grown_key[:size] = key
            grown_cell[:size] = cell
            key, cell = grown_key, grown_cell
        key[size], cell[size] = -p, c
        _sift_down(key, cell, 0, size)
        size += 1
    return key, cell, size


@njit(cache=True)
def pop(prio, key, cell, size):
    """The live cell of the largest priority (-1 if none) and the new size; stale entries
    (an entry is live iff its priority is the cell's `prio`) are dropped on the way."""
    while size > 0:
        size -= 1
        k, c = key[size], cell[size]
        if size > 0:
            # heapq.heappop: the last entry replaces the top and sifts
            key[0], cell[0], k, c = k, c, key[0], cell[0]
            _sift_up(key, cell, size, 0)
        if -k == prio[c]:
            prio[c] = 0.0
            return c, size
    return -1, size


@njit(cache=True)
def backup(s, V, nxt, reward, valid):
    """V(s) <- max_a R(s, a) + V(next(s, a)) over the valid actions; returns |ΔV|.

    NaN wins the max as in np.max; no candidate is -0.0 (rewards are negative or +0.0), so
    which of equal values is taken does not matter.
    """
    best = -np.inf
    for a in range(nxt.shape[1]):
        if valid[s, a]:
            q = reward[s, a] + V[nxt[s, a]]
            if q != q:
                best = q
                break
            if q > best:
                best = q
    old = V[s]
    V[s] = best
    return 0.0 if best == old else abs(best - old)


@njit(cache=True)
def sweep(c, k_backups, theta, V, fixed, nxt, reward, valid, neighbour, opposite, head,
          link, prio, key, cell, size):
    """Queue c first (unless fixed), then up to `k_backups` backups of the top cell, each
    promoting the predecessors of a cell whose value changed by more than theta; returns
    (key, cell, size, backups done).

    Every push of one backup has the same priority, so the order in which predecessors
    are enumerated changes neither which entries are queued (a repeat is a no-op) nor
    what the heap pops later, only where entries sit in it: structural ones come first
    here, then the linked list, where the Python sweep took a set's order.
    """
    n_actions = nxt.shape[1]
    if not fixed[c]:
        key, cell, size = push(prio, key, cell, size, c, np.inf)
    done = 0
    for _ in range(k_backups):
        s, size = pop(prio, key, cell, size)
        if s < 0:
            break
        done += 1
        change = backup(s, V, nxt, reward, valid)
        if change > theta:
            for a in range(n_actions):
                p = neighbour[s, opposite[a]]  # the cell that action a would bring to s
                if p >= 0 and nxt[p, a] == s and not fixed[p]:
                    key, cell, size = push(prio, key, cell, size, p, change)
            code = head[s]
            while code >= 0:
                p = code // n_actions
                if not fixed[p]:
                    key, cell, size = push(prio, key, cell, size, p, change)
                code = link[NEXT, code]
    return key, cell, size, done
