"""Variants (noise, unknown goal) and the experiment configs."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from graphrl.app.main import CONF_DIR, build_run_task, check_config, run_train

EXPERIMENTS = sorted(p.stem for p in (Path(CONF_DIR) / "experiment").glob("*.yaml"))


@pytest.mark.parametrize("name", EXPERIMENTS)
def test_every_experiment_composes(compose_cfg, name):
    cfg = compose_cfg(f"experiment={name}")
    check_config(cfg)
    assert cfg.progress is False


def test_noise_variant_selects_feedback_and_averages(compose_cfg):
    cfg = compose_cfg("variant=noise")
    assert cfg.controller.feedback is True and cfg.train.eval_rollouts == 10
    task = build_run_task(cfg)
    assert task.prior.controller.feedback


@pytest.mark.slow
def test_noise_is_seeded_and_reproducible(compose_cfg, tmp_path):
    overrides = ("variant=noise", "train.max_training_time=30", "train.eval_rollouts=3")
    for name, seed in (("a", 1), ("b", 1), ("c", 2)):
        run_train(compose_cfg(*overrides, f"seed={seed}"), tmp_path / name)
    a, b, c = (pd.read_parquet(tmp_path / n / "metrics.parquet").drop(columns="wall_time")
               for n in "abc")
    pd.testing.assert_frame_equal(a, b)
    assert not a.equals(c)
    assert (a.eval_rollouts == 3).all() and a.agent.iloc[0] == "graph+noise"


def test_noise_perturbs_the_motion(compose_cfg):
    task = build_run_task(compose_cfg("variant=noise"))
    ends = []
    for seed in (0, 1):
        env = task.environment(np.random.default_rng(seed))
        env.reset()
        ends.append(env.execute(task.prior.controller, np.array([0.25, 0.3])).state)
    assert not np.allclose(ends[0], ends[1])
    # the feedback controller still arrives within δ of its target
    assert all(np.linalg.norm(e - [0.25, 0.3]) <= task.prior.controller.delta for e in ends)


def test_unknown_goal_gives_no_value_estimate(compose_cfg):
    task = build_run_task(compose_cfg("variant=unknown_goal"))
    assert not task.prior.goal_known
    pts = np.random.default_rng(0).uniform(size=(5, 2))
    np.testing.assert_array_equal(task.prior.optimistic_value(pts), 0.0)
