"""Hydra entry points: config -> objects -> run -> files. The library knows nothing of Hydra."""

from __future__ import annotations

import contextlib
import shutil
import sys
import time
from dataclasses import dataclass, fields
from functools import partial
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from graphrl import oracle as oracle_lib
from graphrl.agents import AGENTS, agent_kind, make_agent, make_policy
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
from graphrl.app.config import CONF_DIR, SnapshotConfig, TrainConfig, plain
from graphrl.app.interrupts import Interrupted, exit_code, interrupt_unwrapped, interrupts
from graphrl.app.known_map import run_planner
from graphrl.app.layout import check_layout, check_schedules
from graphrl.app.progress import RunProgress, compile_seconds
from graphrl.app.run import (
    TrainSummary,
    agent_label,
    optimal_return,
    oracle_warning,
    provenance,
)
from graphrl.app.snapshots import picture_tables, picture_times, snapshot_label
from graphrl.app.upgrade import upgrade_config, upgraded_config
from graphrl.files import RunFileError, read_json, read_parquet, write_json, write_table
from graphrl.params import ConfigError
from graphrl.planners_known_map import is_planner, require_ompl
from graphrl.planners_known_map.policy import PATH_TABLE
from graphrl.planners_known_map.policy import policy_from_tables as planned_policy
from graphrl.reachable import check_episode_time, check_episode_time_oracle
from graphrl.tasks.goals import Box, Disk, HalfPlane
from graphrl.tasks.registry import Task, build_task
from graphrl.training import Agent, Budget, Rollout, RunResult, rollout, train

# files of a run directory that are not agent tables (every other *.parquet is one)
RUN_FILES = ("metrics", "best_path")


def _choice(group: str, default: str) -> str:
    if HydraConfig.initialized():
        return str(HydraConfig.get().runtime.choices.get(group, default))
    return default


def build_run_task(cfg: DictConfig, label: str | None = None) -> Task:
    params = config.task_params(cfg)
    # outside a Hydra run (tests, `run_train` from a script) the preset's name is unknown:
    # the task's kind, not "puddle" for every task
    return build_task(params, config.controller_params(cfg), config.variant_params(cfg),
                      label or _choice("task", str(getattr(params, "kind", "task"))))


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


def check_config(cfg: DictConfig, task: Task | None = None) -> list[str]:
    """Build everything a run needs, so errors surface before any work is done; the
    warnings about its layout (graphrl/app/layout.py), for the command line to print."""
    extra = sorted(set(cfg.keys()) - _TOP_KEYS - {"hydra"})
    if extra:
        raise ConfigError(extra[0], f" is not a key of the train config ('+' adds no new "
                                    f"keys): allowed are {', '.join(sorted(_TOP_KEYS))}")
    seed = cfg.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        raise ConfigError("seed", f"={seed!r} is out of range: must be an integer >= 0")
    task = task if task is not None else build_run_task(cfg)
    _check_goal_in_box(task)
    # an episode shorter than the straight line to the goal at v_max never reaches it
    check_episode_time(task, config.variant_params(cfg).velocity_noise)
    oracle_lib.check_task(task)
    warnings = check_layout(task, config.task_params(cfg))
    params = config.agent_params(cfg)
    check_schedules(params)
    if is_planner(params):  # a known-map planner needs the optional package ompl
        require_ompl(params.name)
    budget = config.budget(cfg)
    config.oracle_config(cfg)
    snapshots = config.snapshot_config(cfg)
    if snapshots.every is not None and snapshots.every < MIN_PICTURE_EVERY:
        raise ConfigError("snapshots.every", f"={snapshots.every:g} would keep "
                                             f"{budget.max_training_time / snapshots.every:.0f} "
                                             f"pictures of a {budget.max_training_time:g} s "
                                             f"budget; allowed: >= {MIN_PICTURE_EVERY:g} s")
    return warnings


