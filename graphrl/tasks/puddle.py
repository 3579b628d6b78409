"""The continuous-time puddle world (Boyan & Moore 1995; Sutton 1996)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from graphrl.params import one_of, positive, vector
from graphrl.tasks.base import HiddenEnvironment, compiled_or_reference_hold
from graphrl.tasks.goals import GoalParams
from graphrl.tasks.kernels import puddle_hold
from graphrl.tasks.norms import axis_norms


@dataclass(frozen=True)
class PuddleParams:
    """A capsule puddle in a config: the segment a-b and the radius around it."""

    a: list[float]
    b: list[float]
    radius: float

    def __post_init__(self) -> None:
        vector(self, "a", 2)
        vector(self, "b", 2)
        positive(self, "radius")


@dataclass(frozen=True)
class PuddleTaskParams:
    """The puddle family (tasks.md `puddle`, `puddle_maze`); values in graphrl/conf/task/."""

    start: list[float]
    goal: GoalParams
    puddles: list[PuddleParams]
    penalty: float            # cost rate per unit of puddle depth
    combine: str              # max: the deepest puddle counts (RLPy); sum (RL-Library)
    v_max: float
    max_episode_time: float
    oracle_grids: list[int]   # the oracle's grid points on the longest side, coarse to fine
    controller_delta: float   # the local controller's δ on this task (controller.delta)
    kind: str = "puddle"

    def __post_init__(self) -> None:
        vector(self, "start", 2)
        positive(self, "penalty", allow_zero=True)
        one_of(self, "combine", ("max", "sum"))
        positive(self, "v_max", "max_episode_time", "controller_delta")


@dataclass(frozen=True)
class Puddle:
    """A capsule: all points within `radius` of the segment a-b."""

    a: np.ndarray
    b: np.ndarray
    radius: float


def segment_distance(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of each point (n, d) to the segment a-b."""
    ab = b - a
    denom = float(ab @ ab)
    t = np.zeros(len(points)) if denom == 0.0 else np.clip((points - a) @ ab / denom, 0.0, 1.0)
    return axis_norms(points - (a + t[:, None] * ab), axis=1)


def puddle_cost_rate(points: np.ndarray, puddles: tuple[Puddle, ...], penalty: float,
                     combine: str) -> np.ndarray:
    """c(x) = 1 + penalty * (max or sum over puddles of depth), depth = max(0, r - dist)."""
    points = np.atleast_2d(points)
    if not puddles:
        return np.ones(len(points))
    depth = np.stack([np.maximum(0.0, p.radius - segment_distance(points, p.a, p.b))
                      for p in puddles])
    combined = depth.max(axis=0) if combine == "max" else depth.sum(axis=0)
    return 1.0 + penalty * combined


@dataclass(kw_only=True)
class PuddleWorld(HiddenEnvironment):
    """Hidden part of the puddle task: puddles, penalty and the walls of the box (the
    values come from the task's parameters, `PuddleTaskParams`)."""

    lo: np.ndarray
    hi: np.ndarray
    puddles: tuple[Puddle, ...]
    penalty: float
    combine: str
    # the puddles as arrays for the compiled hold: a, b - a, (b - a) @ (b - a), radius
    _capsules: tuple[np.ndarray, ...] | None = field(default=None, init=False, repr=False)
    # whether the compiled hold gives numpy's floats on this machine (checked on first use)
    _compiled_agrees: bool | None = field(default=None, init=False, repr=False)

    def cost_rate(self, points: np.ndarray) -> np.ndarray:
        return puddle_cost_rate(points, self.puddles, self.penalty, self.combine)

    def advance(self, x: np.ndarray, u: np.ndarray, taus: np.ndarray) -> np.ndarray:
        # clipping a straight motion to a box is exactly sliding along its walls
        return np.clip(x + taus[:, None] * u, self.lo, self.hi)

    def hold(self, u: np.ndarray, dt: float) -> float:
        # the base class's hold with `advance` and `cost_rate` above, compiled: the same
        # float operations (graphrl/tasks/kernels.py), without numpy's per-call overhead
        return compiled_or_reference_hold(self, PuddleWorld, u, dt)

    def _compiled_hold(self, u: np.ndarray, dt: float) -> float:
        if self._capsules is None:
            ab = [np.asarray(p.b, float) - np.asarray(p.a, float) for p in self.puddles]
            self._capsules = (
                np.array([p.a for p in self.puddles], dtype=float).reshape(-1, 2),
                np.array(ab, dtype=float).reshape(-1, 2),
                np.array([float(v @ v) for v in ab]),
                np.array([p.radius for p in self.puddles], dtype=float))
        state, reward = puddle_hold(np.asarray(self.state, dtype=float),
                                    np.asarray(u, dtype=float), float(dt), self.substep,
                                    np.asarray(self.lo, dtype=float),
                                    np.asarray(self.hi, dtype=float), *self._capsules,
                                    float(self.penalty), self.combine == "max")
        self.state = state
        return float(reward)
