"""The optimal return of a deterministic task, cached per task config.

The oracle is the only code besides the environment that sees the hidden parts of a task.

Tasks without obstacles: fast marching on successively finer grids (`graphrl.oracle.fmm`).
Tasks with obstacles (the arm) get two independent methods, because fast marching sees an
obstacle as a staircase and converges only at first order there:
  1. fast marching, plus its finest grid's path refined by random local moves
     (`graphrl.oracle.path`) and replayed in the hidden world;
  2. continuous path optimisation (`graphrl.oracle.optimise`): the waypoints of the fast
     marching path optimised by SLSQP under the collision constraint and the true cost
     rate, then replayed in the hidden world exactly as an agent's policy is evaluated.
A replayed return is achievable; the reference (`optimal_return`) is the better of the
achievable returns (and of the finest fast-marching value, which it must not exceed by a
margin the grid can explain).
"""

from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from graphrl.files import write_json
from graphrl.oracle import progress
from graphrl.oracle.fmm import oracle_return
from graphrl.oracle.optimise import MARGIN, optimise_path
from graphrl.oracle.path import descend, refine, resample
from graphrl.oracle.study import richardson, subbox_study
from graphrl.params import ConfigError
from graphrl.tasks.registry import Task
from graphrl.training import rollout

DEFAULT_RESOLUTIONS = (501, 1001, 2001)
TOLERANCE = 0.002  # the refinement check: the two finest grids agree to 0.2 %

# Path refinement (tasks with obstacles only): the descended grid path is resampled and
# refined once per waypoint spacing, coarse to fine: few waypoints first (each move shifts
# a long stretch of the path), then twice as many, which can follow the optimum more
# closely. Each round's first move size is half its spacing, less than the distance
# between neighbouring waypoints.
REFINE_SPACINGS = (0.05, 0.025)
# collision checks along segments at the hidden world's own sub-step (the arm checks every
# 0.001 rad), so a path the refinement accepts is one the world lets through
COLLISION_RESOLUTION = 0.001
# a replayed segment that ends farther than this from its end waypoint was stopped by a
# contact (the world halts at the last collision-free state); below it is rounding
REPLAY_ATOL = 1e-9
# the optimiser's collision margin (m) is doubled until its path replays without contact
OPTIMISE_MARGINS = tuple(MARGIN * 2.0 ** k for k in range(4))
# its coarse-to-fine rounds: waypoints in the first, then each round halves every segment
# (arm3: 16 waypoints give 1.333195, 31 give 1.333178)
OPTIMISE_FIRST_WAYPOINTS = 16
OPTIMISE_ROUNDS = 2
# bumped when the oracle of tasks with obstacles changes what it computes: their cached
# results are then recomputed (tasks without obstacles keep their cache keys)
OBSTACLE_METHODS = 3  # 3: on one BLAS thread
# a Richardson extrapolation counts when the observed order of convergence is in this range
RICHARDSON_ORDERS = (0.5, 3.0)