# the shortest interval between pictures (each some 30 KB and a greedy rollout's time):
# 900 pictures of the default 900 s budget at the most
MIN_PICTURE_EVERY = 1.0


# what a run's result does not depend on: left out of the fingerprint that decides whether
# a finished run may be skipped when its sweep is re-run (snapshots roll out on their own
# generator)
RESUME_IGNORES = ("progress", "oracle.cache_dir", "snapshots")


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


def blocking_run(run_dir: Path, cfg: DictConfig | dict, resumes_completed: bool) -> str | None:
    """What training into run_dir would destroy, as the end of a one-line error, or None.

    A directory without a run, or with an unfinished run (interrupted, failed, or no
    run.json) of this same config, is free: training there resumes it. A completed run of
    this config is free only where the command skips it (`resumes_completed`: a sweep's
    job); a run of another config is never free.
    """
    run_dir = Path(run_dir)
    path = run_dir / "run.json"
    if not path.is_file():
        return _foreign_files(run_dir, cfg)
    try:
        meta = read_json(path)
    except RunFileError:
        return None  # a run.json cut short: nothing finished is there to lose
    same = "config" in meta and _same_config(meta["config"], cfg)
    status = run_status(meta)
    if status == COMPLETED and same:
        return None if resumes_completed else f"{run_dir} holds a completed run of this config"
    if status != COMPLETED and same:
        return None
    what = "a completed run" if status == COMPLETED else f"an unfinished run ({status})"
    return f"{run_dir} holds {what} of another config"


def _same_config(stored: Any, cfg: DictConfig | dict) -> bool:
    return fingerprint(upgraded_config(stored), RESUME_IGNORES) == \
        fingerprint(plain(cfg), RESUME_IGNORES)


# what Hydra writes into a run directory as the run starts, before graphrl writes anything
_HYDRA_FILES = {".hydra", "train.log"}


def _foreign_files(run_dir: Path, cfg: DictConfig | dict) -> str | None:
    """A directory without run.json: free if empty, or if only a run of this config that
    was killed before its end left files there (its Hydra snapshot says which config)."""
    if not run_dir.is_dir():
        return None
    found = sorted(p.name for p in run_dir.iterdir())
    if not found:
        return None
    snapshot = run_dir / ".hydra" / "config.yaml"
    if snapshot.is_file():
        with contextlib.suppress(Exception):
            if _same_config(OmegaConf.to_container(OmegaConf.load(snapshot)), cfg):
                return None  # this config's run, killed before it wrote run.json
    if set(found) <= _HYDRA_FILES and not snapshot.is_file():
        return None
    shown = ", ".join(found[:3]) + (", ..." if len(found) > 3 else "")
    return f"{run_dir} holds files that are not a run of this config ({shown})"


def clear_run(run_dir: Path) -> None:
    """What a run left in run_dir, for `--overwrite`: its run.json, tables, snapshots,
    figures, log and Hydra snapshot; other files stay."""
    run_dir = Path(run_dir)
    for p in [run_dir / "run.json", run_dir / "train.log", *run_dir.glob("*.parquet")]:
        p.unlink(missing_ok=True)
    for d in (".hydra", "snapshots", "figures"):
        if (run_dir / d).is_dir():
            shutil.rmtree(run_dir / d)


@dataclass
class Learning:
    """A learning run, built from its config before any work is done: what `_train` trains
    and `_write` writes."""

    cfg: DictConfig
    out: Path
    task: Task
    seed: int
    agent: Agent
    run_rng: np.random.Generator  # the training loop's: exploration and evaluation
    budget: Budget
    snapshots: SnapshotConfig
    label: str
    optimum: float  # the optimal return, the oracle's
    oracle_meta: dict  # run.json's account of that optimum
    pictures: tuple[float, ...] = ()  # training times of the picture snapshots


