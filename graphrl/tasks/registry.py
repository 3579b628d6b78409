"""Tasks from their parameters: one registry maps a task kind to its parameter type and
builder. Only the oracle and the environment see what a `Task` hides from the agent."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from graphrl.params import ConfigError
from graphrl.tasks.arm import (
    ArmBody,
    ArmTaskParams,
    ArmWorld,
    Rectangles,
    TipDisk,
    clearance,
    collides,
    stability_cost_rate,
)
from graphrl.tasks.base import (
    ControllerParams,
    EnvironmentInterface,
    HiddenEnvironment,
    Prior,
    VariantParams,
)
from graphrl.tasks.puddle import Puddle, PuddleTaskParams, PuddleWorld, puddle_cost_rate


@dataclass(frozen=True)
class Task:
    """A prior for the agent plus the hidden world; only the oracle sees both."""

    name: str
    prior: Prior
    max_episode_time: float
    make_world: Callable[[np.random.Generator], HiddenEnvironment]
    cost_rate: Callable[[np.ndarray], np.ndarray]  # hidden: for the oracle only
    blocked: Callable[[np.ndarray], np.ndarray] | None = None  # hidden: for the oracle only
    # signed distance to the nearest obstacle (negative inside); hidden: for the oracle only
    clearance: Callable[[np.ndarray], np.ndarray] | None = None
    # the oracle's grids (points on the longest side), from the task's `oracle_grids`
    oracle_resolutions: tuple[int, ...] = ()
    # the oracle's grid spacings in a box around the optimised path, and the box's padding
    oracle_corridor: tuple[float, ...] = ()
    oracle_corridor_pad: float = 0.2
    # an upper bound of cost_rate over the box (None: unknown); hidden: with the optimal
    # return it bounds how fast any path can reach the goal (graphrl/app/reachable.py)
    max_cost_rate: float | None = None

    def environment(self, rng: np.random.Generator) -> EnvironmentInterface:
        return EnvironmentInterface(self.make_world(rng))


def _optimistic(distance: Callable[[np.ndarray], np.ndarray], v_max: float,
                known_goal: bool) -> Callable[[np.ndarray], np.ndarray]:
    """V̂(x) = -distance to the goal / v_max, or V̂ ≡ 0 when the goal is unknown."""
    def optimistic_value(x: np.ndarray) -> np.ndarray:
        if not known_goal:
            return np.zeros(np.shape(x)[:-1])
        return -distance(x) / v_max
    return optimistic_value


def _start_outside_goal(start: np.ndarray, goal) -> None:
    if bool(goal.contains(start)):
        raise ConfigError("task.start", f"={start.tolist()} is already inside the goal region")


def build_puddle(p: PuddleTaskParams, controller: ControllerParams, variant: VariantParams,
                 name: str) -> Task:
    lo, hi = np.zeros(2), np.ones(2)
    start = np.asarray(p.start, dtype=float)
    if not np.all((start >= lo) & (start <= hi)):
        raise ConfigError("task.start", f"={start.tolist()} is outside the state box [0, 1]^2")
    try:
        goal = p.goal.region(2)
    except ConfigError as err:
        raise err.within("task.goal") from None
    _start_outside_goal(start, goal)
    puddles = tuple(Puddle(a=np.asarray(q.a, float), b=np.asarray(q.b, float),
                           radius=q.radius) for q in p.puddles)
    prior = Prior(lo=lo, hi=hi, start=start, goal=goal, v_max=p.v_max,
                  controller=controller.controller(p.v_max),
                  optimistic_value=_optimistic(goal.distance, p.v_max, variant.known_goal),
                  goal_known=variant.known_goal)

    def make_world(rng: np.random.Generator) -> PuddleWorld:
        return PuddleWorld(start=start, rng=rng, velocity_noise=variant.velocity_noise, lo=lo,
                           hi=hi, puddles=puddles, penalty=p.penalty, combine=p.combine)

    # the depth of a puddle is at most its radius (on its segment)
    radii = [q.radius for q in puddles] or [0.0]
    deepest = max(radii) if p.combine == "max" else sum(radii)
    return Task(name=name, prior=prior, max_episode_time=p.max_episode_time,
                make_world=make_world,
                cost_rate=lambda pts: puddle_cost_rate(pts, puddles, p.penalty, p.combine),
                oracle_resolutions=tuple(p.oracle_grids),
                max_cost_rate=1.0 + p.penalty * deepest)


def build_arm(p: ArmTaskParams, controller: ControllerParams, variant: VariantParams,
              name: str) -> Task:
    body = ArmBody(tuple(p.link_lengths), tuple(p.link_masses), p.body_mass)
    lo, hi = np.asarray(p.joint_lo, float), np.asarray(p.joint_hi, float)
    neutral, support = np.asarray(p.neutral, float), np.asarray(p.support, float)
    obstacles = Rectangles(np.array([r.lo for r in p.obstacles], float).reshape(-1, 2),
                           np.array([r.hi for r in p.obstacles], float).reshape(-1, 2))
    start = np.asarray(p.start, dtype=float)
    if not np.all((start >= lo) & (start <= hi)):
        raise ConfigError("task.start", f"={start.tolist()} is outside the joint limits "
                                        f"[{lo.tolist()}, {hi.tolist()}]")
    if bool(collides(start, body, obstacles.lo, obstacles.hi)):
        raise ConfigError("task.start", f"={start.tolist()} puts the arm inside an obstacle")
    goal = TipDisk(np.asarray(p.goal.center, float), p.goal.radius, body, lo, hi)
    _start_outside_goal(start, goal)
    try:
        goal.distance(start)  # builds the inverse-kinematics sample once
    except ValueError as err:
        raise ConfigError("task.goal", str(err)) from None
    if not goal.reachable_without_collision(obstacles.lo, obstacles.hi):
        raise ConfigError("task.goal", f"center={p.goal.center}, radius={p.goal.radius}: "
                                       "every arm configuration with the tip in the goal "
                                       "disk meets an obstacle")
    prior = Prior(lo=lo, hi=hi, start=start, goal=goal, v_max=p.v_max,
                  controller=controller.controller(p.v_max),
                  optimistic_value=_optimistic(goal.distance, p.v_max, variant.known_goal),
                  goal_known=variant.known_goal)

    def make_world(rng: np.random.Generator) -> ArmWorld:
        return ArmWorld(start=start, rng=rng, velocity_noise=variant.velocity_noise, lo=lo,
                        hi=hi, body=body, obstacles=obstacles, neutral=neutral,
                        support=support, weight=p.stability_weight)

    return Task(name=name, prior=prior, max_episode_time=p.max_episode_time,
                make_world=make_world,
                cost_rate=lambda q: stability_cost_rate(q, body, neutral, support,
                                                        p.stability_weight),
                blocked=lambda q: collides(q, body, obstacles.lo, obstacles.hi),
                clearance=((lambda q: clearance(q, body, obstacles.lo, obstacles.hi))
                           if len(obstacles.lo) else None),
                oracle_resolutions=tuple(p.oracle_grids),
                oracle_corridor=tuple(float(h) for h in p.oracle_corridor),
                oracle_corridor_pad=float(p.oracle_corridor_pad))


@dataclass(frozen=True)
class TaskKind:
    params: type
    build: Callable[[Any, ControllerParams, VariantParams, str], Task]


# task kind -> its parameter type (also its config schema) and its builder
TASKS: dict[str, TaskKind] = {
    "puddle": TaskKind(PuddleTaskParams, build_puddle),
    "arm3": TaskKind(ArmTaskParams, build_arm),
}


def build_task(params: Any, controller: ControllerParams, variant: VariantParams,
               name: str) -> Task:
    for kind in TASKS.values():
        if isinstance(params, kind.params):
            return kind.build(params, controller, variant, name)
    if callable(getattr(params, "build", None)):  # a task class (graphrl/tasks/api.py)
        return params.build(controller, variant, name)
    raise TypeError(f"not a task's parameters: {type(params).__name__}")
