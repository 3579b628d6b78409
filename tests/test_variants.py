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


def _sweep_values(name: str) -> dict[str, list[str]]:
    """The comma-separated values of the groups an experiment file sweeps."""
    import yaml
    params = yaml.safe_load((Path(CONF_DIR) / "experiment" / f"{name}.yaml").read_text())
    params = params.get("hydra", {}).get("sweeper", {}).get("params", {})
    return {k: str(v).split(",") for k, v in params.items()
            if k in ("agent", "task", "variant", "ablation")}


@pytest.mark.slow
@pytest.mark.parametrize("name", EXPERIMENTS)
def test_every_swept_choice_of_every_experiment_composes(compose_cfg, name):
    from graphrl.app.config import agent_params
    from graphrl.params import ConfigError
    from graphrl.planners_known_map import is_planner, ompl_available

    for group, values in _sweep_values(name).items():
        for value in values:
            cfg = compose_cfg(f"experiment={name}", f"{group}={value}")
            if is_planner(agent_params(cfg)) and not ompl_available():
                # experiment=known_map without the optional package: one-line refusal
                with pytest.raises(ConfigError, match=r"graphrl\[ompl\]"):
                    check_config(cfg)
                continue
            check_config(cfg)


def test_the_maze_figure_3_runs_on_the_maze_with_maze_grids(compose_cfg):
    for name in ("fig3a", "fig3b"):
        assert compose_cfg(f"experiment={name}").task.start == [0.1, 0.1]  # puddle_maze
    agents = _sweep_values("fig3a")["agent"]
    assert {"graph", "uniform_500", "uniform_1000", "td"} <= set(agents)
    cells = [compose_cfg(f"agent={a}").agent.cells_per_axis ** 2
             for a in agents if a.startswith("ps_maze_")]
    assert len(cells) == 3 and cells == sorted(cells)
    assert _sweep_values("fig3b")["variant"] == ["none", "noise", "unknown_goal"]


def _leaves(node, prefix=""):
    """(dotted key, value) of every leaf; an empty mapping (an addition without keys) and
    None (one not composed) are leaves."""
    if isinstance(node, dict) and node:
        for k, v in node.items():
            yield from _leaves(v, f"{prefix}{k}.")
    else:
        yield prefix[:-1], node


def _changed(a, b) -> set[str]:
    """What differs between two agent configs: the top-level keys and the additions."""
    from omegaconf import OmegaConf
    a, b = (dict(_leaves(OmegaConf.to_container(c, resolve=True))) for c in (a, b))
    keys = {k for k in a.keys() | b.keys() if k.split(".")[0] != "name"
            and a.get(k, "<none>") != b.get(k, "<none>")}
    return {".".join(k.split(".")[:2]) if k.startswith("additions.") else k.split(".")[0]
            for k in keys}


@pytest.mark.slow
def test_ablation_switches_one_addition_off_each(compose_cfg):
    from graphrl.app.config import agent_params

    base = compose_cfg().agent
    for value in _sweep_values("ablation")["ablation"]:
        agent = compose_cfg("experiment=ablation", f"ablation={value}").agent
        changed = _changed(base, agent)
        if value == "none":
            assert not changed and agent.name == "graph"
        elif value == "paper":
            assert agent.name == "graph_paper" and changed == {"epsilon"} | {
                f"additions.{n}" for n in base.additions}
            assert agent_params(compose_cfg("experiment=ablation", "ablation=paper")
                                ).additions.composed() == []
        else:
            assert len(changed) == 1 and agent.name == f"graph-{value}", (value, changed)


@pytest.mark.slow
def test_maze_figure_3_sweeps_end_to_end(tmp_path):
    """experiment=fig3a and fig3b, 1 seed, a short budget, then the figure and table."""
    import subprocess
    import sys
    graphrl = str(Path(sys.executable).parent / "graphrl")
    common = ["seed=0", "train.max_training_time=15", f"oracle.cache_dir={tmp_path / 'c'}",
              "oracle.resolutions=[101,201]"]
    for name in ("fig3a", "fig3b"):
        out = tmp_path / name
        proc = subprocess.run([graphrl, "train", "-m", f"experiment={name}", *common,
                               f"hydra.sweep.dir={out}"], cwd=tmp_path, capture_output=True,
                              text=True, timeout=900)
        assert proc.returncode == 0, proc.stderr[-2000:]
        n = len(_sweep_values(name)[{"fig3a": "agent", "fig3b": "variant"}[name]])
        assert len(list(out.glob("*/metrics.parquet"))) == n
        proc = subprocess.run([graphrl, "plot", str(out), "--out", str(tmp_path / "f"),
                               "--name", name], cwd=tmp_path, capture_output=True, text=True,
                              timeout=300)
        assert proc.returncode == 0, proc.stderr[-2000:]
        assert (tmp_path / "f" / f"{name}.png").exists()
        assert "| puddle_maze | " in (tmp_path / "f" / f"{name}_summary.md").read_text()
