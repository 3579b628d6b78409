"""A run's progress: the budget's fraction and the plain lines outside a terminal."""

from __future__ import annotations

import logging
import subprocess
import sys
from types import SimpleNamespace

import numpy as np
import pytest

from graphrl.app.progress import RunProgress


def agent(episode, training_time, nodes=7):
    return SimpleNamespace(episode=episode, training_time=training_time,
                           size=lambda: (nodes, 2 * nodes))


def test_fraction_respects_both_budgets():
    p = RunProgress(False, max_training_time=900, max_episodes=30, label="x")
    assert p.fraction(agent(3, 450.0)) == 0.5     # the training time runs out first
    assert p.fraction(agent(30, 159.0)) == 1.0    # max_episodes ends the run at 100 %
    assert p.fraction(agent(40, 1000.0)) == 1.0


def test_plain_lines_name_episode_time_return_nodes(caplog):
    caplog.set_level(logging.INFO, logger="graphrl.progress")
    p = RunProgress(True, max_training_time=100, max_episodes=1000, label="puddle/graph seed 0",
                    bar=False, interval=0.0)
    p.update(agent(4, 20.0), {"eval_return": -20.0, "eval_reached_goal": False})
    p.update(agent(5, 25.0), {"eval_return": -1.25, "eval_reached_goal": True})
    p.close(agent(6, 30.0))
    lines = [r.getMessage() for r in caplog.records]
    assert lines[0].startswith("puddle/graph seed 0: started")
    assert "return -20.0000 (goal not reached)" in lines[1]
    assert "25 %" in lines[2] and "episode 5" in lines[2] and "25.0 s" in lines[2]
    assert "return  -1.2500  nodes 7" in lines[2]  # at the goal: no mark
    assert "30 %" in lines[-1] and "episode 6" in lines[-1]


