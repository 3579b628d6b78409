"""Writing a task in Python: the task API.

A task has two faces (graphrl/tasks/base.py):

- the **prior**, everything an agent may know: the state box `lo`/`hi`, the `start`, the
  `goal` region (membership and distance only), `v_max`, the local controller, and the
  optimistic value V̂ (minus the distance to the goal over `v_max`, or 0 if the goal is
  unknown);
- the **hidden world**, a `HiddenEnvironment` subclass with the true dynamics `advance` and
  the true cost rate `cost_rate` (walls, puddles, a cost map, another robot...). Agents only
  ever reach it through `EnvironmentInterface` (reset, execute, wait); the reward of a move
  is minus the integral of the cost rate along it.

A `Task` joins them and also hands the oracle (and only the oracle) the hidden `cost_rate`
and `blocked` (obstacles), so `graphrl oracle` can compute the optimum of any 2-D or 3-D
task that provides both. A task with `cost_rate=None` has no oracle: `graphrl train` and
`graphrl oracle` then stop with one `error:` line.

**A task class** is a frozen dataclass of the task's parameters (its fields are the config
keys; `__post_init__` checks their ranges, raising `graphrl.params.ConfigError`) with

    def build(self, controller: ControllerParams, variant: VariantParams, name: str) -> Task

which usually ends in `make_task(...)` below. A config names it by import path:

    # mydir/task/my_walls.yaml
    _target_: walls.WallsTask      # module walls (mydir/walls.py, or anywhere importable)
    start: [0.1, 0.1]
    ...

and `graphrl train --config-dir mydir task=my_walls` runs it (the module is looked up on
`sys.path`, then in the current directory and the config directories). See
examples/walls/ for a complete one: a 2-D world with rectangular walls and a cost map.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np

from graphrl.params import ConfigError
from graphrl.tasks.base import ControllerParams, HiddenEnvironment, Prior, VariantParams
from graphrl.tasks.goals import GoalRegion
from graphrl.tasks.registry import Task

__all__ = ["ControllerParams", "HiddenEnvironment", "Task", "VariantParams", "make_task"]


def make_task(name: str, *, lo: Sequence[float], hi: Sequence[float], start: Sequence[float],
              goal: GoalRegion, v_max: float, max_episode_time: float,
              controller: ControllerParams, variant: VariantParams,
              make_world: Callable[[np.random.Generator], HiddenEnvironment],
              cost_rate: Callable[[np.ndarray], np.ndarray] | None,
              blocked: Callable[[np.ndarray], np.ndarray] | None = None,
              oracle_grids: Sequence[int] = ()) -> Task:
    """A `Task` from its prior's parts and its hidden world.

    `make_world(rng)` builds a fresh hidden world (its noise draws from `rng`; the
    variant's `velocity_noise` is the world's to apply). `cost_rate(points)` and
    `blocked(points)` take points of shape (n, d): for the oracle only. The start is
    checked to lie in the box, outside the goal and outside every obstacle.
    """
    lo, hi = np.asarray(lo, dtype=float), np.asarray(hi, dtype=float)
    start = np.asarray(start, dtype=float)
    if not np.all((start >= lo) & (start <= hi)):
        raise ConfigError("task.start", f"={start.tolist()} is outside the state box "
                                        f"[{lo.tolist()}, {hi.tolist()}]")
    if bool(goal.contains(start)):
        raise ConfigError("task.start", f"={start.tolist()} is already inside the goal region")
    if blocked is not None and bool(np.asarray(blocked(start[None]), dtype=bool).reshape(-1)[0]):
        raise ConfigError("task.start", f"={start.tolist()} is inside an obstacle")
    known = variant.known_goal

    def optimistic_value(x: np.ndarray) -> np.ndarray:
        if not known:
            return np.zeros(np.shape(x)[:-1])
        return -goal.distance(x) / v_max

    prior = Prior(lo=lo, hi=hi, start=start, goal=goal, v_max=float(v_max),
                  controller=controller.controller(float(v_max)),
                  optimistic_value=optimistic_value, goal_known=known)
    return Task(name=name, prior=prior, max_episode_time=float(max_episode_time),
                make_world=make_world, cost_rate=cost_rate, blocked=blocked,
                oracle_resolutions=tuple(int(n) for n in oracle_grids))
