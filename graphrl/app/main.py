"""Hydra entry points: config -> objects -> run -> files. The library knows nothing of Hydra."""

from __future__ import annotations

import contextlib
import fcntl
import logging
import platform
import shlex
import shutil
import signal
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from graphrl import oracle as oracle_lib
from graphrl.agents import agent_kind, make_agent, make_policy
from graphrl.analysis.results import (
    COMPLETED,
    FAILED,
    INTERRUPTED,
    fingerprint,
    gap_percent_of,
    metrics_table,
    run_status,
)
from graphrl.app import config
from graphrl.app.config import CONF_DIR, TrainConfig, plain
from graphrl.app.progress import RunProgress
from graphrl.app.provenance import float_environment
from graphrl.app.upgrade import upgrade_config, upgraded_config
from graphrl.files import RunFileError, read_json, read_parquet, write_json, write_table
from graphrl.params import ConfigError
from graphrl.planners_known_map import is_planner, require_ompl
from graphrl.planners_known_map.policy import PATH_TABLE
from graphrl.planners_known_map.policy import policy_from_tables as planned_policy
from graphrl.tasks.goals import Box, Disk, HalfPlane
from graphrl.tasks.registry import Task, build_task
from graphrl.training import Rollout, rollout, train

# files of a run directory that are not agent tables (every other *.parquet is one)
RUN_FILES = ("metrics", "best_path")


def _choice(group: str, default: str) -> str:
    if HydraConfig.initialized():
        return str(HydraConfig.get().runtime.choices.get(group, default))
    return default


def _origin() -> Path:
    """The directory graphrl was started from (Hydra does not chdir in version_base 1.3)."""
    return Path(hydra.utils.get_original_cwd()) if HydraConfig.initialized() else Path.cwd()


def build_run_task(cfg: DictConfig, label: str | None = None) -> Task:
    params = config.task_params(cfg)
    # outside a Hydra run (tests, `run_train` from a script) the preset's name is unknown:
    # the task's kind, not "puddle" for every task
    return build_task(params, config.controller_params(cfg), config.variant_params(cfg),
                      label or _choice("task", str(getattr(params, "kind", "task"))))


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
        fcntl.flock(f, fcntl.LOCK_EX)
        try:
            if not entry.exists():
                # the arm's takes minutes: say what is being computed (stdout and the log)
                logging.getLogger("graphrl.oracle").info(
                    "oracle: the optimal return of %s by fast marching on %s grids%s, then "
                    "cached in %s", task.name, "/".join(map(str, resolutions)),
                    " and path refinement" if task.blocked is not None else "", cache)
            else:
                try:
                    read_json(entry)
                except RunFileError as err:  # a broken cache entry is computed again
                    print(f"warning: oracle cache {err}: computing it again", file=sys.stderr)
                    entry.unlink()
            return oracle_lib.cached(task, spec, cache, resolutions)
        finally:
            fcntl.flock(f, fcntl.LOCK_UN)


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


# top-level keys of the train config; `+key=...` on anything else is refused
_TOP_KEYS = {f.name for f in fields(TrainConfig)}


def _check_goal_in_box(task: Task) -> None:
    p = task.prior
    lo, hi = np.asarray(p.lo, float), np.asarray(p.hi, float)
    goal = p.goal
    box = f"the box [{', '.join(f'{v:g}' for v in lo)}] to [{', '.join(f'{v:g}' for v in hi)}]"
    if isinstance(goal, Disk) and np.shape(goal.center) == lo.shape:
        gap = float(np.linalg.norm(np.clip(goal.center, lo, hi) - goal.center))
        if gap >= goal.radius:
            raise ConfigError("task.goal", f"the disk at {np.asarray(goal.center).tolist()} "
                                           f"with radius {goal.radius:g} lies outside {box}; "
                                           "it must overlap the box")
    elif isinstance(goal, Box) and np.shape(goal.lo) == lo.shape:
        if np.any(np.asarray(goal.lo) > hi) or np.any(np.asarray(goal.hi) < lo):
            raise ConfigError("task.goal", f"the box {np.asarray(goal.lo).tolist()} to "
                                           f"{np.asarray(goal.hi).tolist()} lies outside {box}; "
                                           "it must overlap the box")
    elif isinstance(goal, HalfPlane) and np.shape(goal.a) == lo.shape:
        a = np.asarray(goal.a, float)
        best = float(np.sum(np.where(a > 0, a * hi, a * lo)))  # max of a.x over the box
        if best < goal.b:
            raise ConfigError("task.goal", f"the half-plane {a.tolist()}·x >= {goal.b:g} "
                                           f"misses {box}; it must overlap the box")


