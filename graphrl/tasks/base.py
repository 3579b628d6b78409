"""The two faces of a task: the prior the agent is given, and the hidden environment.

An agent receives a `Prior` and an `EnvironmentInterface`. The interface forwards exactly
three calls (`reset`, `execute`, `wait`) to the hidden environment and nothing else, so the
agent observes reached states, rewards and durations but never obstacles, puddles or the
reward function.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from graphrl.params import ConfigError, at_least, positive
from graphrl.tasks.goals import GoalRegion
from graphrl.tasks.norms import axis_norms, row_norms, vector_norm  # noqa: F401 (re-exported)

# Steps on which a compiled `hold` is checked against the numpy reference before a world
# uses it: the compiled kernels repeat the float operations numpy and its BLAS perform on
# this kind of machine (fused multiply-adds included); on a machine whose BLAS forms them
# otherwise the check fails and the world keeps numpy's path, so results never drift.
COMPILED_HOLD_PROBES = 32


def compiled_hold_agrees(world: HiddenEnvironment, compiled_hold) -> bool:
    """Whether `compiled_hold(u, dt)` gives `HiddenEnvironment.hold`'s floats for `world`."""
    rng = np.random.default_rng(20071)  # a fixed probe, independent of every run's seed
    saved = world.state.copy()
    lo, hi = np.asarray(world.lo, dtype=float), np.asarray(world.hi, dtype=float)
    try:
        for _ in range(COMPILED_HOLD_PROBES):
            x = rng.uniform(lo, hi)
            u = rng.normal(size=len(x))
            dt = float(rng.uniform(1e-3, 0.1))
            world.state = x.copy()
            fast = compiled_hold(u, dt)
            fast_state = world.state.copy()
            world.state = x.copy()
            if fast != HiddenEnvironment.hold(world, u, dt) or not np.array_equal(
                    fast_state, world.state):
                return False
        return True
    finally:
        world.state = saved


def compiled_or_reference_hold(world: HiddenEnvironment, own: type, u: np.ndarray,
                               dt: float) -> float:
    """`world.hold` by the compiled `_compiled_hold` of its class `own`, unless a subclass
    changes the dynamics or the costs, or the compiled step disagrees with numpy here."""
    cls = type(world)
    if cls.advance is not own.advance or cls.cost_rate is not own.cost_rate:
        return HiddenEnvironment.hold(world, u, dt)  # a subclass with other dynamics or costs
    if world._compiled_agrees is None:
        world._compiled_agrees = compiled_hold_agrees(world, world._compiled_hold)
    if not world._compiled_agrees:
        return HiddenEnvironment.hold(world, u, dt)
    return world._compiled_hold(u, dt)


@dataclass(frozen=True)
class ControllerParams:
    """The local controller's settings (values and reasons: graphrl/conf/controller/)."""

    delta: float           # arrival radius, and Algorithm 1's edge-replacement distance
    feedback: bool         # re-aim at the target every control interval
    interval: float        # control interval (s)
    timeout_factor: float  # give up after timeout_factor x planned duration + timeout_extra
    timeout_extra: float

    def __post_init__(self) -> None:
        positive(self, "delta", "interval")
        at_least(self, "timeout_factor", 1.0)
        positive(self, "timeout_extra", allow_zero=True)

    def controller(self, v_max: float) -> StraightLineController:
        if self.delta >= v_max * self.interval:
            # otherwise the controller could stop a whole interval short of its target
            raise ConfigError("controller.delta", f"={self.delta} must be < v_max * "
                              f"controller.interval = {v_max * self.interval}")
        return StraightLineController(v_max=v_max, delta=self.delta, feedback=self.feedback,
                                      interval=self.interval,
                                      timeout_factor=self.timeout_factor,
                                      timeout_extra=self.timeout_extra)


@dataclass(frozen=True)
class VariantParams:
    """A variant of any task (graphrl/conf/variant/): hidden noise, or no known goal."""

    name: str              # the label appended to the agent's curve ("graph+noise")
    velocity_noise: float  # std of Gaussian velocity noise, relative to the commanded speed
    known_goal: bool       # False: V̂ ≡ 0 and only visited states are tested for the goal

    def __post_init__(self) -> None:
        positive(self, "velocity_noise", allow_zero=True)


@dataclass(frozen=True)
class Transition:
    """What the environment reports after running a controller."""

    state: np.ndarray
    reward: float
    duration: float


@dataclass(frozen=True)
class StraightLineController:
    """Local controller a(x, x'): straight line at full speed towards x'.

    Open loop by default (the direction is fixed at the start); with `feedback` it re-aims at
    x' every control interval. It stops once within `delta` of x' (checked at the end of each
    control interval, and intervals are aligned so that one ends exactly at the planned
    arrival), or after `timeout_factor` x planned duration + `timeout_extra` seconds.
    """

    v_max: float
    delta: float = 0.01
    feedback: bool = False
    interval: float = 0.05
    timeout_factor: float = 1.5
    timeout_extra: float = 0.05

    def planned_duration(self, x: np.ndarray, target: np.ndarray) -> np.ndarray:
        return row_norms(np.asarray(target, dtype=float) - np.asarray(x, dtype=float)) / self.v_max

    def timeout(self, planned: float) -> float:
        return self.timeout_factor * planned + self.timeout_extra

    def command(self, x: np.ndarray, x_start: np.ndarray, target: np.ndarray,
                dt: float) -> np.ndarray:
        """Velocity to hold over the next interval of length dt."""
        origin = x if self.feedback else x_start
        aim = target - origin
        dist = vector_norm(aim)
        if dist == 0.0:
            return np.zeros_like(aim)
        speed = self.v_max
        if self.feedback:
            # land on x' instead of overshooting it in the last interval
            speed = min(self.v_max, vector_norm(target - x) / dt)
        return aim * (speed / dist)


