"""A run's progress: the budget's fraction and the plain lines outside a terminal."""

from __future__ import annotations

import logging
import subprocess
import sys
from types import SimpleNamespace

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
    p.update(agent(5, 25.0), {"eval_return": -1.25})
    p.close(agent(6, 30.0))
    lines = [r.getMessage() for r in caplog.records]
    assert lines[0].startswith("puddle/graph seed 0: started")
    assert "25 %" in lines[1] and "episode 5" in lines[1] and "25.0 s" in lines[1]
    assert "return  -1.2500" in lines[1] and "nodes 7" in lines[1]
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
