"""Hydra callbacks of `graphrl train` (train.yaml, `hydra.callbacks`).

`SweepProgress`: in a multirun, one overall line each time a job ends, "sweep: k of N jobs
done", whichever launcher runs the jobs (joblib, submitit). The sweep's size is counted once
in the launching process, as Hydra's basic sweeper splits it, and handed to the jobs in the
environment (joblib and submitit workers inherit it); k counts the jobs a resumed sweep
skips (the command line's pre-check counts them) and the runs of this sweep that have
written their run.json since it started, at any depth under the sweep dir.
"""

from __future__ import annotations

import logging
import os
import time
from pathlib import Path
from typing import Any

from hydra.experimental.callback import Callback
from omegaconf import DictConfig

log = logging.getLogger("graphrl.progress")

ENV = "GRAPHRL_SWEEP"  # "<number of jobs> <start time>", set by the launching process
SKIPPED_ENV = "GRAPHRL_SWEEP_SKIPPED"  # jobs completed before, which a resumed sweep skips


def count_jobs(config: DictConfig) -> int | None:
    """How many jobs Hydra's basic sweeper makes of this multirun (None: another sweeper)."""
    from hydra._internal.core_plugins.basic_sweeper import BasicSweeper
    from hydra.core.override_parser.overrides_parser import OverridesParser

    if not str(config.hydra.sweeper.get("_target_", "")).endswith("BasicSweeper"):
        return None
    params = config.hydra.sweeper.get("params") or {}
    overrides = [f"{k}={v}" for k, v in params.items()] + list(config.hydra.overrides.task)
    parsed = OverridesParser.create().parse_overrides(overrides)
    return sum(len(batch) for batch in BasicSweeper.split_arguments(parsed, None))


class SweepProgress(Callback):
    def on_multirun_start(self, config: DictConfig, **kwargs: Any) -> None:
        try:
            n = count_jobs(config)
        except Exception:  # the sweeper reports a bad sweep itself
            n = None
        if n is not None:
            os.environ[ENV] = f"{n} {time.time()}"
            log.info("sweep: %d jobs", n)

    def on_job_end(self, config: DictConfig, job_return: Any, **kwargs: Any) -> None:
        sweep = os.environ.get(ENV)
        if not sweep or "sweep" not in config.hydra or config.hydra.mode.name != "MULTIRUN":
            return
        n, start = sweep.split()
        done = jobs_done(Path(str(config.hydra.sweep.dir)), float(start),
                         int(os.environ.get(SKIPPED_ENV, "0")))
        status = getattr(getattr(job_return, "status", None), "name", "")
        failed = "" if status in ("", "COMPLETED") else f" (job {config.hydra.job.num} failed)"
        log.info("sweep: %d of %s jobs done%s", done, n, failed)


def jobs_done(sweep_dir: Path, start: float, skipped: int) -> int:
    """The skipped jobs and the runs that wrote their run.json since `start` (a sweep's
    subdirs may nest, e.g. the ablation's task/entry_sN)."""
    return skipped + sum(1 for p in sweep_dir.rglob("run.json") if p.stat().st_mtime >= start)
