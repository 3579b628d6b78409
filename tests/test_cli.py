"""End to end through the command line, and run-level reproducibility."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from graphrl.app.cli import app
from graphrl.app.main import run_train

GRAPHRL = str(Path(sys.executable).parent / "graphrl")


def graphrl(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([GRAPHRL, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600)


def fast(tmp_path: Path) -> list[str]:
    return ["oracle.resolutions=[101,201]", f"oracle.cache_dir={tmp_path / 'cache'}",
            "progress=false"]


@pytest.mark.slow
def test_same_seed_identical_results(compose_cfg, tmp_path):
    cfg = compose_cfg("train.max_training_time=40", "seed=7")
    run_train(cfg, tmp_path / "a")
    run_train(cfg, tmp_path / "b")
    a = pd.read_parquet(tmp_path / "a" / "metrics.parquet")
    b = pd.read_parquet(tmp_path / "b" / "metrics.parquet")
    # wall-clock time is the one column that measures the machine, not the run
    pd.testing.assert_frame_equal(a.drop(columns="wall_time"), b.drop(columns="wall_time"))
    for name in ("graph_nodes", "graph_edges", "best_path"):
        assert pq.read_table(tmp_path / "a" / f"{name}.parquet").equals(
            pq.read_table(tmp_path / "b" / f"{name}.parquet"))
    other = compose_cfg("train.max_training_time=40", "seed=8")
    run_train(other, tmp_path / "c")
    c = pd.read_parquet(tmp_path / "c" / "metrics.parquet")
    assert not c.drop(columns="wall_time").equals(a.drop(columns="wall_time"))


@pytest.mark.slow
@pytest.mark.parametrize("agent", ["graph", "ps_coarse"])
def test_evaluating_by_training_time_adds_rows_and_changes_no_learning(compose_cfg, tmp_path,
                                                                        agent):
    base = ("train.max_training_time=60", "seed=3", f"agent={agent}")
    run_train(compose_cfg(*base), tmp_path / "a")
    run_train(compose_cfg(*base, "train.eval_every_time=2"), tmp_path / "b")
    a = pd.read_parquet(tmp_path / "a" / "metrics.parquet").drop(columns="wall_time")
    b = pd.read_parquet(tmp_path / "b" / "metrics.parquet").drop(columns="wall_time")
    assert len(b) > len(a)
    # each added evaluation follows the episode that took training time past a multiple of
    # 2 s; the others are every 5 episodes, as before
    t, ep = b.training_time.to_numpy(), b.episode.to_numpy()
    assert ((t[1:-1] // 2 > t[:-2] // 2) | (ep[1:-1] % 5 == 0)).all()
    assert (t[1:-1] // 2 > t[:-2] // 2).sum() > len(a)
    # the rows of the episodes both evaluated are the same: evaluating reads, never learns
    shared = b[b.episode.isin(a.episode)].reset_index(drop=True)
    pd.testing.assert_frame_equal(a, shared)
    assert pq.read_table(tmp_path / "a" / "best_path.parquet").equals(
        pq.read_table(tmp_path / "b" / "best_path.parquet"))


def test_metrics_schema(compose_cfg, tmp_path):
    run_train(compose_cfg("train.max_training_time=2"), tmp_path)
    table = pq.read_table(tmp_path / "metrics.parquet")
    for col in ("task", "agent", "seed", "episode", "training_time", "eval_return",
                "eval_reached_goal", "optimal_return", "n_nodes", "n_edges", "wall_time"):
        assert col in table.column_names
    assert str(table.schema.field("task").type) == "string"
    meta = json.loads((tmp_path / "run.json").read_text())
    assert meta["seed"] == 0 and meta["config"]["task"]["penalty"] == 400.0
    # what besides config and seed decides the floats, for comparing runs across machines
    floats = meta["floats"]
    assert floats["numpy"] == np.__version__ and floats["scipy"] and floats["numba"]
    assert floats["gp_path"] in ("fused", "parts", "split")  # the graph agent asked the probe
    assert isinstance(floats["numpy_simd"], list) and floats["cpu"]
    assert not list(tmp_path.glob(".*.tmp"))  # no temporary files left behind


@pytest.mark.slow
@pytest.mark.parametrize("seed", [0, 1, 2])  # the bound holds on every seed
def test_train_cli_reaches_goal_and_evaluate_reproduces(tmp_path, seed):
    run_dir = tmp_path / "run"
    proc = graphrl("train", "train.max_training_time=120", f"seed={seed}",
                   f"hydra.run.dir={run_dir}",
                   *fast(tmp_path), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    metrics = pd.read_parquet(run_dir / "metrics.parquet")
    last = metrics.iloc[-1]
    assert bool(last.eval_reached_goal)
    assert last.eval_return > 1.5 * last.optimal_return  # within 50 % after 120 s
    assert (run_dir / ".hydra" / "config.yaml").exists()
    ev = graphrl("evaluate", str(run_dir), cwd=tmp_path)
    assert ev.returncode == 0, ev.stderr
    assert f"return {last.eval_return:.6f}" in ev.stdout


@pytest.mark.parametrize("override, needle", [
    ("task.penaltyx=3", "task.penaltyx"),          # mistyped key
    ("task.penalty=-1", "task.penalty=-1"),        # out of range
    ("task.combine=mean", "task.combine='mean'"),  # not one of the choices
    ("task.start=[1.5,0.5]", "task.start=[1.5, 0.5]"),
    ("agent.epsilon=abc", "agent.epsilon=abc"),    # wrong type
    ("task=nosuchtask", "task=nosuchtask: no such preset in the config group 'task'"),
    # a key the selected agent does not read: PS has no exploration schedules
    ("agent=ps_fine schedule.t_min.start=99", "schedule.t_min.start"),
    ("agent=ps_fine agent.schedule.t_min.start=99", "agent.schedule"),
    ("agent.additions.blocked_cones.radius=-1",
     "agent.additions.blocked_cones.radius=-1.0 is out of range"),
    ("agent.additions.path_refinement.factor=0",
     "agent.additions.path_refinement.factor=0.0 is out of range"),
    ("agent.additions.shortcuts.region=circle",
     "agent.additions.shortcuts.region='circle' is not one of"),
    ("agent.additions.shortcuts.final_spacing=0",
     "agent.additions.shortcuts.final_spacing=0.0 is out of range"),
    ("agent.additions.nosuch=1", "not a key of the config; agent.additions has: blocked_cones"),
    ("agent/additions=[nosuch]", "Could not load 'agent/additions/nosuch'"),
    # a key of an addition graph_paper does not compose
    ("agent=graph_paper agent.additions.shortcuts.candidates=2",
     "the addition 'shortcuts' is not composed in agent=graph_paper"),
    ("agent.heuristic_weight=2", "agent.heuristic_weight is not a key of the config; agent has:"),
    ("agent.schedule.theta_exp_min.end=2", "agent.schedule.theta_exp_min.end=2.0 is out of range"),
])
def test_bad_override_exits_2_with_one_line(tmp_path, monkeypatch, override, needle):
    # in-process (the pre-check fails before Hydra starts); the shell is tested below
    monkeypatch.chdir(tmp_path)
    result = CliRunner().invoke(app, ["train", *override.split(), *fast(tmp_path)])
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and needle in lines[0], result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "outputs" / "runs").exists()


@pytest.mark.slow
def test_bad_override_from_the_shell_exits_2_with_one_line(tmp_path):
    proc = graphrl("train", "task.penalty=-1", *fast(tmp_path), cwd=tmp_path)
    assert proc.returncode == 2 and "Traceback" not in proc.stderr
    assert proc.stderr.strip().splitlines() == [
        "error: task.penalty=-1.0 is out of range: must be >= 0"]


@pytest.mark.slow
def test_evaluate_missing_run_dir_exits_2(tmp_path):
    proc = graphrl("evaluate", str(tmp_path / "nope"), cwd=tmp_path)
    assert proc.returncode == 2
    assert len(proc.stderr.strip().splitlines()) == 1 and "nope" in proc.stderr


@pytest.mark.slow
def test_cfg_job_prints_config(tmp_path):
    proc = graphrl("train", "--cfg", "job", "task.penalty=7", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert "penalty: 7" in proc.stdout


@pytest.mark.slow
def test_oracle_cli_writes_oracle_json(tmp_path):
    out = tmp_path / "oracle"
    proc = graphrl("oracle", f"hydra.run.dir={out}", "oracle.resolutions=[201,401]",
                   f"oracle.cache_dir={tmp_path / 'cache'}", cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    data = json.loads((out / "oracle.json").read_text())
    assert data["optimal_return"] == pytest.approx(-1.2034, rel=0.01)
    assert data["grid_size"] == [401, 401] and data["refinement_difference"] < 0.01


@pytest.mark.slow
def test_multirun_sweep_end_to_end(tmp_path):
    sweep = tmp_path / "sweep"
    proc = graphrl("train", "-m", "seed=0,1", "train.max_training_time=30",
                   f"hydra.sweep.dir={sweep}", *fast(tmp_path), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    runs = sorted(sweep.glob("*/metrics.parquet"))
    assert len(runs) == 2
    seeds = {int(pd.read_parquet(r).seed.iloc[0]) for r in runs}
    assert seeds == {0, 1}
    table = graphrl("summary", str(sweep), cwd=tmp_path)
    assert table.returncode == 0 and "of 2 reached)" in table.stdout


@pytest.mark.slow
def test_version_and_help_without_schemas(tmp_path):
    from importlib.metadata import version

    out = graphrl("--version", cwd=tmp_path)
    assert out.returncode == 0 and out.stdout.strip() == f"graphrl {version('graphrl')}"
    helped = graphrl("train", "--help", cwd=tmp_path)
    assert helped.returncode == 0
    groups = {line.split(": ")[0]: line.split(": ")[1].split(", ")
              for line in helped.stdout.splitlines() if line.startswith(("agent: ", "task: "))}
    assert "graph_paper" in groups["agent"] and "puddle_maze" in groups["task"]
    assert "_schema" not in helped.stdout  # typed schemas, not choices


@pytest.mark.slow
def test_a_single_run_records_hydra_s_mode_as_hydra_does(tmp_path):
    """The console script skips Hydra's composition for `get_mode` (cli._mode_known) and the
    interpreter's teardown (cli.main): the run's Hydra record is still Hydra's, with
    `hydra.mode=RUN` added as Hydra adds it when no config sets a mode, its results are
    written and its last line is printed."""
    from omegaconf import OmegaConf

    args = ["train", "task=puddle", "train.max_training_time=1", *fast(tmp_path)]
    for name, extra in (("known", []), ("asked", ["hydra.mode=RUN"])):
        out = tmp_path / name
        done = graphrl(*args, *extra, f"hydra.run.dir={out}", cwd=tmp_path)
        assert done.returncode == 0, done.stderr
        hydra = OmegaConf.load(out / ".hydra" / "hydra.yaml").hydra
        assert hydra.mode == "RUN"
        assert list(hydra.overrides.hydra).count("hydra.mode=RUN") == 1
        assert (out / "metrics.parquet").exists() and (out / "run.json").exists()
        assert f"{out}: return" in done.stdout  # printed, and flushed before the exit


def test_a_run_that_misses_the_goal_reports_no_gap(tmp_path):
    """One second of training: the greedy path does not reach the goal. Its return is cut
    off by the episode time, so no gap is printed or stored (run.json: null)."""
    run_dir = tmp_path / "run"
    proc = graphrl("train", "train.max_training_time=1", f"hydra.run.dir={run_dir}",
                   *fast(tmp_path), cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    meta = json.loads((run_dir / "run.json").read_text())
    assert meta["reached_goal"] is False and meta["gap_percent"] is None
    assert meta["final_return"] is not None  # the return is kept
    last = proc.stdout.strip().splitlines()[-1]
    assert f"{run_dir}: return " in last and ", goal not reached, " in last
    assert "gap" not in last
    ev = graphrl("evaluate", str(run_dir), cwd=tmp_path)
    assert ev.returncode == 0 and "goal not reached" in ev.stdout and "gap" not in ev.stdout
