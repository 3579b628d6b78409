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


def test_without_the_probe_s_agreement_the_split_path_gives_the_same_floats(monkeypatch) -> None:
    """Where the fused kernel's floats differ from numpy's (another build of numpy or its
    LAPACK), `local_gp` keeps the numpy calls: both ways give the reference's floats."""
    from graphrl.agents.graph import exploration
    from graphrl.agents.graph.exploration import local_gp, local_gp_reference

    rng = np.random.default_rng(5)
    args = (rng.uniform(size=(9, 3)), rng.uniform(size=(9, 10, 3)), rng.normal(size=(9, 10)),
            rng.normal(size=9), rng.normal(size=(9, 10)), 0.15, 1e-3)
    ref = local_gp_reference(*args)
    # forcing the fused kernel on a machine where the probe found it different would fail
    for verdict in ((True, False) if exploration._fused_agrees() else (False,)):
        monkeypatch.setattr(exploration, "_FUSED", [verdict])
        got = local_gp(*args)
        assert np.array_equal(got.mean, ref.mean) and np.array_equal(got.var, ref.var)