def check_config(cfg: DictConfig, task: Task | None = None) -> None:
    """Build everything a run needs, so errors surface before any work is done."""
    extra = sorted(set(cfg.keys()) - _TOP_KEYS - {"hydra"})
    if extra:
        raise ConfigError(extra[0], f" is not a key of the train config ('+' adds no new "
                                    f"keys): allowed are {', '.join(sorted(_TOP_KEYS))}")
    seed = cfg.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError("seed", f"={seed!r} is out of range: must be an integer >= 0")
    task = task if task is not None else build_run_task(cfg)
    _check_goal_in_box(task)
    oracle_lib.check_task(task)
    params = config.agent_params(cfg)
    if is_planner(params):  # a known-map planner needs the optional package ompl
        require_ompl(params.name)
    config.budget(cfg)
    config.oracle_config(cfg)
    config.snapshot_config(cfg)


# what a run's result does not depend on: left out of the fingerprint that decides whether
# a finished run may be skipped when its sweep is re-run
RESUME_IGNORES = ("progress", "oracle.cache_dir")


def run_completed(run_dir: Path, cfg: DictConfig | dict) -> bool:
    """Whether run_dir holds a completed run of exactly this config (its run.json is
    written last, with status completed)."""
    path = Path(run_dir) / "run.json"
    if not path.is_file():
        return False
    try:
        meta = read_json(path)
    except RunFileError:
        return False
    if run_status(meta) != COMPLETED or "config" not in meta:
        return False
    # a switch added since the run was made counts as what the run did (`upgrade_config`): a
    # new addition that is off leaves every finished run valid
    stored = upgraded_config(meta["config"])
    return fingerprint(stored, RESUME_IGNORES) == fingerprint(plain(cfg), RESUME_IGNORES)


class Interrupted(KeyboardInterrupt):
    """A run stopped by SIGINT or SIGTERM, after writing what it had."""

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message


@contextlib.contextmanager
def interrupts() -> Iterator[None]:
    """SIGTERM (and SIGINT, also where a launcher ignores it) raise KeyboardInterrupt, so a
    run can write what it has before it stops."""
    def handler(signum, frame):
        raise KeyboardInterrupt(signal.Signals(signum).name)

    try:
        old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:  # not the main thread: nothing to install
        yield
        return
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@contextlib.contextmanager
def interrupt_unwrapped() -> Iterator[None]:
    """An interrupt that lands inside a compiled (numba) call surfaces as a SystemError
    ("... returned a result with an exception set") caused, perhaps through further
    SystemErrors, by the KeyboardInterrupt:
    re-raise the interrupt itself, so the run stops as interrupted, not as failed."""
    try:
        yield
    except SystemError as err:
        # the interrupt may sit several SystemErrors deep (a dispatcher wrapping numba's
        # own unpickle callback, which the signal landed in)
        cause: BaseException | None = err
        seen = 0
        while isinstance(cause, SystemError) and seen < 16:
            cause = cause.__cause__ or cause.__context__
            seen += 1
        if isinstance(cause, KeyboardInterrupt):
            raise KeyboardInterrupt(*cause.args) from None
        raise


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
    def gap_percent(self) -> float:
        return float(gap_percent_of(self.final_return, self.optimal_return))


