"""What every run of `graphrl train` shares, a learner's (`main.py`) and a known-map
planner's (`known_map.py`): the optimum it is measured against, its label and provenance in
run.json, and the summary it returns."""

from __future__ import annotations

import fcntl
import logging
import platform
import shlex
import sys
from dataclasses import dataclass
from pathlib import Path

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig

from graphrl import oracle as oracle_lib
from graphrl.analysis.results import NOT_REACHED, gap_percent_of
from graphrl.app import config
from graphrl.app.config import plain
from graphrl.app.provenance import float_environment
from graphrl.files import RunFileError, read_json
from graphrl.oracle import progress as oracle_progress
from graphrl.tasks.registry import Task


def _origin() -> Path:
    """The directory graphrl was started from (Hydra does not chdir in version_base 1.3)."""
    return Path(hydra.utils.get_original_cwd()) if HydraConfig.initialized() else Path.cwd()


# task keys that do not change the optimum (the grids are part of the cache key anyway;
# the optimum is the world's, not the controller's δ)
_NOT_IN_SPEC = ("kind", "oracle_grids", "controller_delta")


def task_spec(cfg: DictConfig) -> dict:
    """What the optimum depends on: the task and the hidden-side variant."""
    task = {k: v for k, v in plain(cfg.task).items() if k not in _NOT_IN_SPEC}
    return {"task": task, "velocity_noise": config.variant_params(cfg).velocity_noise}


def optimal_return(cfg: DictConfig, task: Task) -> dict:
    """The cached oracle; computed under a file lock, so jobs that start together on a cold
    cache compute it once (the others wait and read it)."""
    oracle = config.oracle_config(cfg)
    cache = Path(oracle.cache_dir)
    if not cache.is_absolute():
        cache = _origin() / cache
    resolutions = tuple(oracle.resolutions or task.oracle_resolutions)
    spec = task_spec(cfg)
    cache.mkdir(parents=True, exist_ok=True)
    entry = oracle_lib.cache_path(task, spec, cache, resolutions)
    with open(cache / f".{entry.stem}.lock", "a") as f:
        _lock(f, task.name)
        try:
            if entry.exists():
                try:
                    read_json(entry)
                except RunFileError as err:  # a broken cache entry is computed again
                    print(f"warning: oracle cache {err}: computing it again", file=sys.stderr)
                    entry.unlink()
            if not entry.exists():
                _announce_oracle(task, resolutions, cache)
            return oracle_lib.cached(task, spec, cache, resolutions)
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


def _lock(f, name: str) -> None:
    """The cache entry's lock; a job that finds another one computing it says it waits."""
    try:
        fcntl.flock(f, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        print(f"oracle: another process is computing the optimal return of {name}: waiting "
              "for it", file=sys.stderr)
        fcntl.flock(f, fcntl.LOCK_EX)


def _announce_oracle(task: Task, resolutions: tuple[int, ...], cache: Path) -> None:
    """A cache miss (the first use of a task config): its expected time on stderr before it
    starts (the arm's takes minutes; not when it is expected to take under a second, e.g.
    the coarse grids of a test), and what is computed in the log, where its stages follow
    with the time taken."""
    expected = oracle_progress.expected_seconds(task, resolutions)
    if expected is not None and expected >= oracle_progress.ANNOUNCE_SECONDS:
        print(f"oracle: first use of task {task.name}: computing its optimal return, "
              f"expected to take about {oracle_progress.duration(expected)} on a free core "
              f"(longer while other jobs share the cores); then cached in {cache}",
              file=sys.stderr, flush=True)
    logging.getLogger("graphrl.oracle").info(
        "oracle: the optimal return of %s by fast marching on %s grids%s", task.name,
        "/".join(map(str, resolutions)),
        " and path refinement" if task.blocked is not None else "")


def oracle_warning(oracle: dict) -> str | None:
    """One line when the oracle's check failed (the grids' refinement; with obstacles the
    two methods' agreement): its optimum may be off."""
    if oracle_lib.verified(oracle):
        return None
    if "methods_difference" in oracle:
        return (f"warning: oracle of task {oracle.get('task', '?')} NOT verified: its two "
                f"methods differ by {100 * oracle['methods_difference']:.2f} % (check: "
                f"{100 * oracle_lib.TOLERANCE:g} %); reference {oracle['optimal_return']:.4f} "
                "may be off")
    refined = " (the reference is its refined, executed path)" if "refined_return" in oracle \
        else ""
    return (f"warning: oracle of task {oracle.get('task', '?')} NOT converged: its two finest "
            f"grids differ by {100 * oracle['refinement_difference']:.2f} % (check: "
            f"{100 * oracle_lib.TOLERANCE:g} %); optimum {oracle['optimal_return']:.4f} "
            f"may be off{refined}; raise oracle.resolutions")


def agent_label(cfg: DictConfig, name: str) -> str:
    """One curve per agent preset and variant: "graph", "graph+noise", ..."""
    variant = config.variant_params(cfg).name
    return name if variant == "none" else f"{name}+{variant}"


def provenance() -> dict:
    """run.json's record of how the run was started, and of what besides its config and
    seed decides its floats (provenance.py)."""
    return {
        "command": shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]]),
        "overrides": (list(HydraConfig.get().overrides.task)
                      if HydraConfig.initialized() else []),
        "python": platform.python_version(), "numpy": np.__version__,
        "floats": float_environment(),
    }


@dataclass
class TrainSummary:
    run_dir: Path
    final_return: float
    optimal_return: float
    reached_goal: bool
    n_nodes: int
    training_time: float
    episodes: int
    wall_time: float
    known_map: bool = False  # a known-map planner's run: budgets and planning time

    @property
    def gap_percent(self) -> float | None:
        """None when the goal is not reached: a return cut off by the episode time is no
        distance to the optimum."""
        if not self.reached_goal:
            return None
        return float(gap_percent_of(self.final_return, self.optimal_return))

    def outcome(self) -> str:
        """The final line's first part: the return, and the gap only where there is one."""
        if self.gap_percent is None:
            return (f"return {self.final_return:.4f} (optimum {self.optimal_return:.4f}), "
                    f"{NOT_REACHED}")
        return (f"return {self.final_return:.4f} (optimum {self.optimal_return:.4f}, gap "
                f"{self.gap_percent:.2f} %), goal reached")
