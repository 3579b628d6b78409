"""Hydra entry points: config -> objects -> run -> files. The library knows nothing of Hydra."""

from __future__ import annotations

import json
import platform
import shlex
import sys
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import hydra
import numpy as np
from hydra.core.hydra_config import HydraConfig
from omegaconf import DictConfig, OmegaConf

from graphrl import oracle as oracle_lib
from graphrl.agents import agent_kind, make_agent, make_policy
from graphrl.analysis.results import metrics_table, write_json, write_table
from graphrl.analysis.summary import gap_percent_of
from graphrl.app import config
from graphrl.app.config import CONF_DIR, plain
from graphrl.params import ConfigError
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
    return build_task(config.task_params(cfg), config.controller_params(cfg),
                      config.variant_params(cfg), label or _choice("task", "puddle"))


# task keys that do not change the optimum (the grids are part of the cache key anyway)
_NOT_IN_SPEC = ("kind", "oracle_grids")


def task_spec(cfg: DictConfig) -> dict:
    """What the optimum depends on: the task and the hidden-side variant."""
    task = {k: v for k, v in plain(cfg.task).items() if k not in _NOT_IN_SPEC}
    return {"task": task, "velocity_noise": config.variant_params(cfg).velocity_noise}


def optimal_return(cfg: DictConfig, task: Task) -> dict:
    oracle = config.oracle_config(cfg)
    cache = Path(oracle.cache_dir)
    if not cache.is_absolute():
        cache = _origin() / cache
    resolutions = oracle.resolutions or task.oracle_resolutions
    return oracle_lib.cached(task, task_spec(cfg), cache, tuple(resolutions))


def check_config(cfg: DictConfig) -> None:
    """Build everything a run needs, so errors surface before any work is done."""
    build_run_task(cfg)
    config.agent_params(cfg)
    config.budget(cfg)
    config.oracle_config(cfg)
    config.snapshot_config(cfg)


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

    @property
    def gap_percent(self) -> float:
        return float(gap_percent_of(self.final_return, self.optimal_return))


class _ProgressBar:
    """Episode, training time and the latest greedy return, as a rich progress bar."""

    def __init__(self, enabled: bool, total: float, label: str) -> None:
        self.enabled = enabled
        if not enabled:
            return
        from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

        self.progress = Progress(TextColumn("{task.description}"), BarColumn(),
                                 TextColumn("{task.fields[status]}"), TimeElapsedColumn(),
                                 transient=False)
        self.task = self.progress.add_task(label, total=total, status="")
        self.last_return = float("nan")
        self.progress.start()

    def update(self, agent, row: dict | None = None) -> None:
        if not self.enabled:
            return
        if row is not None:
            self.last_return = row["eval_return"]
        self.progress.update(self.task, completed=agent.training_time,
                             status=f"episode {agent.episode}  training time "
                                    f"{agent.training_time:7.1f}s  return {self.last_return:8.4f}")

    def close(self) -> None:
        if self.enabled:
            self.progress.stop()


def run_train(cfg: DictConfig, output_dir: str | Path) -> TrainSummary:
    """One training run; writes metrics, the agent's tables, the best path and run.json."""
    out = Path(output_dir)
    out.mkdir(parents=True, exist_ok=True)
    check_config(cfg)
    task = build_run_task(cfg)
    params = config.agent_params(cfg)
    seed = int(cfg.seed)
    agent_rng, run_rng = np.random.default_rng(seed).spawn(2)
    agent = make_agent(params, task.prior, agent_rng)
    oracle = optimal_return(cfg, task)
    budget = config.budget(cfg)
    variant = config.variant_params(cfg).name
    # one curve per agent preset and variant: "graph", "graph+noise", ...
    label = params.name if variant == "none" else f"{params.name}+{variant}"
    bar = _ProgressBar(bool(cfg.progress) and sys.stderr.isatty(), budget.max_training_time,
                       f"{task.name}/{label} seed {seed}")
    wall0 = time.perf_counter()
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

        result = train(task, agent, budget, seed, run_rng, oracle["optimal_return"], label,
                       on_eval=lambda row: bar.update(agent, row),
                       on_episode=lambda: bar.update(agent),
                       snapshot_times=list(snaps.times),
                       on_snapshot=save_snapshot)
    finally:
        bar.close()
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
    write_json({
        "seed": seed, "task": task.name, "agent": label,
        "command": shlex.join([Path(sys.argv[0]).name, *sys.argv[1:]]),
        "overrides": list(HydraConfig.get().overrides.task) if HydraConfig.initialized() else [],
        "config": plain(cfg), "oracle": {k: oracle[k] for k in
                                         ("optimal_return", "grid_size", "refinement_difference")},
        "final_return": summary.final_return, "gap_percent": summary.gap_percent,
        "reached_goal": summary.reached_goal, "n_nodes": summary.n_nodes,
        "training_time": summary.training_time, "episodes": summary.episodes,
        "wall_time": wall, "python": platform.python_version(), "numpy": np.__version__,
    }, out / "run.json")
    return summary


