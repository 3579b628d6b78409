"""The compiled sample_new_node and admissible against their numpy definitions."""

from __future__ import annotations

import numpy as np
import pytest

from graphrl.agents.graph import sampling


@pytest.mark.parametrize("task", ["puddle", "arm3"])
def test_compiled_sampling_draws_and_computes_as_numpy(compose_cfg, task) -> None:
    from graphrl.app.main import build_run_task

    prior = build_run_task(compose_cfg(f"task={task}")).prior
    a, b = np.random.default_rng(7), np.random.default_rng(7)
    span = prior.hi - prior.lo
    for k in range(300):
        here = prior.lo + span * a.uniform(size=prior.dim)
        b.uniform(size=prior.dim)
        n = 1 + k % 12
        t_lo, t_hi = sorted(a.uniform(0.001, 0.5, 2))
        b.uniform(0.001, 0.5, 2)
        if k % 5 == 0:
            t_lo, t_hi = t_hi, t_lo  # either order is allowed
        got = sampling.sample_new_node(prior, a, here, n, t_lo, t_hi)
        want = sampling.sample_new_node_reference(prior, b, here, n, t_lo, t_hi)
        assert got.tobytes() == want.tobytes()
        # candidates on the box's faces and within δ of `here` too
        cand = np.vstack([got, prior.lo, prior.hi, here + prior.controller.delta / 2])
        assert (sampling.admissible(prior, here, cand)
                == sampling.admissible_reference(prior, here, cand)).all()
    assert a.uniform() == b.uniform()  # the generators end in the same state


def test_a_prior_with_its_own_local_model_keeps_it(puddle_task) -> None:
    import dataclasses

    from graphrl.tasks.base import Prior

    class Drifting(Prior):
        @staticmethod
        def local_model(x, u, t):
            return x + u * np.asarray(t)[..., None] + 0.01

    prior = Drifting(**{f.name: getattr(puddle_task.prior, f.name)
                        for f in dataclasses.fields(Prior)})
    here = np.array([0.5, 0.5])
    got = sampling.sample_new_node(prior, np.random.default_rng(1), here, 5, 0.1, 0.2)
    plain = sampling.sample_new_node(puddle_task.prior, np.random.default_rng(1), here, 5,
                                     0.1, 0.2)
    assert np.allclose(got, plain + 0.01)
