"""The optimal return of a deterministic task, cached per task config.

The oracle is the only code besides the environment that sees the hidden parts of a task.
"""

from __future__ import annotations

import hashlib
import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from graphrl.analysis.results import write_json
from graphrl.oracle.fmm import oracle_return
from graphrl.oracle.path import descend, refine, resample
from graphrl.params import ConfigError
from graphrl.tasks.registry import Task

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


def task_key(spec: Mapping[str, Any], resolutions: Sequence[int]) -> str:
    blob = json.dumps({"task": spec, "resolutions": list(resolutions)}, sort_keys=True)
    return hashlib.sha256(blob.encode()).hexdigest()[:16]


def refined_return(task: Task, T: np.ndarray, axes: list[np.ndarray]) -> tuple[float, int]:
    """Return of the finest grid's path after refinement, executed in the hidden world.

    Only for tasks with obstacles, where fast marching converges at first order (see
    `graphrl.oracle.path`). A replay that ends in contact or outside the goal does not
    count (-inf).
    """
    prior = task.prior
    w = np.vstack([prior.start, descend(T, axes, prior.start)])
    rng = np.random.default_rng(0)  # the oracle is a fixed function of the task
    w = refine_polyline(task, w, rng, resolution=COLLISION_RESOLUTION)
    return replay_polyline(task, w, rng), len(w)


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
    by segment; -inf if a segment is stopped by a contact or the end is not in the goal."""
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
        path_return, n_waypoints = refined_return(task, finest["T"], finest["axes"])
        # an executed path's return is achievable, so the better of the two is the reference;
        # the fast-marching value stays in `returns` (its last entry: the finest grid)
        result |= {"refined_return": path_return, "refined_waypoints": n_waypoints,
                   "optimal_return": max(sol.optimal_return, path_return)}
    return result


def cached(task: Task, spec: Mapping[str, Any], cache_dir: Path,
           resolutions: Sequence[int] = DEFAULT_RESOLUTIONS) -> dict[str, Any]:
    """The oracle for this exact task config, computed once and then read from the cache."""
    key = task_key(spec, resolutions)
    path = Path(cache_dir) / f"{task.name}-{key}.json"
    if path.exists():
        return json.loads(path.read_text())
    result = compute(task, resolutions) | {"task_key": key, "task_config": dict(spec)}
    write_json(result, path)
    return result
