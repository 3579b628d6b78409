"""What happens when things go wrong: bad sweeps, failing and interrupted jobs,
resumed sweeps, broken files, runs that must not be pooled, the oracle computed once."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq
import pytest
from typer.testing import CliRunner

from graphrl import oracle as oracle_lib
from graphrl.analysis.plots import agent_curves
from graphrl.analysis.results import metrics_table
from graphrl.analysis.summary import agent_summary, collect_runs, seed_table
from graphrl.app import main as app_main
from graphrl.app.cli import Job, app, report_jobs
from graphrl.app.interrupts import Interrupted
from graphrl.app.main import run_completed, run_train
from graphrl.app.run import optimal_return
from graphrl.files import write_table

GRAPHRL = str(Path(sys.executable).parent / "graphrl")


def fast(tmp_path: Path) -> list[str]:
    return ["oracle.resolutions=[51,101]", f"oracle.cache_dir={tmp_path / 'cache'}",
            "progress=false"]


def invoke(*args: str):
    return CliRunner().invoke(app, list(args))


def one_error_line(result, needle: str) -> str:
    assert result.exit_code == 2, (result.stdout, result.stderr)
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error:") and needle in lines[0], \
        result.stderr
    assert "Traceback" not in result.stderr
    return lines[0]


# ---------- 1. a sweep is checked whole before any job starts ----------

def test_sweep_names_the_first_bad_job_and_starts_nothing(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    sweep = tmp_path / "sweep"
    result = invoke("train", "-m", "seed=0,1", "task.penalty=100,-1",
                    f"hydra.sweep.dir={sweep}", *fast(tmp_path))
    line = one_error_line(result, "job 1 (seed=0 task.penalty=-1)")
    assert "task.penalty=-1.0 is out of range" in line
    assert not sweep.exists() and not (tmp_path / "cache").exists()  # nothing written


def test_sweep_from_an_experiments_params_is_checked_whole(tmp_path, monkeypatch):
    # the experiment sweeps agents and seeds; the bad value is the command line's
    monkeypatch.chdir(tmp_path)
    result = invoke("train", "-m", "experiment=fig3a", "agent.epsilon=2",
                    f"hydra.sweep.dir={tmp_path / 'sweep'}", *fast(tmp_path))
    one_error_line(result, "job 0 (agent=graph seed=0)")


def test_sweep_composition_error_names_the_job(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    result = invoke("train", "-m", "agent=graph,nosuch", *fast(tmp_path))
    one_error_line(result, "job 1 (agent=nosuch): In 'train': Could not find 'agent/nosuch'")
    assert not (tmp_path / "outputs").exists()
    # the options it lists are the ones a user picks: no structured-config schemas
    assert "graph_paper" in result.stderr and "_schema" not in result.stderr


def test_seed_only_jobs_share_a_composition_but_match_a_fresh_one(tmp_path):
    from hydra import compose, initialize_config_dir

    from graphrl.app.cli import _task_cfg, precheck
    from graphrl.app.config import CONF_DIR, plain

    jobs, *_ = precheck("train", ["-m", "seed=0,3", f"hydra.sweep.dir={tmp_path / 's'}",
                                 *fast(tmp_path)])
    assert [j.out.name for j in jobs] == ["0_graph_s0", "1_graph_s3"]
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        fresh = compose("train", overrides=["seed=3", *fast(tmp_path)])
    # what the resume check compares: the copy with its seed set is the composed config
    assert plain(_task_cfg(fresh)) == plain(fresh)


# ---------- 2. a failing job never takes the others down ----------

def test_report_jobs_one_line_per_failed_job(tmp_path, capsys):
    ok, bad, lost = tmp_path / "0", tmp_path / "1", tmp_path / "2"
    for d in (ok, bad, lost):
        d.mkdir()
    (ok / "run.json").write_text(json.dumps({"status": "completed"}))
    (bad / "run.json").write_text(json.dumps({"status": "failed", "error": "boom"}))
    jobs = [Job(0, ["seed=0"], ok, frozenset({"seed"})),
            Job(1, ["seed=1"], bad, frozenset({"seed"})),
            Job(2, ["seed=2"], lost, frozenset({"seed"}))]
    result = CliRunner().invoke(_typer_wrap(report_jobs, jobs))
    assert result.exit_code == 2
    lines = result.stderr.strip().splitlines()
    assert lines[0] == "error: job 1 (seed=1) failed: boom"
    assert lines[1].startswith("error: job 2 (seed=2) failed: no result") and len(lines) == 2


def _typer_wrap(fn, *args):
    import typer

    t = typer.Typer()

    @t.command()
    def go() -> None:
        fn(*args)

    return t


# ---------- 3. resume ----------

@pytest.fixture(scope="module")
def finished(tmp_path_factory):
    """One short finished run (graph agent, coarse oracle)."""
    from hydra import compose, initialize_config_dir

    from graphrl.app.config import CONF_DIR

    root = tmp_path_factory.mktemp("finished")
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose("train", overrides=["train.max_training_time=20", *fast(root)])
    run_train(cfg, root / "run")
    return cfg, root / "run"


def test_completion_marker_is_run_json_written_last(finished, tmp_path):
    cfg, run = finished
    meta = json.loads((run / "run.json").read_text())
    assert meta["status"] == "completed"
    assert run_completed(run, cfg)
    newest = max(run.glob("*.parquet"), key=lambda p: p.stat().st_mtime_ns)
    assert (run / "run.json").stat().st_mtime_ns >= newest.stat().st_mtime_ns
    other = cfg.copy()
    other.seed = 1
    assert not run_completed(run, other)                  # another config: not this run
    assert not run_completed(tmp_path, cfg)               # nothing there


def test_an_addition_added_since_a_run_counts_as_not_composed(finished, tmp_path):
    import shutil

    cfg, run = finished
    copy = tmp_path / "run"
    shutil.copytree(run, copy)
    meta = json.loads((copy / "run.json").read_text())
    # a run from before `path_refinement` existed ran without it (the upgrade: None)
    del meta["config"]["agent"]["additions"]["path_refinement"]
    meta["config"]["oracle"]["cache_dir"] = str(tmp_path / "elsewhere")  # not a result
    (copy / "run.json").write_text(json.dumps(meta))
    off, on = cfg.copy(), cfg.copy()  # on: the default composes it
    off.agent.additions.path_refinement = None
    assert on.agent.additions.path_refinement.factor == 0.1
    assert run_completed(copy, off)
    assert not run_completed(copy, on)


@pytest.mark.slow
def test_a_resumed_sweep_after_a_new_addition_is_one_group_in_the_tables(finished, tmp_path):
    """A sweep resumed after an addition (not composed) was added keeps its old runs;
    `graphrl summary` and `plot` then group them with the new ones by the config as
    today's code reads it."""
    import shutil

    from graphrl.app.upgrade import upgraded_config

    _, run = finished
    sweep = tmp_path / "sweep"
    for seed in (0, 1):
        copy = sweep / f"graph_s{seed}"
        shutil.copytree(run, copy)
        meta = json.loads((copy / "run.json").read_text())
        meta["seed"] = meta["config"]["seed"] = seed
        if seed == 0:  # made before `path_refinement` existed: ran without it
            del meta["config"]["agent"]["additions"]["path_refinement"]
        else:
            meta["config"]["agent"]["additions"]["path_refinement"] = None
        (copy / "run.json").write_text(json.dumps(meta))
        metrics = pq.read_table(copy / "metrics.parquet")
        i = metrics.schema.get_field_index("seed")
        seeds = pa.array([seed] * metrics.num_rows, type=metrics.schema.field(i).type)
        pq.write_table(metrics.set_column(i, metrics.schema.field(i), seeds),
                       copy / "metrics.parquet")
    # the raw configs differ in the key one of them lacks
    assert "path_refinement" in collect_runs([sweep]).group.iloc[0]
    runs = collect_runs([sweep], normalise=upgraded_config)
    assert runs.group.unique().tolist() == ["graph"] and runs.seed.nunique() == 2
    proc = subprocess.run([GRAPHRL, "summary", str(sweep)], capture_output=True, text=True,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert "[agent.additions.path_refinement" not in proc.stdout


# `agent=graph` as runs stored it while the additions were flat switches
FLAT_GRAPH_AGENT = {
    "name": "graph", "beta": 0.05, "gp_neighbours": 10, "gp_noise": 0.001, "epsilon": 0.0,
    "neighbour_radius": 0.12, "goal_bias": True, "goal_bias_repeat": "every_step",
    "rescore_targets": False, "dead_end_radius": 0.05, "dead_end_angle": 45.0,
    "shortcut_candidates": 1, "shortcut_span": 2, "shortcut_new_states": True,
    "shortcut_region": "segment_or_triangle_sides", "shortcut_detours": True,
    "shortcut_spacing": 0.01, "shortcut_final_spacing": 0.005, "shortcut_goal_chord": "final",
    "blocked_cones": True, "blocked_variance": True, "blocked_short": False,
    "contact_cones": False, "contact_cone_angle": 45.0, "goal_variance": True,
    "goal_ends_exploration": True, "link_came_from": True, "bound_gp_mean": True,
    "bound_exploration_edges": True, "eligible_sigma_max": False, "bound_edge_rewards": True,
    "path_refinement": 0.1, "new_states_only": False, "heuristic_weight": 1.0, "kind": "graph"}


def test_a_run_of_the_flat_switches_reads_as_today_s_nested_additions(compose_cfg):
    """A stored run from when the additions were flat switches is the same config as
    today's composition of its preset, so it loads, and a resumed sweep skips it."""
    from omegaconf import OmegaConf

    from graphrl.app.upgrade import upgraded_config

    today = OmegaConf.to_container(compose_cfg("task=puddle"), resolve=True)
    stored = {**today, "agent": {**FLAT_GRAPH_AGENT, "schedule": today["agent"]["schedule"]}}
    assert upgraded_config(stored)["agent"] == today["agent"]


@pytest.mark.parametrize("key, value", [("heuristic_weight", 1.5), ("goal_bias_once", True),
                                        ("goal_bias_repeat", "once"),
                                        ("rescore_targets", True)])
def test_a_run_that_used_a_removed_addition_is_refused_in_one_line(key, value):
    from omegaconf import OmegaConf

    from graphrl.app.upgrade import upgrade_config
    from graphrl.params import ConfigError

    old = OmegaConf.create({"agent": {"kind": "graph", key: value},
                            "controller": {}, "task": {"kind": "puddle"}, "train": {}})
    with pytest.raises(ConfigError, match=f"agent.{key}=.* no longer"):
        upgrade_config(old)


def test_a_run_from_before_the_task_chose_its_delta_keeps_the_delta_it_ran_with():
    from omegaconf import OmegaConf

    from graphrl.app.upgrade import upgrade_config

    old = OmegaConf.create({"agent": {"kind": "graph"}, "controller": {"delta": 0.01},
                            "task": {"kind": "puddle"}, "train": {}})
    new = upgrade_config(old)
    assert new.task.controller_delta == 0.01 and new.controller.delta == 0.01
    assert new.agent.additions.shortcuts is None  # it had no shortcuts
    assert new.train.eval_every_time is None  # and, from before it, episodes-only evaluation


def test_precheck_counts_completed_jobs_in_one_line(finished, tmp_path, capsys):
    import shutil

    from graphrl.app.cli import precheck

    _, run = finished
    sweep = tmp_path / "sweep"
    shutil.copytree(run, sweep / "0_graph_s0")
    jobs, *_ = precheck("train", ["-m", "seed=0,1", "train.max_training_time=20",
                                 f"hydra.sweep.dir={sweep}",
                                 *fast(run.parent)])
    out = capsys.readouterr().out.strip().splitlines()
    assert out == [f"resume: 1 of 2 jobs already completed in {sweep}: skipping them, "
                   "running the other 1"]


# ---------- 4. interrupted runs keep what they learned ----------

def test_interrupted_run_writes_metrics_and_status(compose_cfg, tmp_path, monkeypatch):
    real = app_main.train

    def train_until_third_eval(*args, on_eval, **kwargs):
        count = []

        def hook(row):
            on_eval(row)
            count.append(row)
            if len(count) == 3:
                raise KeyboardInterrupt

        return real(*args, on_eval=hook, **kwargs)

    monkeypatch.setattr(app_main, "train", train_until_third_eval)
    with pytest.raises(Interrupted) as err:
        run_train(compose_cfg("train.max_training_time=200"), tmp_path)
    assert "interrupted:" in err.value.message and "3 evaluations" in err.value.message
    meta = json.loads((tmp_path / "run.json").read_text())
    assert meta["status"] == "interrupted" and 0 < meta["training_time"] < 200
    assert len(pd.read_parquet(tmp_path / "metrics.parquet")) == 3
    assert not list(tmp_path.glob(".*.tmp"))


# ---------- fake runs for the analysis side ----------

OPT = -1.2
CONFIG = {"seed": 0, "task": {"kind": "puddle", "penalty": 400.0, "puddles": [1, 2]},
          "agent": {"kind": "graph", "epsilon": 0.1}, "progress": False}


def write_run(run_dir: Path, seed: int, times, returns, *, config=None, status="completed",
              opt=OPT, agent="graph", converged=True) -> Path:
    rows = [{"task": "puddle", "agent": agent, "seed": seed, "episode": 5 * i,
             "training_time": float(t), "eval_return": float(r), "eval_reached_goal": r > -20,
             "optimal_return": opt, "n_nodes": 10, "n_edges": 40, "wall_time": 1.0}
            for i, (t, r) in enumerate(zip(times, returns, strict=True))]
    write_table(metrics_table(rows), run_dir / "metrics.parquet")
    cfg = json.loads(json.dumps(config or CONFIG)) | {"seed": seed}
    (run_dir / "run.json").write_text(json.dumps({
        "status": status, "wall_time": 2.0, "seed": seed, "config": cfg,
        "training_time": float(times[-1]),
        "oracle": {"optimal_return": opt, "refinement_difference": 0.001 if converged else 0.03,
                   "converged": converged}}))
    return run_dir


def test_summary_skips_interrupted_runs_unless_asked(tmp_path):
    write_run(tmp_path / "a", 0, [0, 10, 20], [-20, -1.3, -1.25])
    write_run(tmp_path / "b", 1, [0, 10], [-20, -1.4], status="interrupted")
    result = invoke("summary", str(tmp_path))
    assert result.exit_code == 0
    warn = result.stderr.strip().splitlines()
    assert len(warn) == 1 and warn[0].startswith("warning: skipping unfinished run")
    assert "status interrupted at training time 10.0 s" in warn[0]
    assert "median (1 of 1 reached)" in result.stdout
    both = invoke("summary", str(tmp_path), "--include-unfinished")
    assert both.exit_code == 0 and "median (2 of 2 reached)" in both.stdout and not both.stderr


# ---------- 5. broken files ----------

@pytest.mark.parametrize("content", [b"", b"garbage, not parquet", None])
def test_broken_metrics_one_line_or_skipped_over_a_directory(tmp_path, content):
    good = write_run(tmp_path / "runs" / "good", 0, [0, 10], [-20, -1.3])
    bad = write_run(tmp_path / "runs" / "bad", 1, [0, 10], [-20, -1.3])
    metrics = bad / "metrics.parquet"
    if content is None:  # truncated: the first half of a real table
        data = metrics.read_bytes()
        metrics.write_bytes(data[:len(data) // 2])
    else:
        metrics.write_bytes(content)
    one_error_line(invoke("summary", str(bad)), str(metrics))
    result = invoke("summary", str(tmp_path / "runs"))
    assert result.exit_code == 0 and "median (1 of 1 reached)" in result.stdout
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("warning: skipping broken run")
    assert str(metrics) in lines[0] and str(good) not in lines[0]


def test_truncated_run_json_under_summary(tmp_path):
    bad = write_run(tmp_path / "bad", 0, [0, 10], [-20, -1.3])
    (bad / "run.json").write_text('{"status": "compl')
    one_error_line(invoke("summary", str(bad)), str(bad / "run.json"))


def test_evaluate_broken_files_one_line(finished, tmp_path):
    import shutil

    _, run = finished
    for name, damage in (("graph_nodes.parquet", b""), ("run.json", b'{"seed": 0, "ta'),
                         ("graph_edges.parquet", b"PAR1 garbage")):
        copy = tmp_path / name
        shutil.copytree(run, copy)
        (copy / name).write_bytes(damage)
        one_error_line(invoke("evaluate", str(copy)), str(copy / name))
    copy = tmp_path / "hydra"
    shutil.copytree(run, copy)
    (copy / ".hydra").mkdir()
    (copy / ".hydra" / "config.yaml").write_text("agent: [unclosed\n  task: {")
    one_error_line(invoke("evaluate", str(copy)), str(copy / ".hydra" / "config.yaml"))


def test_evaluate_takes_run_json(finished):
    _, run = finished
    result = invoke("evaluate", str(run / "run.json"))
    assert result.exit_code == 0, result.stderr
    last = pd.read_parquet(run / "metrics.parquet").iloc[-1]
    assert f"return {last.eval_return:.6f}" in result.stdout
    one_error_line(invoke("evaluate", str(run / "metrics.parquet")), "is a file")


# ---------- 6. never pool what differs ----------

def test_different_configs_are_two_groups_each_with_its_optimum(tmp_path):
    write_run(tmp_path / "a", 0, [0, 10, 20], [-20, -1.3, -1.25])
    no_puddles = CONFIG | {"task": CONFIG["task"] | {"puddles": []}}
    write_run(tmp_path / "b", 0, [0, 10, 20, 40], [-20, -0.9, -0.85, -0.8], config=no_puddles,
              opt=-0.76)
    runs = collect_runs([tmp_path / "a", tmp_path / "b"])
    groups = sorted(runs.group.unique())
    assert groups == ["graph [task.puddles=[1,2]]", "graph [task.puddles=[]]"]
    s = agent_summary(runs).set_index("agent")
    assert s.loc["graph [task.puddles=[]]", "optimal_return"] == -0.76
    assert s.loc["graph [task.puddles=[1,2]]", "optimal_return"] == OPT
    assert (s.n_seeds == 1).all()
    curves = {c["agent"]: c for c in agent_curves(runs)}
    # each curve to its own end: the shorter run does not cut the longer one
    assert curves["graph [task.puddles=[]]"]["grid"][-1] == 40
    assert curves["graph [task.puddles=[1,2]]"]["grid"][-1] == 20
    table = seed_table(runs)
    assert "-0.7600" in table and "-1.2000" in table


def test_same_config_same_seed_counted_once_with_a_warning(tmp_path):
    write_run(tmp_path / "a", 0, [0, 10], [-20, -1.3])
    write_run(tmp_path / "b", 0, [0, 10], [-20, -1.3])
    write_run(tmp_path / "c", 1, [0, 10], [-20, -1.4])
    result = invoke("summary", str(tmp_path))
    assert result.exit_code == 0 and "median (2 of 2 reached)" in result.stdout
    warn = result.stderr.strip().splitlines()
    assert len(warn) == 1 and "repeats seed 0" in warn[0] and "counted once" in warn[0]


def test_runs_of_different_lengths_in_one_group_drawn_to_the_end(tmp_path):
    write_run(tmp_path / "a", 0, [0, 10, 20, 30], [-20, -1.3, -1.25, -1.22])
    write_run(tmp_path / "b", 1, [0, 10], [-20, -1.5], status="interrupted")
    (curve,) = agent_curves(collect_runs([tmp_path], include_unfinished=True))
    assert curve["grid"][-1] == 30
    # up to 10 s both seeds count; after, only the one still running
    at = {float(t): m for t, m in zip(curve["grid"], curve["mean"], strict=True)}
    assert at[10.0] == pytest.approx((-1.3 - 1.5) / 2) and at[30.0] == pytest.approx(-1.22)


def test_non_converged_oracle_marked_in_tables(tmp_path):
    write_run(tmp_path / "a", 0, [0, 10], [-20, -1.3], converged=False)
    s = agent_summary(collect_runs([tmp_path]))
    assert not s.oracle_converged.iloc[0]
    assert "(oracle NOT converged)" in seed_table(collect_runs([tmp_path]))


# ---------- 7. the oracle once ----------

def test_oracle_computed_once_under_a_lock(compose_cfg, monkeypatch):
    calls = []
    real = oracle_lib.compute

    def slow_compute(*args, **kwargs):
        calls.append(1)
        time.sleep(0.5)
        return real(*args, **kwargs)

    monkeypatch.setattr(oracle_lib, "compute", slow_compute)
    cfg = compose_cfg()
    task = app_main.build_run_task(cfg)
    results = []
    threads = [threading.Thread(target=lambda: results.append(
        optimal_return(cfg, task))) for _ in range(3)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert len(calls) == 1 and len({r["optimal_return"] for r in results}) == 1


def test_sweep_precheck_computes_each_oracle_once(tmp_path, monkeypatch):
    from graphrl.app.cli import precheck

    calls = []
    real = oracle_lib.compute
    monkeypatch.setattr(oracle_lib, "compute",
                        lambda *a, **k: calls.append(1) or real(*a, **k))
    precheck("train", ["-m", "seed=0,1,2", "task.penalty=100,200",
                       f"hydra.sweep.dir={tmp_path / 's'}", *fast(tmp_path)])
    assert len(calls) == 2  # one per distinct task, none per seed
    assert len(list((tmp_path / "cache").glob("*.json"))) == 2


# ---------- 8. the other bad inputs ----------

@pytest.mark.parametrize("override, needle", [
    ("seed=-1", "seed=-1 is out of range: must be an integer >= 0"),
    ("+agnet=graph", "agnet is not a key of the train config"),
    ("task.goal={kind:disk,center:[1.5,0.9],radius:0.05}", "task.goal: the disk at [1.5, 0.9]"),
    ("task.goal={kind:box,lo:[2,2],hi:[3,3]}", "task.goal: the box"),
    ("task.goal={kind:halfplane,a:[1,1],b:5}", "task.goal: the half-plane"),
    ("task.goal={kind:disk,center:[0.9,0.9]}", "task.goal.radius is missing"),
])
def test_bad_input_one_line_naming_the_key(tmp_path, monkeypatch, override, needle):
    monkeypatch.chdir(tmp_path)
    one_error_line(invoke("train", override, *fast(tmp_path)), needle)
    assert not (tmp_path / "outputs").exists()


def test_shell_completion_without_a_command_is_one_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    one_error_line(invoke("train", "--shell-completion"), "--shell-completion needs one of")


def test_broken_oracle_cache_entry_is_computed_again(compose_cfg, capsys):
    cfg = compose_cfg()
    task = app_main.build_run_task(cfg)
    good = optimal_return(cfg, task)
    (entry,) = Path(cfg.oracle.cache_dir).glob("*.json")
    entry.write_text('{"optimal_ret')
    assert optimal_return(cfg, task)["optimal_return"] == good["optimal_return"]
    assert "warning: oracle cache" in capsys.readouterr().err


def test_non_converged_oracle_warned_and_marked(compose_cfg, tmp_path, capsys):
    run_train(compose_cfg("train.max_training_time=5", "oracle.resolutions=[11,21]"), tmp_path)
    err = capsys.readouterr().err
    assert "warning: oracle of task puddle NOT converged" in err
    assert json.loads((tmp_path / "run.json").read_text())["oracle"]["converged"] is False


# ---------- slow: through the shell ----------

def graphrl(*args: str, cwd: Path, env=None, **kw) -> subprocess.CompletedProcess:
    return subprocess.run([GRAPHRL, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600, env=env, **kw)


def _env() -> dict:
    return os.environ | {"GRAPHRL_JOBS": "2"}


@pytest.mark.slow
def test_failing_job_does_not_take_the_others_down(tmp_path):
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from graphrl.app.config import CONF_DIR

    sweep = tmp_path / "sweep"
    # job 1 cannot write its metrics (a directory is in the way): a failure at run time.
    # The job's own Hydra snapshot beside it makes the directory what a killed run of this
    # config left, which the pre-check lets the job take over
    (sweep / "1_graph_s1" / "metrics.parquet").mkdir(parents=True)
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        job = compose("train", overrides=["seed=1", "train.max_training_time=10",
                                          *fast(tmp_path)])
    (sweep / "1_graph_s1" / ".hydra").mkdir()
    OmegaConf.save(job, sweep / "1_graph_s1" / ".hydra" / "config.yaml", resolve=True)
    proc = graphrl("train", "-m", "seed=0,1,2", "train.max_training_time=10",
                   f"hydra.sweep.dir={sweep}", *fast(tmp_path), cwd=tmp_path, env=_env())
    assert proc.returncode == 2, proc.stderr
    errors = [x for x in proc.stderr.splitlines() if x.startswith("error:")]
    assert len(errors) == 1 and errors[0].startswith("error: job 1 (seed=1) failed:")
    assert "Traceback" not in proc.stderr
    for done in ("0_graph_s0", "2_graph_s2"):
        assert json.loads((sweep / done / "run.json").read_text())["status"] == "completed"
    # the re-run redoes only the failed job
    (sweep / "1_graph_s1" / "metrics.parquet").rmdir()
    again = graphrl("train", "-m", "seed=0,1,2", "train.max_training_time=10",
                    f"hydra.sweep.dir={sweep}", *fast(tmp_path), cwd=tmp_path, env=_env())
    assert again.returncode == 0, again.stderr
    assert "resume: 2 of 3 jobs already completed" in again.stdout
    # once more: every job is there, so nothing is launched and nothing is rewritten
    before = (sweep / "1_graph_s1" / "run.json").stat().st_mtime_ns
    third = graphrl("train", "-m", "seed=0,1,2", "train.max_training_time=10",
                    f"hydra.sweep.dir={sweep}", *fast(tmp_path), cwd=tmp_path, env=_env())
    assert third.returncode == 0, third.stderr
    assert "nothing to run: every job of the sweep has completed" in third.stdout
    assert "jobs done" not in third.stderr + third.stdout  # no job was launched
    assert (sweep / "1_graph_s1" / "run.json").stat().st_mtime_ns == before


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM])
def test_signal_during_a_run_keeps_metrics_and_exits_128_plus_signal(tmp_path, sig):
    run = tmp_path / "run"
    proc = subprocess.Popen([GRAPHRL, "train", "train.max_training_time=100000",
                             f"hydra.run.dir={run}", *fast(tmp_path)], cwd=tmp_path,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while not list(run.glob("graph_nodes.parquet")) and time.time() < deadline:
        # the run writes nothing before it ends or stops: wait for its log instead
        if (run / "train.log").exists():
            break
        time.sleep(0.2)
    time.sleep(6)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 128 + sig, err  # 130 for SIGINT, 143 for SIGTERM
    lines = [x for x in err.splitlines() if not x.startswith("warning:")]
    assert len(lines) == 1 and lines[0].startswith(f"interrupted: {run}")
    meta = json.loads((run / "run.json").read_text())
    assert meta["status"] == "interrupted" and meta["training_time"] > 0
    assert len(pd.read_parquet(run / "metrics.parquet")) >= 1


@pytest.mark.slow
def test_sigterm_to_a_sweep_reaches_its_jobs(tmp_path):
    sweep = tmp_path / "sweep"
    p = subprocess.Popen([GRAPHRL, "train", "-m", "seed=0,1", "train.max_training_time=100000",
                          f"hydra.sweep.dir={sweep}", *fast(tmp_path)], cwd=tmp_path,
                         env=_env(), stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 120
    while len(list(sweep.glob("*/train.log"))) < 2 and time.time() < deadline:
        time.sleep(0.2)
    time.sleep(8)
    p.send_signal(signal.SIGTERM)  # the launching process only
    _, err = p.communicate(timeout=120)
    assert p.returncode == 143, err
    assert "Traceback" not in err and err.strip().splitlines()[-1].startswith("interrupted:")
    for job in ("0_graph_s0", "1_graph_s1"):
        meta = json.loads((sweep / job / "run.json").read_text())
        assert meta["status"] == "interrupted" and meta["training_time"] > 0
        assert (sweep / job / "metrics.parquet").exists()


def _completed(sweep: Path) -> int:
    n = 0
    for f in sweep.glob("*/run.json"):
        try:
            n += json.loads(f.read_text()).get("status") == "completed"
        except (OSError, json.JSONDecodeError):
            pass
    return n


def _tables(sweep: Path) -> dict:
    out = {}
    for f in sorted(sweep.glob("*/*.parquet")):
        table = pq.read_table(f)
        if "wall_time" in table.column_names:
            table = table.drop(["wall_time"])
        out[f.relative_to(sweep).as_posix()] = table
    return out


@pytest.mark.slow
def test_killed_sweep_rerun_gives_the_same_tables(tmp_path):
    """Fault injection: a sweep of four short runs is killed (parent and workers, SIGKILL)
    after two completed; re-run, it skips those two and its tables equal, bit for bit, those
    of a sweep that was never interrupted."""
    args = ["train", "-m", "seed=0,1,2,3", "train.max_training_time=400", *fast(tmp_path)]
    whole = tmp_path / "whole"
    proc = graphrl(*args, f"hydra.sweep.dir={whole}", cwd=tmp_path, env=_env())
    assert proc.returncode == 0, proc.stderr

    killed = tmp_path / "killed"
    p = subprocess.Popen([GRAPHRL, *args, f"hydra.sweep.dir={killed}"], cwd=tmp_path,
                         env=_env(), stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL,
                         start_new_session=True)
    deadline = time.time() + 300
    while _completed(killed) < 2 and p.poll() is None and time.time() < deadline:
        time.sleep(0.05)
    os.killpg(p.pid, signal.SIGKILL)  # the parent and its joblib workers, at once
    p.wait()
    n_done = _completed(killed)
    assert 2 <= n_done < 4, "the sweep was not caught part-way; make the runs longer"

    again = graphrl(*args, f"hydra.sweep.dir={killed}", cwd=tmp_path, env=_env())
    assert again.returncode == 0, again.stderr
    assert f"resume: {n_done} of 4 jobs already completed" in again.stdout
    a, b = _tables(whole), _tables(killed)
    assert sorted(a) == sorted(b) and len(a) == 4 * 5
    for name in a:
        assert a[name].equals(b[name]), name
    sa, sb = (graphrl("summary", str(d), cwd=tmp_path).stdout for d in (whole, killed))
    strip = [np.nan]  # the summaries differ only in their wall-time column
    del strip
    assert [line.rsplit("|", 2)[0] for line in sa.splitlines()] == \
        [line.rsplit("|", 2)[0] for line in sb.splitlines()]


def test_an_interrupt_inside_compiled_code_stays_an_interrupt():
    """Ctrl-C landing inside a numba call surfaces as SystemError caused by the interrupt,
    once or twice wrapped; the run must still stop as interrupted (both seen in CI), and
    other SystemErrors pass."""
    from graphrl.app.interrupts import interrupt_unwrapped

    def compiled_call_interrupted():
        try:
            raise KeyboardInterrupt("SIGINT")
        except KeyboardInterrupt as err:
            raise SystemError("CPUDispatcher returned a result with an exception set") from err

    def unpickle_callback_interrupted():
        # seen in CI: the signal landed in numba's _numba_unpickle callback, so the
        # interrupt sits two SystemErrors deep
        try:
            compiled_call_interrupted()
        except SystemError as err:
            raise SystemError("CPUDispatcher(<function _targets>) returned a result with an "
                              "exception set") from err

    for call in (compiled_call_interrupted, unpickle_callback_interrupted):
        with pytest.raises(KeyboardInterrupt) as caught:
            with interrupt_unwrapped():
                call()
        assert caught.value.args == ("SIGINT",)
    with pytest.raises(SystemError):
        with interrupt_unwrapped():
            raise SystemError("something else")