@dataclass(frozen=True)
class Prior:
    """Everything the agent is allowed to know about a task."""

    lo: np.ndarray
    hi: np.ndarray
    start: np.ndarray
    goal: GoalRegion
    v_max: float
    controller: StraightLineController
    optimistic_value: Callable[[np.ndarray], np.ndarray]  # V̂(x), shape (..., d) -> (...)
    # whether the agent knows where the goal is; if not, it may only test visited states
    goal_known: bool = True

    @property
    def dim(self) -> int:
        return int(self.start.shape[0])

    @staticmethod
    def distance(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        """The task's metric (Euclidean for every task here)."""
        return row_norms(np.asarray(a, dtype=float) - np.asarray(b, dtype=float))

    @staticmethod
    def local_model(x: np.ndarray, u: np.ndarray, t: np.ndarray) -> np.ndarray:
        """f̂(x, u) = u integrated for time t: knows no walls, obstacles or puddles."""
        return x + u * np.asarray(t)[..., None]

    def in_box(self, x: np.ndarray) -> np.ndarray:
        return np.all((x >= self.lo) & (x <= self.hi), axis=-1)

    def in_goal(self, x: np.ndarray) -> np.ndarray:
        return self.goal.contains(x)


class EnvironmentInterface:
    """The only door from an agent to the hidden environment."""

    __slots__ = ("_reset", "_execute", "_wait")

    def __init__(self, environment: HiddenEnvironment) -> None:
        # bound methods only: the agent gets no handle on the environment's attributes
        self._reset = environment.reset
        self._execute = environment.execute
        self._wait = environment.wait

    def reset(self) -> np.ndarray:
        return self._reset()

    def execute(self, controller: StraightLineController, target: np.ndarray,
                time_limit: float | None = None) -> Transition:
        return self._execute(controller, np.asarray(target, dtype=float), time_limit)

    def wait(self, duration: float) -> Transition:
        return self._wait(duration)


@dataclass
class HiddenEnvironment:
    """True dynamics and reward, integrated in control intervals with fine sub-steps.

    Subclasses define `cost_rate(points)` and `advance(x, u, taus)` (the true motion over
    the sub-step times of one interval). The reward of a transition is -∫ c(x(τ)) dτ, by the
    trapezoid rule on sub-steps of at most `substep` seconds.
    """

    start: np.ndarray
    rng: np.random.Generator
    velocity_noise: float = 0.0  # std of Gaussian velocity noise, relative to commanded speed
    substep: float = 0.001
    state: np.ndarray = field(init=False)

    def __post_init__(self) -> None:
        self.state = np.array(self.start, dtype=float)

    def cost_rate(self, points: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def advance(self, x: np.ndarray, u: np.ndarray, taus: np.ndarray) -> np.ndarray:
        """Positions x(τ) for τ in taus (τ[0] = 0) when holding u from x."""
        raise NotImplementedError

    def reset(self) -> np.ndarray:
        self.state = np.array(self.start, dtype=float)
        return self.state.copy()

    def hold(self, u: np.ndarray, dt: float) -> float:
        """Hold u for dt seconds from the current state; returns the reward."""
        speed = vector_norm(u)
        n = max(1, int(np.ceil(dt * max(speed, 1e-12) / self.substep)))
        taus = np.linspace(0.0, dt, n + 1)
        path = self.advance(self.state, u, taus)
        cost = self.cost_rate(path)
        self.state = path[-1].copy()
        return -float(np.sum(cost[1:] + cost[:-1]) * (dt / n) / 2)

    def wait(self, duration: float) -> Transition:
        reward = self.hold(np.zeros_like(self.state), float(duration)) if duration > 0 else 0.0
        return Transition(self.state.copy(), reward, float(max(duration, 0.0)))

    def execute(self, controller: StraightLineController, target: np.ndarray,
                time_limit: float | None = None) -> Transition:
        x_start = self.state.copy()
        if vector_norm(x_start - target) <= controller.delta:
            return Transition(x_start, 0.0, 0.0)
        planned = float(controller.planned_duration(x_start, target))
        timeout = controller.timeout(planned)
        if time_limit is not None:
            timeout = min(timeout, time_limit)
        t, reward = 0.0, 0.0
        # interval ends are aligned backwards from the planned arrival (the first interval
        # is the short one), so in free space no interval ends within δ < v·interval of x'
        # before the controller actually gets there
        n_intervals = max(1, int(np.ceil(planned / controller.interval - 1e-9)))
        first = planned - controller.interval * (n_intervals - 1)
        steps = 0
        while t < timeout - 1e-12:
            if t < planned - 1e-12:
                dt = first if steps == 0 else min(controller.interval, planned - t)
            else:
                dt = controller.interval
            dt = min(dt, timeout - t)
            u = controller.command(self.state, x_start, target, dt)
            if self.velocity_noise > 0.0:
                u = u + self.rng.normal(0.0, self.velocity_noise * vector_norm(u), u.shape)
            reward += self.hold(u, dt)
            t += dt
            steps += 1
            if vector_norm(self.state - target) <= controller.delta:
                break
        return Transition(self.state.copy(), reward, t)
