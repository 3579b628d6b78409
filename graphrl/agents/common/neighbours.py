"""Nearest-node queries by brute force (numba), answering exactly as scipy's cKDTree would.

The graph has a few thousand nodes at most and gains one at a time, so a kd-tree is rebuilt
after nearly every insertion and each query pays cKDTree's per-call overhead; a compiled
scan over all nodes is cheaper. The answers must be cKDTree's: the scans compute squared
distances as sums of squared differences, which can differ from cKDTree's in the last bit,
so every answer a last-bit change could alter (two of the k + 1 nearest closer than a
relative 1e-9, a point within a relative 1e-9 of a ball's radius) is flagged `ambiguous`
and the caller asks the kd-tree instead. Otherwise the order by distance is unique and any
exact method gives the same indices.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# squared distances closer than this (relative) are treated as possibly tied
TIE = 1e-9


@njit(cache=True, inline="always")
def _sq(pos, i, x):
    # |x - pos[i]|², coordinates summed in order
    s = 0.0
    for j in range(pos.shape[1]):
        diff = x[j] - pos[i, j]
        s += diff * diff
    return s


@njit(cache=True)
def sq_dist(pos, x):
    """Squared Euclidean distance of x (d,) to each row of pos (n, d)."""
    out = np.empty(pos.shape[0])
    for i in range(pos.shape[0]):
        out[i] = _sq(pos, i, x)
    return out


@njit(cache=True)
def k_nearest(pos, queries, k: int):
    """Indices (m, k) of the k nearest rows of pos, nearest first, and whether any query's
    answer is ambiguous (a near-tie among its k + 1 nearest). Needs k <= len(pos)."""
    n = pos.shape[0]
    m = queries.shape[0]
    kk = min(k + 1, n)  # the (k+1)-th decides whether the k-th is unique
    idx = np.empty((m, k), dtype=np.int64)
    best_s = np.empty(kk)
    best_i = np.empty(kk, dtype=np.int64)
    ambiguous = False
    for q in range(m):
        filled = 0
        x = queries[q]
        for i in range(n):
            v = _sq(pos, i, x)  # sq_dist's sum, formed in place (no array per query)
            if filled == kk and v >= best_s[kk - 1]:
                continue
            # insertion into the sorted buffer (ties keep the earlier index first)
            j = filled if filled < kk else kk - 1
            while j > 0 and best_s[j - 1] > v:
                best_s[j] = best_s[j - 1]
                best_i[j] = best_i[j - 1]
                j -= 1
            best_s[j] = v
            best_i[j] = i
            if filled < kk:
                filled += 1
        for j in range(kk - 1):
            if not best_s[j + 1] - best_s[j] > TIE * best_s[j + 1]:
                ambiguous = True
        for j in range(k):
            idx[q, j] = best_i[j]
    return idx, ambiguous


@njit(cache=True)
def within(pos, x, radius: float):
    """Indices (ascending) of the rows of pos within `radius` of x, and whether a point lies
    so close to the sphere that the kd-tree's own rounding decides."""
    s = sq_dist(pos, x)
    r2 = radius * radius
    lo, hi = r2 * (1.0 - TIE), r2 * (1.0 + TIE)
    out = np.empty(len(s), dtype=np.int64)
    m = 0
    ambiguous = False
    for i in range(len(s)):
        if s[i] <= hi:
            if s[i] >= lo:
                ambiguous = True
            out[m] = i
            m += 1
    return out[:m], ambiguous