def run_train(cfg: DictConfig, output_dir: str | Path) -> TrainSummary:
    """One training run; writes metrics, the agent's tables, the best path and run.json."""
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    task = build_run_task(cfg)
    check_config(cfg, task)
    # a stale result of an earlier attempt must never pass for this one's
    (out / "run.json").unlink(missing_ok=True)
    (out / "metrics.parquet").unlink(missing_ok=True)
    if (out / "snapshots").is_dir():
        shutil.rmtree(out / "snapshots")
    params = config.agent_params(cfg)
    if is_planner(params):  # a known-map planner, not a learner: graphrl/app/known_map.py
        from graphrl.app.known_map import run_planner
        return run_planner(cfg, out, task, params)
    seed = int(cfg.seed)
    agent_rng, run_rng = np.random.default_rng(seed).spawn(2)
    agent = make_agent(params, task.prior, agent_rng)
    try:
        with interrupt_unwrapped():
            oracle = optimal_return(cfg, task)
    except KeyboardInterrupt:
        write_json({"status": INTERRUPTED, "seed": seed, "config": plain(cfg),
                    "training_time": 0.0, "episodes": 0}, out / "run.json")
        raise Interrupted(f"interrupted: {out}: while computing the oracle, before training "
                          "(run.json status: interrupted, training time 0 s)") from None
    warning = oracle_warning(oracle)
    if warning:
        print(warning, file=sys.stderr)
    oracle_meta = {k: oracle[k] for k in ("optimal_return", "grid_size", "refinement_difference")}
    oracle_meta["converged"] = oracle_lib.verified(oracle)
    oracle_meta["reference"] = oracle_lib.reference_label(oracle)
    budget = config.budget(cfg)
    variant = config.variant_params(cfg).name
    # one curve per agent preset and variant: "graph", "graph+noise", ...
    label = params.name if variant == "none" else f"{params.name}+{variant}"
    # a bar in a terminal; plain lines to stdout and train.log otherwise, and in a multirun
    # (whose workers' bars would overwrite each other)
    multirun = HydraConfig.initialized() and HydraConfig.get().mode.name == "MULTIRUN"
    bar = RunProgress(bool(cfg.progress), budget.max_training_time, budget.max_episodes,
                      f"{task.name}/{label} seed {seed}",
                      bar=sys.stderr.isatty() and not multirun)
    wall0 = time.perf_counter()
    rows: list[dict] = []  # the evaluations so far, kept if the run is interrupted

    def on_eval(row: dict) -> None:
        rows.append(row)
        bar.update(agent, row)

    def meta(status: str, wall: float) -> dict:
        last = rows[-1] if rows else {}
        return {
            "status": status, "seed": seed, "task": task.name, "agent": label,
            "command": shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]]),
            "overrides": (list(HydraConfig.get().overrides.task)
                          if HydraConfig.initialized() else []),
            "config": plain(cfg), "oracle": oracle_meta,
            "final_return": last.get("eval_return"),
            "gap_percent": (float(gap_percent_of(last["eval_return"], oracle["optimal_return"]))
                            if last else None),
            "reached_goal": last.get("eval_reached_goal"), "n_nodes": last.get("n_nodes"),
            "training_time": agent.training_time, "episodes": agent.episode,
            "wall_time": wall, "python": platform.python_version(), "numpy": np.__version__,
            "floats": float_environment(),  # what else decides the floats (provenance.py)
        }

    try:
        snaps = config.snapshot_config(cfg)

        def save_snapshot(name: str, path: Rollout) -> None:
            if name == "first_goal" and not snaps.first_goal:
                return  # only when asked for
            for key, table in agent.tables().items():
                write_table(table, out / "snapshots" / name / f"{key}.parquet")
            write_table(path.table(), out / "snapshots" / name / "best_path.parquet")
            write_json({"training_time": agent.training_time, "episode": agent.episode,
                        "return": path.ret, "reached_goal": path.reached_goal},
                       out / "snapshots" / name / "snapshot.json")

        with interrupt_unwrapped():
            result = train(task, agent, budget, seed, run_rng, oracle["optimal_return"],
                           label, on_eval=on_eval, on_episode=lambda: bar.update(agent),
                           snapshot_times=list(snaps.times), on_snapshot=save_snapshot)
    except KeyboardInterrupt:
        bar.close()
        wall = time.perf_counter() - wall0
        # what the run learned so far: its evaluations, and the agent's tables if they can
        # be read mid-episode; run.json last, saying where it stopped
        if rows:
            write_table(metrics_table(rows), out / "metrics.parquet")
        with contextlib.suppress(Exception):
            for stem, table in agent.tables().items():
                if stem not in RUN_FILES:
                    write_table(table, out / f"{stem}.parquet")
        write_json(meta(INTERRUPTED, wall), out / "run.json")
        raise Interrupted(
            f"interrupted: {out}: stopped at training time {agent.training_time:.1f} s of "
            f"{budget.max_training_time:g} s; {len(rows)} evaluations written "
            "(metrics.parquet; run.json status: interrupted)") from None
    finally:
        bar.close(agent)
    wall = time.perf_counter() - wall0

    tables = agent.tables()  # keyed by file stem: graph_nodes, ps_model, td_weights, ...
    clash = set(tables) & set(RUN_FILES)
    if clash:
        raise ValueError(f"agent tables {sorted(clash)} would overwrite run files")
    write_table(metrics_table(result.rows), out / "metrics.parquet")
    for stem, table in tables.items():
        write_table(table, out / f"{stem}.parquet")
    write_table(result.final.table(), out / "best_path.parquet")
    last = result.rows[-1]
    summary = TrainSummary(out, last["eval_return"], oracle["optimal_return"],
                           last["eval_reached_goal"], last["n_nodes"], agent.training_time,
                           agent.episode, wall)
    # the completion marker: written last, atomically
    write_json(meta(COMPLETED, wall), out / "run.json")
    return summary


