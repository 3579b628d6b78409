"""A task written in Python: a 2-D world with rectangular walls and a cost map.

    graphrl train --config-dir examples/walls task=my_walls train.max_training_time=120
    graphrl oracle --config-dir examples/walls task=my_walls

The config (task/my_walls.yaml) names the class by import path (`_target_: walls.WallsTask`);
its other keys are the class's fields. What the agent may know is the prior: the unit box,
the start, the goal and v_max. The walls and the cost map are the hidden world: the agent
learns them only from where its moves end and what they cost; the oracle reads them to
compute the optimum (see graphrl/tasks/api.py).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graphrl.params import ConfigError, positive, vector
from graphrl.tasks.api import ControllerParams, HiddenEnvironment, Task, VariantParams, make_task
from graphrl.tasks.goals import GoalParams


@dataclass(frozen=True)
class Wall:
    """An axis-aligned rectangle [lo, hi] the agent cannot enter."""

    lo: list[float]
    hi: list[float]

    def __post_init__(self) -> None:
        vector(self, "lo", 2)
        vector(self, "hi", 2)
        if not all(a < b for a, b in zip(self.lo, self.hi, strict=True)):
            raise ConfigError("", f"lo={self.lo} must be < hi={self.hi} in both axes")


def inside(points: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Whether each point (..., 2) lies in any of the rectangles lo, hi (n, 2)."""
    p = np.asarray(points, dtype=float)[..., None, :]
    return np.any(np.all((p >= lo) & (p <= hi), axis=-1), axis=-1)


def cost_lookup(points: np.ndarray, cost: np.ndarray) -> np.ndarray:
    """The cost map's value at each point: cell (row, col) covers the unit box's
    [col / cols, (col + 1) / cols] x [row / rows, (row + 1) / rows]; row 0 is at y = 0."""
    p = np.atleast_2d(np.asarray(points, dtype=float))
    rows, cols = cost.shape
    col = np.clip((p[:, 0] * cols).astype(int), 0, cols - 1)
    row = np.clip((p[:, 1] * rows).astype(int), 0, rows - 1)
    return cost[row, col]


@dataclass(kw_only=True)
class WallsWorld(HiddenEnvironment):
    """The hidden world: straight motion in the unit box that stops dead at a wall, and the
    cost map's rate along the way."""

    lo: np.ndarray
    hi: np.ndarray
    walls_lo: np.ndarray
    walls_hi: np.ndarray
    cost: np.ndarray

    def cost_rate(self, points: np.ndarray) -> np.ndarray:
        return cost_lookup(points, self.cost)

    def advance(self, x: np.ndarray, u: np.ndarray, taus: np.ndarray) -> np.ndarray:
        path = np.clip(x + taus[:, None] * u, self.lo, self.hi)
        hit = inside(path, self.walls_lo, self.walls_hi)
        if hit.any():  # stop at the last sub-step before the wall (path[0] is outside it)
            k = int(np.argmax(hit))
            path[k:] = path[max(k - 1, 0)]
        return path


@dataclass(frozen=True)
class WallsTask:
    """The task class: its fields are the config's keys (task/my_walls.yaml)."""

    start: list[float]
    goal: GoalParams
    walls: list[Wall]
    cost_map: list[list[float]]  # cost rate per cell, row 0 at the bottom; each >= 1
    v_max: float
    max_episode_time: float
    oracle_grids: list[int]

    def __post_init__(self) -> None:
        vector(self, "start", 2)
        positive(self, "v_max", "max_episode_time")
        widths = {len(row) for row in self.cost_map}
        if not self.cost_map or len(widths) != 1 or 0 in widths:
            raise ConfigError("cost_map", " must be a non-empty list of rows of equal length")
        if not all(np.isfinite(c) and c >= 1.0 for row in self.cost_map for c in row):
            raise ConfigError("cost_map", " must hold finite cost rates >= 1 (V̂ assumes 1)")

    def build(self, controller: ControllerParams, variant: VariantParams, name: str) -> Task:
        lo, hi = np.zeros(2), np.ones(2)
        try:
            goal = self.goal.region(2)
        except ConfigError as err:
            raise err.within("task.goal") from None
        walls_lo = np.array([w.lo for w in self.walls], dtype=float).reshape(-1, 2)
        walls_hi = np.array([w.hi for w in self.walls], dtype=float).reshape(-1, 2)
        cost = np.array(self.cost_map, dtype=float)

        def make_world(rng: np.random.Generator) -> WallsWorld:
            return WallsWorld(start=np.asarray(self.start, float), rng=rng,
                              velocity_noise=variant.velocity_noise, lo=lo, hi=hi,
                              walls_lo=walls_lo, walls_hi=walls_hi, cost=cost)

        return make_task(name, lo=lo, hi=hi, start=self.start, goal=goal, v_max=self.v_max,
                         max_episode_time=self.max_episode_time, controller=controller,
                         variant=variant, make_world=make_world,
                         cost_rate=lambda p: cost_lookup(p, cost),
                         blocked=lambda p: inside(p, walls_lo, walls_hi),
                         oracle_grids=self.oracle_grids)
