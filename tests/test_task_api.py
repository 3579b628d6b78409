"""Tasks written in Python (graphrl/tasks/api.py): a config names a task class by import
path (`_target_`); examples/walls is one, found through --config-dir."""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
from hydra import compose, initialize_config_dir
from typer.testing import CliRunner

from graphrl.app import config
from graphrl.app.cli import app
from graphrl.app.main import CONF_DIR, build_run_task, check_config
from graphrl.params import ConfigError
from graphrl.tasks.base import EnvironmentInterface

WALLS = Path(__file__).resolve().parent.parent / "examples" / "walls"


@pytest.fixture(autouse=True)
def _restore_import_state(monkeypatch):
    # the look-up of a task module may extend sys.path; each test starts afresh
    monkeypatch.setattr(sys, "path", list(sys.path))
    monkeypatch.setattr(config, "IMPORT_DIRS", [])
    yield
    sys.modules.pop("walls", None)
    sys.modules.pop("nocost_task", None)


def compose_walls(tmp_path, *overrides):
    config.IMPORT_DIRS[:] = [str(WALLS)]  # what the CLI's pre-check does for --config-dir
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name="train", overrides=[
            f"hydra.searchpath=[file://{WALLS}]", "task=my_walls", "progress=false",
            f"oracle.cache_dir={tmp_path / 'cache'}", *overrides])


def test_walls_task_from_its_config(tmp_path):
    cfg = compose_walls(tmp_path)
    check_config(cfg)
    task = build_run_task(cfg)
    assert task.prior.dim == 2 and task.max_episode_time == 30.0
    # the hidden side: the cost map for the oracle, the walls as its obstacles
    np.testing.assert_array_equal(task.cost_rate(np.array([[0.1, 0.1], [0.6, 0.6]])), [1, 5])
    assert task.blocked(np.array([[0.33, 0.3], [0.33, 0.8]])).tolist() == [True, False]
    # the agent's side: a move into the first wall stops dead in front of it
    env = task.environment(np.random.default_rng(0))
    assert isinstance(env, EnvironmentInterface)
    env.reset()
    tr = env.execute(task.prior.controller, np.array([0.5, 0.1]))
    assert tr.state[0] < 0.30 and tr.state[0] > 0.29 and tr.reward < 0
    assert tr.state[1] == pytest.approx(0.1)


def test_walls_oracle_goes_around_the_walls(tmp_path):
    from graphrl.oracle.fmm import oracle_return

    task = build_run_task(compose_walls(tmp_path))
    p = task.prior
    sol = oracle_return(task.cost_rate, p.goal.signed_distance, p.lo, p.hi, p.start,
                        (101, 201), blocked=task.blocked)
    straight = np.linalg.norm(np.array([0.9, 0.9]) - p.start) - 0.06
    assert sol.optimal_return < -1.5 * straight  # the walls force a detour


def test_walls_bad_values_name_their_key(tmp_path):
    for override, needle in [("task.cost_map=[[1,0.5]]", "task.cost_map"),
                             ("task.start=[0.33,0.3]", "inside an obstacle"),
                             ("task.walls=[{lo:[0.5,0.5],hi:[0.4,0.6]}]", "task.walls[0]"),
                             ("+task.colour=red", "task.colour is not a key of WallsTask")]:
        with pytest.raises(ConfigError, match=needle.replace("[", r"\[")):
            check_config(compose_walls(tmp_path, override))


def _cli(tmp_path, monkeypatch, *args):
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, ["train", *args, "progress=false",
                                      f"oracle.cache_dir={tmp_path / 'cache'}"])
    return result


def test_cli_refuses_a_target_that_cannot_be_imported(tmp_path, monkeypatch):
    result = _cli(tmp_path, monkeypatch, "--config-dir", str(WALLS), "task=my_walls",
                  "task._target_=walls_nowhere.WallsTask")
    assert result.exit_code == 2 and "Traceback" not in result.stderr
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "task._target_='walls_nowhere.WallsTask' cannot be imported" \
        in lines[0], result.stderr
    result = _cli(tmp_path, monkeypatch, "--config-dir", str(WALLS), "task=my_walls",
                  "task._target_=walls.Wall")
    assert result.exit_code == 2 and "is not a task class" in result.stderr
    assert not (tmp_path / "outputs").exists()


def test_user_module_in_own_config_dir_and_an_oracle_that_cannot(tmp_path, monkeypatch):
    mine = tmp_path / "mine"
    (mine / "task").mkdir(parents=True)
    (mine / "nocost_task.py").write_text(
        "import dataclasses\n"
        "import sys\n"
        f"sys.path.append({str(WALLS)!r})\n"
        "from walls import WallsTask\n\n\n"
        "@dataclasses.dataclass(frozen=True)\n"
        "class NoCost(WallsTask):\n"
        "    def build(self, controller, variant, name):\n"
        "        return dataclasses.replace(super().build(controller, variant, name),\n"
        "                                   cost_rate=None)\n")
    walls_yaml = (WALLS / "task" / "my_walls.yaml").read_text()
    (mine / "task" / "nocost.yaml").write_text(
        walls_yaml.replace("_target_: walls.WallsTask", "_target_: nocost_task.NoCost"))
    result = _cli(tmp_path, monkeypatch, f"hydra.searchpath=[file://{mine}]", "task=nocost")
    assert result.exit_code == 2 and "Traceback" not in result.stderr
    assert result.stderr.strip().splitlines() == [
        "error: oracle: the task provides no cost rate (Task.cost_rate), so its optimal "
        "return cannot be computed"]
    result = CliRunner().invoke(app, ["oracle", f"hydra.searchpath=[file://{mine}]",
                                      "task=nocost"])
    assert result.exit_code == 2 and "provides no cost rate" in result.stderr
    assert not (tmp_path / "outputs").exists()


@pytest.mark.slow
def test_train_walls_from_the_shell(tmp_path):
    import subprocess

    graphrl = str(Path(sys.executable).parent / "graphrl")
    proc = subprocess.run([graphrl, "train", "--config-dir", str(WALLS), "task=my_walls",
                           "train.max_training_time=30", "oracle.resolutions=[101,201]",
                           f"oracle.cache_dir={tmp_path / 'cache'}", "progress=false",
                           f"hydra.run.dir={tmp_path / 'run'}"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "run" / "metrics.parquet").exists() and "optimum" in proc.stdout
    # evaluate finds the task class where the run found it (its Hydra snapshot)
    proc = subprocess.run([graphrl, "evaluate", str(tmp_path / "run")], cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0 and "(my_walls/graph seed 0)" in proc.stdout, proc.stderr