def run_oracle(cfg: DictConfig, output_dir: str | Path) -> dict:
    out = Path(output_dir)
    task = build_run_task(cfg)
    result = optimal_return(cfg, task)
    write_json(result, out / "oracle.json")
    return result


def load_run(run_dir: Path, unfinished_ok: bool = False) -> tuple[DictConfig, dict]:
    """A run's config and run.json; RunFileError naming the file that is broken. Only a
    completed run unless `unfinished_ok` (e.g. for plotting an interrupted run's graph)."""
    run_dir = Path(run_dir)
    cfg_path, meta_path = run_dir / ".hydra" / "config.yaml", run_dir / "run.json"
    if not meta_path.exists():
        raise ConfigError(f"run directory {str(run_dir)!r} is not a finished graphrl run "
                          "(missing run.json)")
    meta = read_json(meta_path)
    if not unfinished_ok and run_status(meta) != COMPLETED:
        raise RunFileError(f"{meta_path}: the run did not complete (status: "
                           f"{run_status(meta)})")
    # Hydra's snapshot when the run came through `graphrl train`; run.json keeps the same
    # config for runs made by calling run_train directly
    if cfg_path.exists():
        try:
            cfg = OmegaConf.load(cfg_path)
        except Exception as err:  # truncated or not YAML
            first = str(err).strip().splitlines()[:1] or [type(err).__name__]
            raise RunFileError(f"{cfg_path}: truncated or not YAML ({first[0]})") from None
        if not isinstance(cfg, DictConfig) or "agent" not in cfg or "task" not in cfg:
            raise RunFileError(f"{cfg_path}: not a graphrl train config (no agent or task)")
    elif isinstance(meta.get("config"), dict):
        cfg = OmegaConf.create(meta["config"])
    else:
        raise RunFileError(f"{cfg_path}: missing (and {meta_path} holds no config)")
    cfg = upgrade_config(cfg)
    config.import_dirs_of_run(run_dir)  # where a task class (`_target_`) was found
    params = config.agent_params(cfg)
    stems = (PATH_TABLE,) if is_planner(params) else agent_kind(params).tables
    for stem in stems:
        if not (run_dir / f"{stem}.parquet").exists():
            raise ConfigError(f"run directory {str(run_dir)!r} is not a finished graphrl run "
                              f"(missing {stem}.parquet)")
    return cfg, meta