def run_oracle(cfg: DictConfig, output_dir: str | Path) -> dict:
    out = Path(output_dir)
    task = build_run_task(cfg)
    result = optimal_return(cfg, task)
    write_json(result, out / "oracle.json")
    return result


# Runs written before the schedules moved into the graph agent's config and the tasks
# named their kind and oracle grids: what those runs used, so they still load.
_OLD_TASK_KINDS = (("puddles", "puddle", [501, 1001, 2001]), ("obstacles", "arm3", [161, 241, 321]))


def _upgrade(cfg: DictConfig) -> DictConfig:
    cfg = OmegaConf.create(plain(cfg))
    if "schedule" in cfg:
        if cfg.agent.get("kind") == "graph":
            cfg.agent.schedule = cfg.schedule
        del cfg["schedule"]
    cfg.controller.pop("name", None)
    if cfg.agent.get("kind") == "graph":
        # runs from before these additions had switches: the behaviour they had then
        cfg.agent.setdefault("link_came_from", True)
        cfg.agent.setdefault("bound_gp_mean", True)
    for marker, kind, grids in _OLD_TASK_KINDS:
        if marker in cfg.task and "kind" not in cfg.task:
            cfg.task.kind = kind
            cfg.task.setdefault("oracle_grids", grids)
    if cfg.task.get("kind") == "arm3":
        # arm runs from before the oracle's corridor grids: none
        cfg.task.setdefault("oracle_corridor", [])
        cfg.task.setdefault("oracle_corridor_pad", 0.2)
    return cfg


def load_run(run_dir: Path) -> tuple[DictConfig, dict]:
    run_dir = Path(run_dir)
    cfg_path, meta_path = run_dir / ".hydra" / "config.yaml", run_dir / "run.json"
    if not meta_path.exists():
        raise ConfigError(f"run directory {str(run_dir)!r} is not a finished graphrl run "
                          "(missing run.json)")
    meta = json.loads(meta_path.read_text())
    # Hydra's snapshot when the run came through `graphrl train`; run.json keeps the same
    # config for runs made by calling run_train directly
    cfg = OmegaConf.load(cfg_path) if cfg_path.exists() else OmegaConf.create(meta["config"])
    cfg = _upgrade(cfg)
    for stem in agent_kind(config.agent_params(cfg)).tables:
        if not (run_dir / f"{stem}.parquet").exists():
            raise ConfigError(f"run directory {str(run_dir)!r} is not a finished graphrl run "
                              f"(missing {stem}.parquet)")
    return cfg, meta


def evaluate_run(run_dir: Path) -> tuple[Rollout, dict]:
    """Rebuild a finished run's task and greedy policy and execute it again."""
    import pyarrow.parquet as pq

    cfg, meta = load_run(run_dir)
    task = build_run_task(cfg, label=meta["task"])
    tables = {p.stem: pq.read_table(p) for p in sorted(Path(run_dir).glob("*.parquet"))
              if p.stem not in RUN_FILES}
    policy = make_policy(config.agent_params(cfg), tables, task.prior)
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


@hydra.main(version_base="1.3", config_path=CONF_DIR, config_name="train")
@_report_config_errors
def train_main(cfg: DictConfig) -> float:
    s = run_train(cfg, HydraConfig.get().runtime.output_dir)
    print(f"{s.run_dir}: return {s.final_return:.4f} (optimum {s.optimal_return:.4f}, "
          f"gap {s.gap_percent:.2f} %), goal {'reached' if s.reached_goal else 'NOT reached'}, "
          f"{s.n_nodes} nodes, {s.episodes} episodes, training time {s.training_time:.0f} s, "
          f"wall {s.wall_time:.1f} s")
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


