"""`graphrl train agent=ompl_rrtstar|ompl_bitstar`: a known-map planner's run (NOT a learner).

The planner plans on the hidden world (graphrl/planners_known_map/ompl_planner.py). After
each of `agent.planning_times` seconds of planning its best path is replayed in the true
world by `graphrl.training.rollout`, the evaluation every agent's greedy policy gets, with
the evaluation generator a learning run of the same seed uses. The run directory has the
same files and schemas as an agent's run:

- `metrics.parquet`: one row per planning budget. `training_time` is the planning wall time
  spent so far (cumulative seconds of `solve`, measured), so a planner's curve is return
  against planning time; `episode` counts the budgets; `n_nodes`/`n_edges` are the
  planner's tree; `eval_return` is the replayed return (achievable, not the planner's own
  estimate, which `known_map_path.parquet` keeps as `planner_cost`).
- `known_map_path.parquet`: every budget's waypoints; `best_path.parquet`: the last replay.
- `run.json`: as for an agent (`training_time` = planning time), plus `known_map: true`.
"""

from __future__ import annotations

import sys
import time
from pathlib import Path

import numpy as np
import pyarrow as pa
from omegaconf import DictConfig

from graphrl.analysis.results import COMPLETED, INTERRUPTED, gap_percent_of, metrics_table
from graphrl.app import config
from graphrl.app.config import plain
from graphrl.app.interrupts import Interrupted, interrupt_unwrapped
from graphrl.app.run import TrainSummary, agent_label, optimal_return, oracle_warning, provenance
from graphrl.files import write_json, write_table
from graphrl.params import ConfigError
from graphrl.planners_known_map import OMPLPlannerParams, label, require_ompl
from graphrl.planners_known_map.policy import PATH_TABLE, WaypointPolicy
from graphrl.reachable import check_episode_time_oracle
from graphrl.tasks.registry import Task
from graphrl.training import rollout


def path_table(paths) -> pa.Table:
    rows: dict[str, list] = {"budget": [], "planning_time": [], "planning_cpu_time": [],
                             "step": [], "planner_cost": []}
    dim = max((p.waypoints.shape[1] for p in paths if len(p.waypoints)), default=0)
    coords: list[list[float]] = [[] for _ in range(dim)]
    for b, p in enumerate(paths):
        for i, w in enumerate(p.waypoints):
            rows["budget"].append(b)
            rows["planning_time"].append(p.planning_time)
            rows["planning_cpu_time"].append(p.planning_cpu_time)
            rows["step"].append(i)
            rows["planner_cost"].append(p.planner_cost)
            for k in range(dim):
                coords[k].append(float(w[k]))
    cols = {"budget": pa.array(rows["budget"], pa.int64()),
            "planning_time": pa.array(rows["planning_time"], pa.float64()),
            "planning_cpu_time": pa.array(rows["planning_cpu_time"], pa.float64()),
            "step": pa.array(rows["step"], pa.int64()),
            "planner_cost": pa.array(rows["planner_cost"], pa.float64())}
    for k in range(dim):
        cols[f"x{k}"] = pa.array(coords[k], pa.float64())
    return pa.table(cols)


def run_planner(cfg: DictConfig, out: Path, task: Task, params: OMPLPlannerParams):
    require_ompl(params.name)
    from graphrl.planners_known_map.ompl_planner import OMPLPlanner

    seed = int(cfg.seed)
    oracle = optimal_return(cfg, task)
    check_episode_time_oracle(task, oracle)  # no path reaches the goal in the episode time
    warning = oracle_warning(oracle)
    if warning:
        print(warning, file=sys.stderr)
    budget = config.budget(cfg)
    curve = label(agent_label(cfg, params.name))
    # the evaluation generator of a learning run of the same seed (graphrl.training.train)
    _, run_rng = np.random.default_rng(seed).spawn(2)
    _, eval_rng = run_rng.spawn(2)
    eval_env = task.environment(eval_rng)
    wall0 = time.perf_counter()
    try:
        planner = OMPLPlanner(task, params, seed)
    except ValueError as err:
        raise ConfigError("agent", f"={params.name}: {err}") from None
    try:
        with interrupt_unwrapped():
            paths = planner.plan(params.planning_times)
    except KeyboardInterrupt:
        write_json({"status": INTERRUPTED, "seed": seed, "config": plain(cfg),
                    "known_map": True, "training_time": 0.0, "episodes": 0},
                   out / "run.json")
        raise Interrupted(f"interrupted: {out}: while planning (run.json status: "
                          "interrupted; a planner run writes its tables at the end)") from None
    finally:
        planner.close()
    rows, final = [], None
    for k, p in enumerate(paths):
        policy = WaypointPolicy(p.waypoints, task.prior.controller.delta)
        results = [rollout(policy, eval_env, task.prior, task.max_episode_time)
                   for _ in range(budget.eval_rollouts)]
        reached = [r.reached_goal for r in results]
        rows.append({"task": task.name, "agent": curve, "seed": seed, "episode": k + 1,
                     "training_time": p.planning_time,
                     "eval_return": float(np.mean([r.ret for r in results])),
                     "eval_reached_goal": all(reached),
                     "optimal_return": oracle["optimal_return"],
                     "n_nodes": p.n_vertices, "n_edges": p.n_edges,
                     "wall_time": time.perf_counter() - wall0,
                     "eval_rollouts": len(results),
                     "eval_goal_fraction": float(np.mean(reached))})
        final = results[0]
        print(f"{curve}: after {p.planning_time:.1f} s of planning ("
              f"{p.planning_cpu_time:.1f} s CPU): return "
              f"{rows[-1]['eval_return']:.4f} replayed (planner's estimate "
              f"{-p.planner_cost:.4f}), goal {'reached' if all(reached) else 'not reached'}",
              file=sys.stderr)
    wall = time.perf_counter() - wall0
    write_table(metrics_table(rows), out / "metrics.parquet")
    write_table(path_table(paths), out / f"{PATH_TABLE}.parquet")
    write_table(final.table(), out / "best_path.parquet")
    last = rows[-1]
    oracle_meta = {k: oracle[k] for k in ("optimal_return", "grid_size",
                                          "refinement_difference")}
    oracle_meta["converged"] = bool(oracle.get("converged", True))
    meta = {
        **provenance(),
        "status": COMPLETED, "seed": seed, "task": task.name, "agent": curve,
        "known_map": True, "config": plain(cfg), "oracle": oracle_meta,
        "final_return": last["eval_return"],
        # null when the goal is not reached: that return is no distance to the optimum
        "gap_percent": (float(gap_percent_of(last["eval_return"], oracle["optimal_return"]))
                        if last["eval_reached_goal"] else None),
        "reached_goal": last["eval_reached_goal"], "n_nodes": last["n_nodes"],
        "training_time": last["training_time"], "episodes": len(rows), "wall_time": wall,
        "planning_times": [p.planning_time for p in paths],
        # CPU seconds of this process over the same solves: below the wall time when the
        # machine is shared (the planner got less than a core)
        "planning_cpu_times": [p.planning_cpu_time for p in paths],
    }
    write_json(meta, out / "run.json")
    return TrainSummary(out, last["eval_return"], oracle["optimal_return"],
                        last["eval_reached_goal"], last["n_nodes"], last["training_time"],
                        len(rows), wall, known_map=True)