def evaluate_run(run_dir: Path) -> tuple[Rollout, dict]:
    """Rebuild a finished run's task and greedy policy and execute it again."""
    cfg, meta = load_run(run_dir)
    task = build_run_task(cfg, label=meta["task"])
    tables = {p.stem: read_parquet(p) for p in sorted(Path(run_dir).glob("*.parquet"))
              if p.stem not in RUN_FILES}
    try:
        params = config.agent_params(cfg)
        policy = (planned_policy(tables, task.prior) if is_planner(params)
                  else make_policy(params, tables, task.prior))
    except (KeyError, ValueError, TypeError, IndexError) as err:
        if isinstance(err, ConfigError):
            raise
        raise RunFileError(f"{run_dir}: its agent tables ({', '.join(sorted(tables))}.parquet) "
                           f"do not make a policy ({type(err).__name__}: {err})") from None
    _, run_rng = np.random.default_rng(int(cfg.seed)).spawn(2)
    _, eval_rng = run_rng.spawn(2)
    env = task.environment(eval_rng)
    return rollout(policy, env, task.prior, task.max_episode_time), meta


def _report_config_errors(fn):
    def wrapper(cfg: DictConfig) -> Any:
        try:
            return fn(cfg)
        except ConfigError as err:
            where = ""
            if HydraConfig.initialized() and HydraConfig.get().mode.name == "MULTIRUN":
                job = HydraConfig.get().job
                where = f"job {job.num} ({' '.join(job.override_dirname.split(','))}): "
            print(f"error: {where}{err}", file=sys.stderr)
            raise SystemExit(2) from None
    wrapper.__name__ = fn.__name__
    wrapper.__doc__ = fn.__doc__
    return wrapper


def _multirun() -> bool:
    return HydraConfig.initialized() and HydraConfig.get().mode.name == "MULTIRUN"


def _job_failed(cfg: DictConfig, out: Path, err: BaseException) -> None:
    """A sweep's job that failed: say so in its run.json (the launching process reports it
    when the other jobs have finished) instead of taking the other jobs down."""
    message = str(err) if isinstance(err, ConfigError) else f"{type(err).__name__}: {err}"
    message = " ".join(message.split())
    with contextlib.suppress(Exception):
        write_json({"status": FAILED, "error": message, "config": plain(cfg),
                    "seed": cfg.get("seed")}, out / "run.json")


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="train")
@_report_config_errors
def train_main(cfg: DictConfig) -> float | None:
    out = Path(HydraConfig.get().runtime.output_dir)
    if _multirun():
        # one job of a sweep: skipped when it completed before (a re-run sweep resumes);
        # never raises, so joblib does not cancel the other jobs
        if run_completed(out, cfg):
            return None
        try:
            with interrupts():
                s = run_train(cfg, out)
        except Interrupted as err:
            print(err.message, file=sys.stderr)
            return None
        except Exception as err:
            _job_failed(cfg, out, err)
            return None
    else:
        try:
            with interrupts():
                s = run_train(cfg, out)
        except Interrupted as err:
            print(err.message, file=sys.stderr)
            raise SystemExit(130) from None
    print(f"{s.run_dir}: return {s.final_return:.4f} (optimum {s.optimal_return:.4f}, "
          f"gap {s.gap_percent:.2f} %), goal {'reached' if s.reached_goal else 'NOT reached'}, "
          + (f"{s.n_nodes} tree nodes, {s.episodes} planning budgets, planning time "
             f"{s.training_time:.0f} s (a known-map planner, not a learner), "
             if s.known_map else
             f"{s.n_nodes} nodes, {s.episodes} episodes, training time {s.training_time:.0f} s, ")
          + f"wall {s.wall_time:.1f} s")
    return s.final_return


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="oracle")
@_report_config_errors
def oracle_main(cfg: DictConfig) -> float:
    r = run_oracle(cfg, HydraConfig.get().runtime.output_dir)
    print(f"optimal return {r['optimal_return']:.5f} on a {'x'.join(map(str, r['grid_size']))} "
          f"grid; refinement difference {100 * r['refinement_difference']:.3f} % "
          f"({'converged' if r['converged'] else 'NOT converged'} to 0.2 %)")
    for line in oracle_lib.method_lines(r):
        print(line)
    return r["optimal_return"]