def task_key(spec: Mapping[str, Any], resolutions: Sequence[int],
             obstacles: bool = False) -> str:
    what: dict[str, Any] = {"task": spec, "resolutions": list(resolutions)}
    if obstacles:
        what["methods"] = OBSTACLE_METHODS
    blob = json.dumps(what, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


class WaypointPolicy:
    """The polyline as a policy: its waypoints, one after the other, as the local
    controller's targets (what an agent's greedy policy hands the controller)."""

    def __init__(self, waypoints: np.ndarray) -> None:
        self.waypoints = np.asarray(waypoints, dtype=float)
        self.next = 1

    def reset(self) -> None:
        self.next = 1

    def act(self, state: np.ndarray) -> np.ndarray | None:
        if self.next >= len(self.waypoints):
            return None  # past the last waypoint without reaching the goal: wait it out
        target = self.waypoints[self.next]
        self.next += 1
        return target


def replay(task: Task, w: np.ndarray) -> float:
    """Return of the polyline `w` (from the start) executed in the hidden world.

    Exactly as an agent's greedy policy is evaluated (`graphrl.training.rollout`): the task's
    local controller drives from waypoint to waypoint in the true environment. A segment
    that ends in contact, or an end outside the goal, makes the path not count (-inf).
    """
    if not np.allclose(w[0], task.prior.start, atol=REPLAY_ATOL):
        raise ValueError("the path does not begin at the start")
    env = task.environment(np.random.default_rng(0))  # deterministic tasks: unused
    out = rollout(WaypointPolicy(w), env, task.prior, task.max_episode_time)
    n = min(len(out.states) - 1, len(w) - 1)
    # every waypoint reached exactly (no contact stopped the arm), up to where the goal was
    exact = np.allclose(np.asarray(out.states[1:n + 1]), w[1:n + 1], atol=REPLAY_ATOL)
    return out.ret if (out.reached_goal and exact) else float("-inf")


def optimised_return(task: Task, *paths: np.ndarray) -> dict[str, Any]:
    """Method 2: the continuous optimum near the first of `paths` it can optimise, replayed
    (graphrl.oracle.optimise); each path with a growing collision margin."""
    prior = task.prior
    out: dict[str, Any] = {"optimised_return": float("-inf")}
    for path in paths:
        for margin in OPTIMISE_MARGINS:
            opt = optimise_path(path, task.cost_rate, task.clearance,
                                prior.goal.signed_distance, prior.lo, prior.hi, prior.v_max,
                                margin=margin, first_waypoints=OPTIMISE_FIRST_WAYPOINTS,
                                rounds=OPTIMISE_ROUNDS,
                                min_length=2 * prior.controller.delta)
            ret = replay(task, opt.waypoints) if opt.feasible else float("-inf")
            out = {"optimised_return": ret, "optimised_cost": opt.cost,
                   "optimised_margin": margin, "optimised_waypoints": len(opt.waypoints),
                   "optimised_rounds": [list(h) for h in opt.history],
                   "optimised_path": opt.waypoints.tolist()}
            if np.isfinite(ret):
                return out
    return out


def refined_return(task: Task, T: np.ndarray, axes: list[np.ndarray]) -> tuple[float, np.ndarray]:
    """Method 1's path: the finest grid's path after refinement, executed in the hidden
    world (its return, -inf if it ends in contact or outside the goal), and that path.

    Only for tasks with obstacles, where fast marching converges at first order (see
    `graphrl.oracle.path`).
    """
    prior = task.prior
    grid_path = np.vstack([prior.start, descend(T, axes, prior.start)])
    w = grid_path
    rng = np.random.default_rng(0)  # the oracle is a fixed function of the task
    w = refine_polyline(task, w, rng, resolution=COLLISION_RESOLUTION)
    return replay(task, w), w


def refine_polyline(task: Task, w: np.ndarray, rng: np.random.Generator,
                    resolution: float) -> np.ndarray:
    """`refine` once per spacing of REFINE_SPACINGS (coarse to fine), in the hidden world."""
    prior = task.prior
    for spacing in REFINE_SPACINGS:
        try:
            w, _ = refine(resample(w, spacing), task.cost_rate, task.blocked, prior.in_goal,
                          prior.lo, prior.hi, prior.v_max, rng, resolution=resolution,
                          step=spacing / 2)
        except ValueError:  # a resampled segment grazes an obstacle: keep the last path
            continue
    return w


def replay_polyline(task: Task, w: np.ndarray, rng: np.random.Generator) -> float:
    """The return of driving the hidden world along the polyline `w` at full speed, segment
    by segment (no controller: the segments may be shorter than `replay` can follow); -inf
    if a segment is stopped by a contact or the end is not in the goal."""
    prior = task.prior
    world = task.make_world(rng)
    reward = 0.0
    for a, b in zip(w[:-1], w[1:], strict=True):
        length = float(np.linalg.norm(b - a))
        if length == 0.0:  # a repeated waypoint: nothing to drive
            continue
        # the oracle may drive the hidden world directly: full speed along the segment
        reward += world.hold((b - a) * (prior.v_max / length), length / prior.v_max)
        if not np.allclose(world.state, b, atol=REPLAY_ATOL):
            return float("-inf")
    return reward if bool(prior.in_goal(world.state)) else float("-inf")


def check_task(task: Task) -> None:
    """Refuse, in one line, a task the oracle cannot solve: one that provides no cost
    rate (a task class may leave it out), or has more than 3 dimensions (no grid fits)."""
    if task.cost_rate is None:
        raise ConfigError("oracle: the task provides no cost rate (Task.cost_rate), so its "
                          "optimal return cannot be computed")
    if not 1 <= task.prior.dim <= 3:
        raise ConfigError(f"oracle: the task has {task.prior.dim} dimensions; the "
                          "fast-marching oracle solves 1-D to 3-D tasks only")


def compute(task: Task, resolutions: Sequence[int] = DEFAULT_RESOLUTIONS) -> dict[str, Any]:
    """The oracle of `task`, on one BLAS thread: OpenBLAS splits the path optimisation's
    products over as many threads as the process may use, and sums them in another order
    with each count, so the reference would depend on the cores (measured on the arm:
    -1.3331798 on 2 threads, -1.3331802 on one)."""
    # its lines say how long it has taken and is expected to take
    with threadpool_limits(limits=1), progress.clock(progress.expected_seconds(task, resolutions)):
        return _compute(task, resolutions)


def _compute(task: Task, resolutions: Sequence[int]) -> dict[str, Any]:
    check_task(task)
    prior = task.prior
    finest: dict[str, Any] = {}
    try:
        sol = oracle_return(task.cost_rate, prior.goal.signed_distance, prior.lo, prior.hi,
                            prior.start, tuple(resolutions), blocked=task.blocked,
                            on_finest=lambda T, axes: finest.update(T=T, axes=axes))
    except ValueError as err:
        raise ConfigError(f"oracle: {err}") from None
    result = {
        "task": task.name,
        "optimal_return": sol.optimal_return,
        "grid_size": list(sol.grid_shape),
        "refinement_difference": sol.refinement_difference,
        "converged": bool(sol.refinement_difference <= TOLERANCE),
        "returns": list(sol.returns),
        "grid_shapes": [list(s) for s in sol.grid_shapes],
        "resolutions": list(resolutions),
    }
    if task.blocked is not None and finest:
        log = logging.getLogger("graphrl.oracle")
        log.info("oracle: refining the finest grid's path in continuous space")
        path_return, refined = refined_return(task, finest["T"], finest["axes"])
        log.info("oracle: method 2, path optimisation (SLSQP) from that path")
        result |= {"refined_return": path_return, "refined_waypoints": len(refined)}
        # method 2 starts from the refined path when it is feasible (else from the grid's)
        grid_path = np.vstack([prior.start, descend(finest["T"], finest["axes"],
                                                    prior.start)])
        del finest["T"]
        result |= optimised_return(task, *((refined, grid_path) if np.isfinite(path_return)
                                           else (grid_path,)))
        if task.oracle_corridor:
            log.info("oracle: fast marching in a corridor box, %d spacings",
                     len(task.oracle_corridor))
            # method 1 again, finer: fast marching in a box around the best path found
            best = (result["optimised_path"] if result["optimised_return"] >= path_return
                    else refined)
            if not np.isfinite(max(result["optimised_return"], path_return)):
                best = grid_path  # neither path replays: the box around the grid's
            achieved = max(result["optimised_return"], path_return)
            rows = subbox_study(task, np.asarray(best), task.oracle_corridor,
                                pad=task.oracle_corridor_pad,
                                bound=-achieved if np.isfinite(achieved) else None)
            result |= {"corridor": rows, "corridor_richardson": richardson(
                [r["spacing"] for r in rows], [r["return"] for r in rows])}
        result |= agreement(result)
    return result


def agreement(result: Mapping[str, Any]) -> dict[str, Any]:
    """The reference (the better achievable return) and how far the two methods agree.

    Method 1's value is fast marching's best estimate: the Richardson extrapolation of the
    corridor grids when their observed order is steady (between 0.5 and 3), else the
    finest corridor grid, else the finest grid of the whole box. Method 2's is the
    optimised path's replayed return.
    """
    fmm = result["returns"][-1]
    source = "finest grid of the whole box"
    rows = result.get("corridor", [])
    if rows:
        fmm, source = rows[-1]["return"], f"corridor grid h = {rows[-1]['spacing']:g}"
        rich = result.get("corridor_richardson", {})
        if RICHARDSON_ORDERS[0] <= rich.get("order", 0.0) <= RICHARDSON_ORDERS[1]:
            fmm, source = rich["extrapolated"], "Richardson extrapolation of the corridor grids"
    achievable = [result.get("refined_return", float("-inf")),
                  result.get("optimised_return", float("-inf"))]
    best = max(achievable)
    out: dict[str, Any] = {"fmm_return": fmm, "fmm_source": source}
    if np.isfinite(best):
        out["optimal_return"] = best
        out["methods_difference"] = abs(fmm - best) / abs(best)
        out["methods_agree"] = bool(out["methods_difference"] <= TOLERANCE)
    return out


def verified(r: Mapping[str, Any]) -> bool:
    """Whether the reference passed its check: with obstacles the two methods agree within
    TOLERANCE (the whole box's grids need not converge there); else the two finest grids."""
    if "methods_agree" in r:
        return bool(r["methods_agree"])
    return bool(r.get("converged", True))


def reference_label(r: Mapping[str, Any]) -> str:
    """What the reference return is, in a few words (the figures' legends say it)."""
    if "methods_difference" in r:
        better = ("path optimisation" if r.get("optimised_return", float("-inf"))
                  >= r.get("refined_return", float("-inf")) else "refined grid path")
        return (f"best achievable: {better}, replayed; fast marching within "
                f"{100 * r['methods_difference']:.2f} %")
    if verified(r):
        return "fast marching, converged"
    return "fast marching, NOT converged"


def method_lines(r: Mapping[str, Any]) -> list[str]:
    """What `graphrl oracle` prints about the two methods of a task with obstacles."""
    if "fmm_return" not in r:
        return []
    lines = [f"  method 1, fast marching: {r['fmm_return']:.5f} ({r['fmm_source']}); whole "
             f"box {', '.join(f'{v:.5f}' for v in r['returns'])} coarse to fine, its path "
             f"refined and replayed {r['refined_return']:.5f}"]
    for row in r.get("corridor", []):
        lines.append(f"    corridor grid h = {row['spacing']:.5f} rad "
                     f"({'x'.join(map(str, row['shape']))}): {row['return']:.5f}")
    rich = r.get("corridor_richardson", {})
    if "order" in rich:
        lines.append(f"    observed order {rich['order']:.2f}, Richardson extrapolation "
                     f"{rich['extrapolated']:.5f}")
    if "optimised_return" in r:
        lines.append(f"  method 2, path optimisation: {r['optimised_return']:.5f} replayed "
                     f"({r['optimised_waypoints']} waypoints, collision margin "
                     f"{1000 * r['optimised_margin']:.2f} mm)")
    if "methods_difference" in r:
        lines.append(f"  reference (the better achievable return): {r['optimal_return']:.5f}; "
                     f"the methods differ by {100 * r['methods_difference']:.3f} % "
                     f"({'agree' if r['methods_agree'] else 'do NOT agree'} to 0.2 %)")
    return lines


def cache_path(task: Task, spec: Mapping[str, Any], cache_dir: Path,
               resolutions: Sequence[int] = DEFAULT_RESOLUTIONS) -> Path:
    """Where `cached` keeps the oracle of this exact task config."""
    key = task_key(spec, resolutions, obstacles=task.blocked is not None)
    return Path(cache_dir) / f"{task.name}-{key}.json"


def cached(task: Task, spec: Mapping[str, Any], cache_dir: Path,
           resolutions: Sequence[int] = DEFAULT_RESOLUTIONS) -> dict[str, Any]:
    """The oracle for this exact task config, computed once and then read from the cache."""
    path = cache_path(task, spec, cache_dir, resolutions)
    key = path.stem.removeprefix(f"{task.name}-")
    if path.exists():
        return json.loads(path.read_text())
    result = compute(task, resolutions) | {"task_key": key, "task_config": dict(spec)}
    write_json(result, path)
    return result