@pytest.mark.slow
def test_piped_train_prints_progress_lines(tmp_path):
    proc = subprocess.run(
        f"{sys.executable} -m graphrl.app.cli train train.max_training_time=120 "
        f"oracle.resolutions=[101,201] oracle.cache_dir={tmp_path / 'cache'} "
        f"hydra.run.dir={tmp_path / 'run'} | cat", shell=True, cwd=tmp_path,
        capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    lines = [x for x in proc.stdout.splitlines() if "graphrl.progress" in x]
    assert len(lines) >= 2 and "100 %" in lines[-1] and "episode" in lines[-1]
    log = (tmp_path / "run" / "train.log").read_text()
    assert lines[-1].split(" - ", 1)[1] in log


@pytest.mark.parametrize(("overrides", "n"), [
    (["experiment=fig3a"], 70),                      # the sweep of the experiment's config
    (["seed=range(3)", "agent=graph,ps_coarse"], 6),
    (["experiment=fig3a", "seed=0,1"], 14),          # the command line narrows it
])
def test_sweep_progress_counts_the_jobs(overrides, n):
    from hydra import compose, initialize_config_dir

    from graphrl.app.callbacks import count_jobs
    from graphrl.app.main import CONF_DIR

    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        fixed = [o for o in overrides if "," not in o and "range(" not in o]
        cfg = compose(config_name="train", overrides=fixed, return_hydra_config=True)
    cfg.hydra.overrides.task = overrides  # what Hydra records from the command line
    assert count_jobs(cfg) == n


def test_sweep_progress_counts_skipped_jobs_and_nested_runs(tmp_path):
    import os
    import time

    from graphrl.app.callbacks import jobs_done

    old = tmp_path / "puddle" / "none_s0" / "run.json"   # a resumed job: written before
    old.parent.mkdir(parents=True)
    old.write_text("{}")
    past = time.time() - 100
    os.utime(old, (past, past))
    start = time.time() - 10
    new = tmp_path / "puddle_maze" / "none_s1" / "run.json"  # nested, written since
    new.parent.mkdir(parents=True)
    new.write_text("{}")
    assert jobs_done(tmp_path, start, skipped=0) == 1
    assert jobs_done(tmp_path, start, skipped=1) == 2


# --- saying what takes time before it takes it ----------------------------------------

def test_a_first_oracle_says_its_expected_time_and_a_cache_hit_says_nothing(compose_cfg,
                                                                          capsys, caplog,
                                                                          monkeypatch):
    """A cache miss: one line on stderr with the expected time before the oracle starts,
    then its stages in the log, each with the time taken and expected; a hit: nothing."""
    from graphrl.app.main import build_run_task
    from graphrl.app.run import optimal_return
    from graphrl.oracle import progress

    cfg = compose_cfg()
    task = build_run_task(cfg, label="puddle")
    caplog.set_level(logging.INFO, logger="graphrl.oracle")
    monkeypatch.setattr(progress, "ANNOUNCE_SECONDS", 0.0)  # the test's grids are quick
    optimal_return(cfg, task)
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 1 and err[0].startswith("oracle: first use of task puddle: ")
    assert "expected to take about 0.1 s on a free core" in err[0]
    stages = [r.getMessage() for r in caplog.records]
    assert any("grid 2 of 2 (201x201, 0.0 M nodes)..." in m for m in stages)
    assert all("[elapsed " in m and " of about 0.1 s]" in m for m in stages[1:])
    caplog.clear()
    optimal_return(cfg, task)
    assert capsys.readouterr().err == "" and not caplog.records


def test_a_quick_first_oracle_only_logs_its_stages(compose_cfg, capsys, caplog):
    """Under a second expected (the coarse grids of a test): no line on stderr, so a run
    that stops keeps its one line there."""
    from graphrl.app.main import build_run_task
    from graphrl.app.run import optimal_return

    cfg = compose_cfg()
    caplog.set_level(logging.INFO, logger="graphrl.oracle")
    optimal_return(cfg, build_run_task(cfg, label="puddle"))
    assert capsys.readouterr().err == "" and len(caplog.records) == 5


def test_the_expected_oracle_time_grows_with_the_grids(compose_cfg):
    """The model of this machine's times (graphrl/oracle/progress.py): nodes times a rate
    per node, and the arm's path stages."""
    from graphrl.app.main import build_run_task
    from graphrl.oracle.progress import duration, expected_seconds

    puddle = build_run_task(compose_cfg(), label="puddle")
    assert expected_seconds(puddle, (501, 1001, 2001)) == pytest.approx(4.7, abs=0.1)
    assert expected_seconds(puddle, (101, 201)) < 0.1
    assert expected_seconds(puddle, (1,)) is None  # not a grid: the oracle says why
    arm = build_run_task(compose_cfg("task=arm3"), label="arm3")
    assert 120 < expected_seconds(arm, (161, 241, 321)) < 240
    assert (duration(0.01), duration(4.24), duration(42.4), duration(166.0)) == (
        "0.1 s", "4.2 s", "42 s", "2.8 min")


def test_compiling_kernels_is_said_before_it_starts_and_counted(caplog):
    """numba compiling a kernel (a cold cache) shows in the run's progress: a line before
    the first compilation, the count at the end; a compiled kernel, or one compiled after
    the progress is closed, says nothing."""
    from numba import njit

    @njit(cache=False)
    def double(x):
        return 2 * x

    @njit(cache=False)
    def triple(x):
        return 3 * x

    caplog.set_level(logging.INFO, logger="graphrl.progress")
    p = RunProgress(True, max_training_time=10, max_episodes=10, label="run", bar=False,
                    interval=0.0)
    assert double(2) == 4
    first = [r.getMessage() for r in caplog.records]
    assert first[1].startswith("run: compiling the numerical kernels (first run only, about")
    assert first[2] == "run: compiling the numerical kernels: 1 compiled, 0 s so far"
    assert double(3) == 6  # compiled: no word
    p.close(agent(1, 1.0))
    lines = [r.getMessage() for r in caplog.records]
    assert lines[-2].startswith("run: compiled 1 numerical kernels in ")
    assert lines[-1].startswith("run:  10 %  episode 1")  # the last line: where it ended
    caplog.clear()
    assert triple(1) == 3 and not caplog.records  # closed: its listener is gone


def test_compiling_shows_in_the_bar_s_status():
    from numba import njit

    @njit(cache=False)
    def square(x):
        return x * x

    p = RunProgress(True, max_training_time=10, max_episodes=10, label="run", bar=True)
    try:
        assert square(3) == 9
        status = p.bar.tasks[0].fields["status"]
        assert status.startswith("compiling kernels: 1, 0 s of about ")
    finally:
        p.close()


def test_steps_print_the_first_throttled_and_last_item(capsys, monkeypatch):
    from graphrl.app import progress

    now = [0.0]
    monkeypatch.setattr(progress.time, "perf_counter", lambda: now[0])
    steps = progress.Steps("placement", 5, bar=False, interval=5.0, quiet=0.0)
    for _item, t in zip(steps.over("abcde"), [1.0, 2.0, 7.0, 8.0, 9.0], strict=True):
        now[0] = t  # when the next item starts
    assert steps.bar is None and steps.done == 5
    assert capsys.readouterr().err.splitlines() == [
        "placement: run 1 of 5, 0 s: a", "placement: run 4 of 5, 7 s: d",
        "placement: run 5 of 5, 8 s: e"]


def test_progress_lines_wait_out_a_quick_command(capsys):
    """Nothing in the first `quiet` seconds: a command that fails by then (bad input) keeps
    its one error line; the latest line of them is printed when they end."""
    import time

    from graphrl.app.progress import Notes

    quick = Notes("report", quiet=0.2)
    quick("reading the runs of fig2")
    quick.close()
    time.sleep(0.3)
    assert capsys.readouterr().err == ""
    slow = Notes("report", quiet=0.1)
    slow("reading the runs of fig2")
    slow("the optimal route of puddle_maze")
    time.sleep(0.3)
    slow("reading the runs of fig3a")
    slow.close()
    assert capsys.readouterr().err.splitlines() == [
        "report: the optimal route of puddle_maze (at 0 s)",
        "report: reading the runs of fig3a (at 0 s)"]


def test_a_slow_loop_of_unknown_length_ticks(capsys):
    from graphrl.app.progress import ticker

    tick = ticker("reading runs", "read", interval=0.0)
    tick()
    tick()
    assert capsys.readouterr().err.splitlines() == [
        "reading runs: 1 read, 0 s", "reading runs: 2 read, 0 s"]


def test_a_route_is_computed_once_per_task_config_and_said(puddle_task, tmp_path,
                                                           monkeypatch):
    from graphrl.analysis import placement as pl

    calls, said = [], []
    monkeypatch.setattr(pl, "route_of", lambda task: calls.append(1) or np.eye(2))
    first = pl.cached_route(puddle_task, {"penalty": 400}, tmp_path, said.append)
    again = pl.cached_route(puddle_task, {"penalty": 400}, tmp_path, said.append)
    np.testing.assert_array_equal(first, again)
    assert len(calls) == 1 and len(said) == 1 and "the first time" in said[0]
    pl.cached_route(puddle_task, {"penalty": 300}, tmp_path, said.append)  # another layout
    assert len(calls) == 2


def test_the_compile_time_said_is_the_agent_kind_s(compose_cfg):
    from graphrl.app import config
    from graphrl.app.progress import compile_seconds

    said = {name: compile_seconds(config.agent_params(compose_cfg(f"agent={name}")))
            for name in ("graph", "ps_coarse", "td")}
    assert said == {"graph": "20-40 s", "ps_coarse": "10-20 s", "td": "5 s"}


def test_a_job_that_waits_for_another_s_oracle_says_so(compose_cfg, capsys):
    """Jobs that start together on a cold cache: the ones that wait for the lock say so."""
    import fcntl
    import threading
    from pathlib import Path

    from graphrl.app.main import build_run_task
    from graphrl.app.run import optimal_return, task_spec
    from graphrl.oracle import cache_path

    cfg = compose_cfg()
    task = build_run_task(cfg, label="puddle")
    cache = Path(cfg.oracle.cache_dir)
    cache.mkdir(parents=True)
    entry = cache_path(task, task_spec(cfg), cache, tuple(cfg.oracle.resolutions))
    with open(cache / f".{entry.stem}.lock", "a") as other:
        fcntl.flock(other, fcntl.LOCK_EX)  # another job computing it
        threading.Timer(0.3, fcntl.flock, (other, fcntl.LOCK_UN)).start()
        optimal_return(cfg, task)
    assert capsys.readouterr().err.startswith(
        "oracle: another process is computing the optimal return of puddle: waiting for it")