def run_train(cfg: DictConfig, output_dir: str | Path) -> TrainSummary:
    """One training run; writes metrics, the agent's tables, the best path and run.json."""
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    task = build_run_task(cfg)
    check_config(cfg, task)
    _clear_results(out)
    params = config.agent_params(cfg)
    if is_planner(params):  # a known-map planner, not a learner: graphrl/app/known_map.py
        return run_planner(cfg, out, task, params)
    run = _build(cfg, out, task, params)
    result, wall = _train(run)
    return _write(run, result, wall)


def _clear_results(out: Path) -> None:
    """A stale result of an earlier attempt must never pass for this one's."""
    (out / "run.json").unlink(missing_ok=True)
    (out / "metrics.parquet").unlink(missing_ok=True)
    if (out / "snapshots").is_dir():
        shutil.rmtree(out / "snapshots")


def _build(cfg: DictConfig, out: Path, task: Task, params: Any) -> Learning:
    """The config's agent, generators, budget and snapshot times, and the optimum the run
    is measured against."""
    seed = int(cfg.seed)
    agent_rng, run_rng = np.random.default_rng(seed).spawn(2)
    agent = make_agent(params, task.prior, agent_rng)
    oracle = _optimum(cfg, out, task, seed)
    budget, snaps = config.budget(cfg), config.snapshot_config(cfg)
    pictures = picture_times(snaps, budget.max_training_time,
                             agent_kind(params) is AGENTS["graph"])
    return Learning(cfg, out, task, seed, agent, run_rng, budget, snaps,
                    agent_label(cfg, params.name), oracle["optimal_return"],
                    _oracle_meta(oracle), tuple(pictures))


def _optimum(cfg: DictConfig, out: Path, task: Task, seed: int) -> dict:
    """The oracle (`optimal_return`), with a warning when its check failed; an interrupt
    while it is computed leaves a run.json that says so."""
    try:
        with interrupt_unwrapped():
            oracle = optimal_return(cfg, task)
    except KeyboardInterrupt:
        write_json({"status": INTERRUPTED, "seed": seed, "config": plain(cfg),
                    "training_time": 0.0, "episodes": 0}, out / "run.json")
        raise Interrupted(f"interrupted: {out}: while computing the oracle, before training "
                          "(run.json status: interrupted, training time 0 s)") from None
    check_episode_time_oracle(task, oracle)  # the optimal cost bounds every path's time too
    warning = oracle_warning(oracle)
    if warning:
        print(warning, file=sys.stderr)
    return oracle


def _oracle_meta(oracle: dict) -> dict:
    meta = {k: oracle[k] for k in ("optimal_return", "grid_size", "refinement_difference")}
    meta["converged"] = oracle_lib.verified(oracle)
    meta["reference"] = oracle_lib.reference_label(oracle)
    return meta


def _train(run: Learning) -> tuple[RunResult, float]:
    """Train until the budget is spent: the result and the wall time it took. An interrupt
    writes what the run has learned so far and raises Interrupted."""
    bar = _progress(run)
    rows: list[dict] = []  # the evaluations so far, kept if the run is interrupted

    def on_eval(row: dict) -> None:
        rows.append(row)
        bar.update(run.agent, row)

    wall0 = time.perf_counter()
    try:
        with interrupt_unwrapped():
            result = train(run.task, run.agent, run.budget, run.seed, run.run_rng, run.optimum,
                           run.label, on_eval=on_eval, on_episode=lambda: bar.update(run.agent),
                           snapshot_times=[*run.snapshots.times, *run.pictures],
                           on_snapshot=partial(_write_snapshot, run))
    except KeyboardInterrupt:
        bar.close()
        raise _write_interrupted(run, rows, time.perf_counter() - wall0) from None
    finally:
        bar.close(run.agent)
    return result, time.perf_counter() - wall0


def _progress(run: Learning) -> RunProgress:
    """A bar in a terminal; plain lines to stdout and train.log otherwise, and in a multirun
    (whose workers' bars would overwrite each other)."""
    return RunProgress(bool(run.cfg.progress), run.budget.max_training_time,
                       run.budget.max_episodes, f"{run.task.name}/{run.label} seed {run.seed}",
                       bar=sys.stderr.isatty() and not _multirun(),
                       compiling=compile_seconds(config.agent_params(run.cfg)))


