"""The exploration GP against a direct numpy solve."""

from __future__ import annotations

import numpy as np

from graphrl.agents.graph.exploration import local_gp


def direct_gp(x, X, y, m_x, m_X, beta, noise):
    def k(a, b):
        d2 = np.sum((a[:, None, :] - b[None, :, :]) ** 2, axis=-1)
        return np.exp(-d2 / (2 * beta ** 2))
    K = k(X, X) + noise * np.eye(len(X))
    ks = k(x[None], X)[0]
    mean = m_x + ks @ np.linalg.inv(K) @ (y - m_X)
    var = 1.0 - ks @ np.linalg.inv(K) @ ks
    return mean, var


def test_local_gp_matches_direct_solve(rng):
    m, k, d = 7, 5, 2
    query = rng.uniform(size=(m, d))
    train_x = rng.uniform(size=(m, k, d))
    train_y = -rng.uniform(1, 2, size=(m, k))
    prior_q, prior_t = -rng.uniform(size=m), -rng.uniform(size=(m, k))
    pred = local_gp(query, train_x, train_y, prior_q, prior_t, beta=0.3, noise=1e-3)
    for i in range(m):
        mean, var = direct_gp(query[i], train_x[i], train_y[i], prior_q[i], prior_t[i], 0.3, 1e-3)
        np.testing.assert_allclose(pred.mean[i], mean, rtol=1e-9)
        np.testing.assert_allclose(pred.var[i], var, rtol=1e-7, atol=1e-12)


def test_far_from_data_returns_to_prior(rng):
    train_x = rng.uniform(size=(1, 4, 2))
    pred = local_gp(np.array([[50.0, 50.0]]), train_x, np.full((1, 4), -3.0),
                    np.array([-0.5]), np.zeros((1, 4)), beta=0.1, noise=1e-3)
    assert abs(pred.mean[0] + 0.5) < 1e-12
    assert abs(pred.var[0] - 1.0) < 1e-12


def test_variance_falls_near_data():
    train_x = np.array([[[0.0, 0.0], [1.0, 1.0]]])
    y, prior = np.array([[-2.0, -2.0]]), np.zeros((1, 2))
    near = local_gp(np.array([[0.01, 0.0]]), train_x, y, np.zeros(1), prior, 0.1, 1e-3)
    far = local_gp(np.array([[0.3, 0.0]]), train_x, y, np.zeros(1), prior, 0.1, 1e-3)
    assert near.var[0] < 0.02 < far.var[0]
    assert near.mean[0] < far.mean[0] <= 0.0  # near a poor node the prediction is poor


def test_local_gp_is_its_numpy_reference_bit_for_bit() -> None:
    from graphrl.agents.graph.exploration import local_gp, local_gp_reference

    rng = np.random.default_rng(4)
    for _ in range(2000):
        m, k, d = int(rng.integers(1, 20)), int(rng.integers(1, 11)), int(rng.choice([2, 3]))
        train_x = rng.uniform(0, 1, (m, k, d)) * rng.choice([1.0, 0.05])
        query = rng.uniform(0, 1, (m, d)) * rng.choice([1.0, 0.05])
        train_y, prior_train = rng.normal(size=(m, k)), rng.normal(size=(m, k))
        prior_query = rng.normal(size=m)
        beta, noise = float(rng.choice([0.05, 0.2])), float(rng.choice([1e-3, 1e-2]))
        a = local_gp(query, train_x, train_y, prior_query, prior_train, beta, noise)
        b = local_gp_reference(query, train_x, train_y, prior_query, prior_train, beta, noise)
        assert np.array_equal(a.mean, b.mean) and np.array_equal(a.var, b.var)


def test_every_path_the_probe_allows_gives_the_reference_s_floats(monkeypatch) -> None:
    """Where a compiled kernel's floats differ from numpy's (another build of numpy or its
    LAPACK), `local_gp` keeps the numpy calls: every path the probe allows here, and the
    split path, give the reference's floats."""
    from graphrl.agents.graph import exploration
    from graphrl.agents.graph.exploration import local_gp, local_gp_reference

    rng = np.random.default_rng(5)
    allowed = exploration._compiled_paths()
    assert allowed[-1] == "split" and set(allowed) <= {"fused", "parts", "split"}
    for d in (2, 3):
        args = (rng.uniform(size=(9, d)), rng.uniform(size=(9, 10, d)),
                rng.normal(size=(9, 10)), rng.normal(size=9), rng.normal(size=(9, 10)),
                0.15, 1e-3)
        ref = local_gp_reference(*args)
        # forcing a kernel on a machine where the probe found it different would fail
        for path in allowed:
            monkeypatch.setattr(exploration, "_AGREE", [(path,)])
            got = local_gp(*args)
            assert np.array_equal(got.mean, ref.mean) and np.array_equal(got.var, ref.var)


def test_the_parts_kernels_are_the_split_path_s_arithmetic() -> None:
    """`kernel_arguments` is `exp_arguments` of einsum's square distances, and
    `posterior_sums` the two einsums and the clip, wherever einsum sums in the order
    `_sq_dist` states (the probe's condition for using them)."""
    from graphrl.agents.graph import gp_kernels

    rng = np.random.default_rng(6)
    for d in (2, 3):
        x, q = rng.uniform(size=(20, 8, d)) * 0.1, rng.uniform(size=(20, d)) * 0.1
        diff = gp_kernels.pair_differences(x)
        sq = np.einsum("mijd,mijd->mij", diff, diff)
        p = diff * diff
        order = p[..., 0] + p[..., 1] if d == 2 else (p[..., 0] + p[..., 2]) + p[..., 1]
        want = gp_kernels.exp_arguments(sq, x, q, 0.02)
        got = gp_kernels.kernel_arguments(q, x, 0.02)
        if np.array_equal(sq, order):  # einsum's order here is the one compiled
            assert np.array_equal(got, want)
        else:
            np.testing.assert_allclose(got, want, rtol=1e-14)
    k_star, sol = rng.uniform(size=(30, 10)), rng.normal(size=(30, 10, 2))
    sol[0, :, 1] = 10.0  # a variance below 0 is clipped
    sol[1, 0, 1] = np.nan  # and NaN stays NaN
    prior = rng.normal(size=30)
    mean, var = gp_kernels.posterior_sums(prior, k_star, sol)
    np.testing.assert_allclose(mean, prior + np.einsum("mk,mk->m", k_star, sol[..., 0]),
                               rtol=1e-14)
    want_var = np.maximum(1.0 - np.einsum("mk,mk->m", k_star, sol[..., 1]), 0.0)
    assert var[0] == 0.0 and np.isnan(var[1])
    np.testing.assert_allclose(var, want_var, rtol=1e-14)
