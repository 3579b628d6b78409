"""Sweeps through other Hydra launchers: the same seeds give the same metrics whichever
launcher runs them (graphrl/conf/hydra/launcher/)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest
from hydra import compose, initialize_config_dir

from graphrl.app.main import CONF_DIR


def _hydra_launcher(*overrides: str):
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        return compose(config_name="train", overrides=list(overrides),
                       return_hydra_config=True).hydra.launcher


def test_launcher_configs_compose_and_override():
    default = _hydra_launcher()
    assert default._target_.endswith("JoblibLauncher") and "n_jobs" in default
    slurm = _hydra_launcher("hydra/launcher=slurm", "hydra.launcher.partition=cpu",
                            "hydra.launcher.timeout_min=120", "hydra.launcher.cpus_per_task=2")
    assert slurm._target_.endswith("SlurmLauncher")
    assert (slurm.partition, slurm.timeout_min, slurm.cpus_per_task) == ("cpu", 120, 2)
    assert _hydra_launcher("hydra/launcher=slurm").cpus_per_task == 1
    for name in ("submitit_slurm", "submitit_local"):  # the plugin's own configs work too
        assert "n_jobs" not in _hydra_launcher(f"hydra/launcher={name}")


def _sweep(tmp_path: Path, name: str, *launcher: str) -> pd.DataFrame:
    env = dict(os.environ, GRAPHRL_JOBS="2")
    proc = subprocess.run(
        [sys.executable, "-m", "graphrl.app.cli", "train", "-m", "seed=0,1", *launcher,
         "train.max_training_time=20", "oracle.resolutions=[101,201]",
         f"oracle.cache_dir={tmp_path / 'cache'}", "progress=false",
         f"hydra.sweep.dir={tmp_path / name}"],
        cwd=tmp_path, capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr
    files = sorted((tmp_path / name).glob("*/metrics.parquet"))
    assert len(files) == 2, files
    return pd.concat([pd.read_parquet(f) for f in files], ignore_index=True)


@pytest.mark.slow
def test_submitit_local_sweep_matches_joblib(tmp_path):
    local = _sweep(tmp_path, "local", "hydra/launcher=submitit_local")
    joblib = _sweep(tmp_path, "joblib")  # the default launcher
    assert (tmp_path / "local" / ".submitit").is_dir()  # submitit really ran the jobs
    assert sorted(local.seed.unique()) == [0, 1]
    pd.testing.assert_frame_equal(local.drop(columns="wall_time"),
                                  joblib.drop(columns="wall_time"))
