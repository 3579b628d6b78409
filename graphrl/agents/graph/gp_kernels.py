"""Compiled elementwise parts of the local GP (`exploration.local_gp`), bit-identical.

Only subtractions, squares, sums of two or three squares in coordinate order (numpy's
``sum(axis=-1)`` of so few numbers adds them in order), one division and copies: IEEE
operations that numba performs exactly as numpy does. The einsum, exp and solve between
them stay numpy's. Three kernels go further, each used only where a probe at first use
finds it gives numpy's floats (`exploration.local_gp`): `kernel_arguments` and
`posterior_sums` repeat einsum's order of summation around numpy's exp and solve, and
`local_gp_fused` also does the exp and the solve (numba's, through scipy's LAPACK).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def pair_differences(train_x):
    """``train_x[:, :, None, :] - train_x[:, None, :, :]``, C-contiguous (m, k, k, d)."""
    m, k, d = train_x.shape
    out = np.empty((m, k, k, d))
    for a in range(m):
        for i in range(k):
            for j in range(k):
                for c in range(d):
                    out[a, i, j, c] = train_x[a, i, c] - train_x[a, j, c]
    return out


@njit(cache=True)
def _query_sq_dist(train_x, query, a, i):
    # |x_i - q|² in coordinate order, as numpy's sum(axis=-1) of so few numbers adds it
    s = 0.0
    for c in range(train_x.shape[2]):
        diff = train_x[a, i, c] - query[a, c]
        s = diff * diff if c == 0 else s + diff * diff
    return s


@njit(cache=True)
def _k_star_arguments(out, p, train_x, query, two_beta_sq):
    # -|x_i - q|² / (2β²) of every system's training points, into out[p:]
    m, k, _ = train_x.shape
    for a in range(m):
        for i in range(k):
            out[p] = -_query_sq_dist(train_x, query, a, i) / two_beta_sq
            p += 1


@njit(cache=True)
def exp_arguments(sq, train_x, query, two_beta_sq: float):
    """``-sq / (2β²)`` (m*k*k values), then ``-|x_i - q|² / (2β²)`` (m*k), in one array:
    the arguments of `se_kernel` for the Gram matrices and for k*."""
    m, k, _ = train_x.shape
    out = np.empty(m * k * k + m * k)
    p = 0
    for a in range(m):
        for i in range(k):
            for j in range(k):
                out[p] = -sq[a, i, j] / two_beta_sq
                p += 1
    _k_star_arguments(out, p, train_x, query, two_beta_sq)
    return out


@njit(cache=True)
def systems(e, train_y, prior_train, noise: float, m: int, k: int):
    """From the kernel values e (see `exp_arguments`): the Gram matrices plus noise on the
    diagonal (m, k, k), k* (m, k), and the right-hand sides [y - prior, k*] (m, k, 2)."""
    gram = np.empty((m, k, k))
    p = 0
    for a in range(m):
        for i in range(k):
            for j in range(k):
                # gram += noise * I: off the diagonal that adds 0.0, which changes nothing
                gram[a, i, j] = e[p] + noise if i == j else e[p]
                p += 1
    k_star = np.empty((m, k))
    rhs = np.empty((m, k, 2))
    for a in range(m):
        for i in range(k):
            k_star[a, i] = e[p]
            rhs[a, i, 0] = train_y[a, i] - prior_train[a, i]
            rhs[a, i, 1] = e[p]
            p += 1
    return gram, k_star, rhs


@njit(cache=True)
def _sq_dist(train_x, a, i, j):
    # |x_i - x_j|² as numpy's einsum("mijd,mijd->mij") adds it up on this machine's
    # baseline SIMD (two lanes): in 2-D p0 + p1, in 3-D (p0 + p2) + p1. Only d = 2 and 3
    # are compiled (`local_gp_fused`'s caller checks), and a probe checks the order
    d0 = train_x[a, i, 0] - train_x[a, j, 0]
    d1 = train_x[a, i, 1] - train_x[a, j, 1]
    if train_x.shape[2] == 2:
        return d0 * d0 + d1 * d1
    d2 = train_x[a, i, 2] - train_x[a, j, 2]
    return (d0 * d0 + d2 * d2) + d1 * d1


@njit(cache=True)
def kernel_arguments(query, train_x, two_beta_sq: float):
    """`exp_arguments` straight from the points: the square distances formed in place, in
    `_sq_dist`'s order (einsum's here, which a probe checks), with no (m, k, k, d)
    differences. For machines whose exp or LAPACK is not numba's: numpy's exp and solve
    run between this, `systems` and `posterior_sums`."""
    m, k, _ = train_x.shape
    sq = np.empty((m, k, k))
    for a in range(m):
        for i in range(k):
            for j in range(k):
                sq[a, i, j] = _sq_dist(train_x, a, i, j)
    return exp_arguments(sq, train_x, query, two_beta_sq)


@njit(cache=True)
def posterior_sums(prior_query, k_star, sol):
    """mean = V̂ + k*·sol₀ and var = max(1 - k*·sol₁, 0) (NaN stays NaN), the sums as
    `local_gp_fused` forms them (einsum's over a strided operand, from left to right)."""
    m, k = k_star.shape
    mean = np.empty(m)
    var = np.empty(m)
    for a in range(m):
        acc0 = 0.0
        acc1 = 0.0
        for i in range(k):
            acc0 += k_star[a, i] * sol[a, i, 0]
            acc1 += k_star[a, i] * sol[a, i, 1]
        mean[a] = prior_query[a] + (acc0 + 0.0)
        v = 1.0 - (acc1 + 0.0)
        var[a] = v if (v > 0.0 or v != v) else 0.0
    return mean, var


@njit(cache=True)
def local_gp_fused(query, train_x, train_y, prior_query, prior_train, two_beta_sq: float,
                   noise: float):
    """The whole of `local_gp` (mean, var) in one pass, system by system: the same float
    operations in the same order as its numpy calls (einsum's sums as `_sq_dist` says and,
    over a strided operand, from left to right; exp; LAPACK's gesv, which numba calls
    through scipy). `exploration.local_gp` uses it only after a probe came out equal."""
    m, k, _ = train_x.shape
    mean = np.empty(m)
    var = np.empty(m)
    gram = np.empty((k, k))
    k_star = np.empty(k)
    rhs = np.empty((k, 2))
    for a in range(m):
        for i in range(k):
            for j in range(k):
                e = np.exp(-_sq_dist(train_x, a, i, j) / two_beta_sq)
                gram[i, j] = e + noise if i == j else e
        for i in range(k):
            e = np.exp(-_query_sq_dist(train_x, query, a, i) / two_beta_sq)
            k_star[i] = e
            rhs[i, 0] = train_y[a, i] - prior_train[a, i]
            rhs[i, 1] = e
        sol = np.linalg.solve(gram, rhs)
        acc0 = 0.0
        acc1 = 0.0
        for i in range(k):
            acc0 += k_star[i] * sol[i, 0]
            acc1 += k_star[i] * sol[i, 1]
        mean[a] = prior_query[a] + (acc0 + 0.0)
        v = 1.0 - (acc1 + 0.0)
        var[a] = v if (v > 0.0 or v != v) else 0.0  # np.maximum(v, 0.0); NaN stays NaN
    return mean, var
