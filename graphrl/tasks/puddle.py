"""The continuous-time puddle world (Boyan & Moore 1995; Sutton 1996)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from graphrl.params import one_of, positive, vector
from graphrl.tasks.base import (
    HiddenEnvironment,
    StraightLineController,
    Transition,
    compiled_or_reference_hold,
)
from graphrl.tasks.goals import GoalParams
from graphrl.tasks.kernels import puddle_execute, puddle_hold
from graphrl.tasks.norms import axis_norms

# moves on which the compiled execute is checked against the base class's before a world
# uses it (see `PuddleWorld.execute`)
COMPILED_EXECUTE_PROBES = 32
_DOT_FUSED: list[bool] = []


def _dot_fused() -> bool:
    """Whether numpy's ``v.dot(v)`` of a 2-vector is formed with fused multiply-adds here
    (its BLAS decides; on this project's machine it is not), from fixed random vectors.
    Either way the compiled execute is only used after its own probe agrees."""
    if not _DOT_FUSED:
        v = np.random.default_rng(20073).normal(size=(256, 2))  # a fixed probe
        plain = all(float(r.dot(r)) == r[0] * r[0] + r[1] * r[1] for r in v)
        _DOT_FUSED.append(not plain)
    return _DOT_FUSED[0]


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
    # the same for the compiled execute, per controller
    _execute_agrees: dict = field(default_factory=dict, init=False, repr=False)

    def cost_rate(self, points: np.ndarray) -> np.ndarray:
        return puddle_cost_rate(points, self.puddles, self.penalty, self.combine)

    def advance(self, x: np.ndarray, u: np.ndarray, taus: np.ndarray) -> np.ndarray:
        # clipping a straight motion to a box is exactly sliding along its walls
        return np.clip(x + taus[:, None] * u, self.lo, self.hi)

    def hold(self, u: np.ndarray, dt: float) -> float:
        # the base class's hold with `advance` and `cost_rate` above, compiled: the same
        # float operations (graphrl/tasks/kernels.py), without numpy's per-call overhead
        return compiled_or_reference_hold(self, PuddleWorld, u, dt)

    def execute(self, controller: StraightLineController, target: np.ndarray,
                time_limit: float | None = None) -> Transition:
        # the base class's execute, its interval loop compiled with the hold (the same
        # float operations, graphrl/tasks/kernels.py), where nothing else is in play: no
        # velocity noise (its draws stay numpy's), the plain controller, this class's
        # dynamics, costs and hold, and a probe that found the two equal here
        cls = type(self)
        if (self.velocity_noise > 0.0 or type(controller) is not StraightLineController
                or cls.advance is not PuddleWorld.advance
                or cls.cost_rate is not PuddleWorld.cost_rate
                or cls.hold is not PuddleWorld.hold
                or cls._compiled_hold is not PuddleWorld._compiled_hold
                or not self._compiled_execute_agrees(controller)):
            return HiddenEnvironment.execute(self, controller, target, time_limit)
        return self._compiled_execute(controller, target, time_limit)

    def _compiled_execute(self, controller: StraightLineController, target: np.ndarray,
                          time_limit: float | None) -> Transition:
        self._capsule_arrays()
        c = controller
        state, reward, t = puddle_execute(
            np.asarray(self.state, dtype=float), np.asarray(target, dtype=float),
            float(c.v_max), float(c.delta), bool(c.feedback), float(c.interval),
            float(c.timeout_factor), float(c.timeout_extra),
            0.0 if time_limit is None else float(time_limit), time_limit is not None,
            self.substep, np.asarray(self.lo, dtype=float), np.asarray(self.hi, dtype=float),
            *self._capsules, float(self.penalty), self.combine == "max", _dot_fused())
        self.state = state
        return Transition(state.copy(), float(reward), float(t))

    def _compiled_execute_agrees(self, controller: StraightLineController) -> bool:
        """Whether the compiled execute gives the base class's transitions here, for this
        controller: checked once per controller on fixed random moves (the world's own
        state is restored; its generator is not touched)."""
        verdict = self._execute_agrees.get(controller)
        if verdict is None:
            rng = np.random.default_rng(20072)  # a fixed probe, not a draw of any run
            saved = self.state.copy()
            verdict = True
            try:
                lo, hi = np.asarray(self.lo, dtype=float), np.asarray(self.hi, dtype=float)
                for i in range(COMPILED_EXECUTE_PROBES):
                    x, target = rng.uniform(lo, hi), rng.uniform(lo, hi)
                    if i % 4 == 0:  # short moves, ones within δ, ones with a time limit
                        target = x + rng.normal(size=2) * controller.delta * 2
                    limit = float(rng.uniform(0.01, 0.5)) if i % 3 == 0 else None
                    self.state = x.copy()
                    fast = self._compiled_execute(controller, target, limit)
                    self.state = x.copy()
                    slow = HiddenEnvironment.execute(self, controller, target, limit)
                    verdict &= (fast.reward == slow.reward and fast.duration == slow.duration
                                and fast.state.tobytes() == slow.state.tobytes())
            finally:
                self.state = saved
            self._execute_agrees[controller] = verdict
        return verdict

    def _capsule_arrays(self) -> None:
        if self._capsules is None:
            ab = [np.asarray(p.b, float) - np.asarray(p.a, float) for p in self.puddles]
            self._capsules = (
                np.array([p.a for p in self.puddles], dtype=float).reshape(-1, 2),
                np.array(ab, dtype=float).reshape(-1, 2),
                np.array([float(v @ v) for v in ab]),
                np.array([p.radius for p in self.puddles], dtype=float))

    def _compiled_hold(self, u: np.ndarray, dt: float) -> float:
        self._capsule_arrays()
        state, reward = puddle_hold(np.asarray(self.state, dtype=float),
                                    np.asarray(u, dtype=float), float(dt), self.substep,
                                    np.asarray(self.lo, dtype=float),
                                    np.asarray(self.hi, dtype=float), *self._capsules,
                                    float(self.penalty), self.combine == "max")
        self.state = state
        return float(reward)