def _write_snapshot(run: Learning, name: str, path: Rollout) -> None:
    """The agent's tables and its greedy path at a snapshot, in snapshots/NAME/."""
    if name == "first_goal" and not run.snapshots.first_goal:
        return  # only when asked for
    where = run.out / "snapshots" / name
    picture = name in {snapshot_label(t) for t in run.pictures}
    tables = run.agent.tables()
    for key, table in (picture_tables(tables) if picture else tables).items():
        write_table(table, where / f"{key}.parquet")
    write_table(path.table(), where / "best_path.parquet")
    write_json({"training_time": run.agent.training_time, "episode": run.agent.episode,
                "return": path.ret, "reached_goal": path.reached_goal, "picture": picture},
               where / "snapshot.json")


def _write_interrupted(run: Learning, rows: list[dict], wall: float) -> Interrupted:
    """What the run learned before it was interrupted: its evaluations, and the agent's
    tables if they can be read mid-episode; run.json last, saying where it stopped."""
    if rows:
        write_table(metrics_table(rows), run.out / "metrics.parquet")
    with contextlib.suppress(Exception):
        for stem, table in run.agent.tables().items():
            if stem not in RUN_FILES:
                write_table(table, run.out / f"{stem}.parquet")
    write_json(_meta(run, INTERRUPTED, rows, wall), run.out / "run.json")
    written = (f"{len(rows)} evaluation{'s' if len(rows) != 1 else ''} written "
               "(metrics.parquet; run.json status: interrupted)" if rows else
               "no evaluation yet (run.json status: interrupted)")
    return Interrupted(
        f"interrupted: {run.out}: stopped at training time {run.agent.training_time:.1f} s "
        f"of {run.budget.max_training_time:g} s; {written}")


def _write(run: Learning, result: RunResult, wall: float) -> TrainSummary:
    """The finished run's tables: metrics, the agent's and the best path; run.json, the
    completion marker, last (each file atomically)."""
    tables = run.agent.tables()  # keyed by file stem: graph_nodes, ps_model, td_weights, ...
    clash = set(tables) & set(RUN_FILES)
    if clash:
        raise ValueError(f"agent tables {sorted(clash)} would overwrite run files")
    write_table(metrics_table(result.rows), run.out / "metrics.parquet")
    for stem, table in tables.items():
        write_table(table, run.out / f"{stem}.parquet")
    write_table(result.final.table(), run.out / "best_path.parquet")
    write_json(_meta(run, COMPLETED, result.rows, wall), run.out / "run.json")
    last = result.rows[-1]
    return TrainSummary(run.out, last["eval_return"], run.optimum, last["eval_reached_goal"],
                        last["n_nodes"], run.agent.training_time, run.agent.episode, wall)


def _meta(run: Learning, status: str, rows: list[dict], wall: float) -> dict:
    """run.json: the run's status, config, optimum and last evaluation, and its provenance."""
    last = rows[-1] if rows else {}
    return {
        "status": status, "seed": run.seed, "task": run.task.name, "agent": run.label,
        "config": plain(run.cfg), "oracle": run.oracle_meta,
        "final_return": last.get("eval_return"),
        # null when the goal is not reached: that return is cut off, no distance to the optimum
        "gap_percent": (float(gap_percent_of(last["eval_return"], run.optimum))
                        if last and last.get("eval_reached_goal") else None),
        "reached_goal": last.get("eval_reached_goal"), "n_nodes": last.get("n_nodes"),
        "training_time": run.agent.training_time, "episodes": run.agent.episode,
        "wall_time": wall, **provenance(),
    }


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
            raise SystemExit(exit_code()) from None
    print(f"{s.run_dir}: {s.outcome()}, "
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


