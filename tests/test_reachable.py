"""An episode time in which no path reaches the goal is refused up front, in one line, with
exit 2: below the straight line to the goal at v_max (with the config), or below what the
optimal cost at the task's largest cost rate takes (once the oracle is known). No shipped
experiment is refused."""

from __future__ import annotations

import itertools
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from hydra.core.override_parser.overrides_parser import OverridesParser
from typer.testing import CliRunner

from graphrl.app import config
from graphrl.app.cli import app
from graphrl.app.main import CONF_DIR, build_run_task, check_config
from graphrl.params import ConfigError
from graphrl.reachable import (
    NOISE_SIGMAS,
    ORACLE_MARGIN,
    check_episode_time,
    check_episode_time_oracle,
    cost_bound_time,
    straight_line_time,
)


def test_the_straight_line_is_the_distance_to_the_goal_at_v_max(compose_cfg):
    task = build_run_task(compose_cfg("task.v_max=2"))
    p = task.prior
    distance = float(p.goal.distance(p.start))
    assert distance > 0.1
    assert straight_line_time(task) == pytest.approx(distance / 2.0)
    # velocity noise can move faster than commanded: the bound allows for it
    noisy = straight_line_time(task, 0.1)
    assert noisy == pytest.approx(distance / 2.0 / (1 + NOISE_SIGMAS * 0.1 * np.sqrt(2)))


def test_an_episode_shorter_than_the_straight_line_is_refused(compose_cfg):
    bound = straight_line_time(build_run_task(compose_cfg()))
    with pytest.raises(ConfigError, match=r"task.max_episode_time=0.01 is below the optimal "
                       r"path's time \(at least .* s: the straight line from the start to the "
                       r"goal at v_max\): the goal cannot be reached; allowed: >= "):
        check_config(compose_cfg("task.max_episode_time=0.01"))
    allowed = float(str(_refusal(compose_cfg, 0.01)).rsplit(">= ", 1)[1])
    assert bound <= allowed < bound + 0.01  # rounded up: the value it names is allowed
    check_config(compose_cfg(f"task.max_episode_time={allowed}"))


def _refusal(compose_cfg, t: float) -> ConfigError:
    with pytest.raises(ConfigError) as err:
        check_config(compose_cfg(f"task.max_episode_time={t}"))
    return err.value


def test_the_arm_is_refused_by_its_joint_space_distance_at_v_max(compose_cfg):
    task = build_run_task(compose_cfg("task=arm3"))
    bound = straight_line_time(task)
    assert 0 < bound < task.max_episode_time
    with pytest.raises(ConfigError, match="task.max_episode_time=0.5 is below"):
        check_episode_time(build_run_task(compose_cfg("task=arm3", "task.max_episode_time=0.5")))


def test_the_command_line_refuses_in_one_line_with_exit_2(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, ["train", "task.max_episode_time=0.01", "progress=false"])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: task.max_episode_time=0.01 is "
                                                   "below the optimal path's time"), lines
    assert not (tmp_path / "outputs").exists()
    # a sweep names the job
    result = CliRunner().invoke(app, ["train", "-m", "task.max_episode_time=20,0.01",
                                      "--cfg", "job"])
    assert result.exit_code == 2
    assert result.stderr.strip().startswith("error: job 1 (task.max_episode_time=0.01): "
                                            "task.max_episode_time=0.01 is below")


def test_the_optimal_cost_bounds_every_path_time(compose_cfg):
    # no puddles: the cost rate is 1, so every path to the goal takes at least the optimal
    # cost (the oracle's, less its margin) in seconds
    task = build_run_task(compose_cfg("task.puddles=[]", "task.max_episode_time=0.5"))
    assert task.max_cost_rate == 1.0
    oracle = {"optimal_return": -0.8, "converged": True}
    assert cost_bound_time(task, oracle) == pytest.approx(0.8 * (1 - ORACLE_MARGIN))
    with pytest.raises(ConfigError, match=r"=0.5 is below the optimal path's time \(at least "
                       r"0.76 s: the optimal cost 0.8000 at a cost rate of at most 1\)"):
        check_episode_time_oracle(task, oracle)
    # an oracle that failed its check may be off by more than the margin: not refused
    assert cost_bound_time(task, oracle | {"converged": False}) is None
    check_episode_time_oracle(task, oracle | {"converged": False})
    check_episode_time_oracle(task, {"optimal_return": -0.5, "converged": True})
    # the puddles' cost rate is at most 1 + penalty x the deepest depth (a radius)
    classic = build_run_task(compose_cfg("task=puddle"))
    radii = [q.radius for q in config.task_params(compose_cfg("task=puddle")).puddles]
    assert classic.max_cost_rate == pytest.approx(1 + 400.0 * max(radii))
    assert build_run_task(compose_cfg("task=arm3")).max_cost_rate is None


def _jobs(experiment: str) -> list[list[str]]:
    """The experiment's sweep, one job per distinct task (agents and seeds do not change
    the task, the controller or the variant)."""
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        master = compose(config_name="train", overrides=[f"experiment={experiment}"],
                         return_hydra_config=True)
    params = [f"{k}={v}" for k, v in (master.hydra.sweeper.params or {}).items()
              if not str(k).startswith(("agent", "seed", "+agent"))]
    parsed = OverridesParser.create().parse_overrides(params)
    choices = [[f"{o.get_key_element()}={v}" for v in o.sweep_string_iterator()]
               if o.is_sweep_override() else [o.input_line] for o in parsed]
    return [list(c) for c in itertools.product(*choices)]


@pytest.mark.parametrize("experiment", sorted(
    p.stem for p in (Path(CONF_DIR) / "experiment").glob("*.yaml")))
def test_no_experiment_is_refused(experiment):
    for job in _jobs(experiment):
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            cfg = compose(config_name="train", overrides=[f"experiment={experiment}", *job])
        task = build_run_task(cfg)
        noise = config.variant_params(cfg).velocity_noise
        check_episode_time(task, noise)
        # with room to spare: the bound is far below every experiment's episode time
        assert straight_line_time(task, noise) < 0.5 * task.max_episode_time, job
