"""Build tasks from plain config mappings (the app layer converts Hydra configs to dicts)."""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from graphrl.tasks.arm import ArmBody, ArmWorld, Rectangles, TipDisk, collides, stability_cost_rate
from graphrl.tasks.base import (
    ConfigError,
    EnvironmentInterface,
    HiddenEnvironment,
    Prior,
    StraightLineController,
)
from graphrl.tasks.goals import Box, Disk, GoalRegion, HalfPlane
from graphrl.tasks.puddle import Puddle, PuddleWorld, puddle_cost_rate


@dataclass(frozen=True)
class Task:
    """A prior for the agent plus the hidden world; only the oracle sees both."""

    name: str
    prior: Prior
    max_episode_time: float
    make_world: Callable[[np.random.Generator], HiddenEnvironment]
    cost_rate: Callable[[np.ndarray], np.ndarray]  # hidden: for the oracle only
    blocked: Callable[[np.ndarray], np.ndarray] | None = None  # hidden: for the oracle only
    # the oracle's grids (points on the longest side), unless the config names its own
    oracle_resolutions: tuple[int, ...] = (501, 1001, 2001)

    def environment(self, rng: np.random.Generator) -> EnvironmentInterface:
        return EnvironmentInterface(self.make_world(rng))


def _vector(value: Any, name: str, dim: int) -> np.ndarray:
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ConfigError(f"{name}={value!r} is not a list of {dim} numbers") from None
    if arr.shape != (dim,) or not np.all(np.isfinite(arr)):
        raise ConfigError(f"{name}={np.atleast_1d(arr).tolist()} must be a list of {dim} "
                          "finite numbers")
    return arr


def _positive(value: Any, name: str, allow_zero: bool = False) -> float:
    v = float(value)
    if not np.isfinite(v) or v < 0 or (v == 0 and not allow_zero):
        bound = ">= 0" if allow_zero else "> 0"
        raise ConfigError(f"{name}={value} is out of range: must be {bound}")
    return v


def build_goal(spec: Mapping[str, Any], dim: int, name: str = "task.goal") -> GoalRegion:
    kind = spec.get("kind")
    if kind == "halfplane":
        a = _vector(spec.get("a"), f"{name}.a", dim)
        if not np.any(a):
            raise ConfigError(f"{name}.a={a.tolist()} must not be the zero vector")
        return HalfPlane(a=a, b=float(spec.get("b")))
    if kind == "box":
        lo = _vector(spec.get("lo"), f"{name}.lo", dim)
        hi = _vector(spec.get("hi"), f"{name}.hi", dim)
        if np.any(lo > hi):
            raise ConfigError(f"{name}: lo={lo.tolist()} must be <= hi={hi.tolist()} in every axis")
        return Box(lo=lo, hi=hi)
    if kind == "disk":
        return Disk(center=_vector(spec.get("center"), f"{name}.center", dim),
                    radius=_positive(spec.get("radius"), f"{name}.radius"))
    raise ConfigError(f"{name}.kind={kind!r} is not one of: halfplane, box, disk")


def build_controller(spec: Mapping[str, Any], v_max: float) -> StraightLineController:
    delta = _positive(spec.get("delta", 0.01), "controller.delta")
    interval = _positive(spec.get("interval", 0.05), "controller.interval")
    if delta >= v_max * interval:
        # otherwise the controller could stop a whole interval short of its target
        raise ConfigError(f"controller.delta={delta} must be < v_max * controller.interval "
                          f"= {v_max * interval}")
    factor = float(spec.get("timeout_factor", 1.5))
    if factor < 1.0:
        raise ConfigError(f"controller.timeout_factor={factor} is out of range: must be >= 1")
    return StraightLineController(
        v_max=v_max, delta=delta, feedback=bool(spec.get("feedback", False)), interval=interval,
        timeout_factor=factor,
        timeout_extra=_positive(spec.get("timeout_extra", 0.05), "controller.timeout_extra", True))


def _optimistic(distance: Callable[[np.ndarray], np.ndarray], v_max: float,
                known_goal: bool) -> Callable[[np.ndarray], np.ndarray]:
    """V̂(x) = -distance to the goal / v_max, or V̂ ≡ 0 when the goal is unknown."""
    def optimistic_value(x: np.ndarray) -> np.ndarray:
        if not known_goal:
            return np.zeros(np.shape(x)[:-1])
        return -distance(x) / v_max
    return optimistic_value


def build_puddle(spec: Mapping[str, Any], controller: Mapping[str, Any],
                 variant: Mapping[str, Any] | None = None) -> Task:
    variant = variant or {}
    lo, hi = np.zeros(2), np.ones(2)
    v_max = _positive(spec["v_max"], "task.v_max")
    start = _vector(spec["start"], "task.start", 2)
    if not np.all((start >= lo) & (start <= hi)):
        raise ConfigError(f"task.start={start.tolist()} is outside the state box [0, 1]^2")
    goal = build_goal(spec["goal"], 2)
    if bool(goal.contains(start)):
        raise ConfigError(f"task.start={start.tolist()} is already inside the goal region")
    combine = spec.get("combine", "max")
    if combine not in ("max", "sum"):
        raise ConfigError(f"task.combine={combine!r} is not one of: max, sum")
    penalty = _positive(spec["penalty"], "task.penalty", allow_zero=True)
    puddles = []
    for i, p in enumerate(spec.get("puddles") or []):
        puddles.append(Puddle(a=_vector(p["a"], f"task.puddles[{i}].a", 2),
                              b=_vector(p["b"], f"task.puddles[{i}].b", 2),
                              radius=_positive(p["radius"], f"task.puddles[{i}].radius")))
    puddles_t = tuple(puddles)
    noise = _positive(variant.get("velocity_noise", 0.0), "variant.velocity_noise", True)
    known_goal = bool(variant.get("known_goal", True))
    prior = Prior(lo=lo, hi=hi, start=start, goal=goal, v_max=v_max,
                  controller=build_controller(controller, v_max),
                  optimistic_value=_optimistic(goal.distance, v_max, known_goal),
                  goal_known=known_goal)

    def make_world(rng: np.random.Generator) -> PuddleWorld:
        return PuddleWorld(start=start, rng=rng, velocity_noise=noise, lo=lo, hi=hi,
                           puddles=puddles_t, penalty=penalty, combine=combine)

    return Task(
        name=str(spec.get("name", "puddle")), prior=prior,
        max_episode_time=_positive(spec["max_episode_time"], "task.max_episode_time"),
        make_world=make_world,
        cost_rate=lambda pts: puddle_cost_rate(pts, puddles_t, penalty, combine))


def build_arm(spec: Mapping[str, Any], controller: Mapping[str, Any],
              variant: Mapping[str, Any] | None = None) -> Task:
    variant = variant or {}
    lengths = _vector(spec["link_lengths"], "task.link_lengths", 3)
    masses = _vector(spec["link_masses"], "task.link_masses", 3)
    if np.any(lengths <= 0) or np.any(masses < 0):
        raise ConfigError(f"task.link_lengths={lengths.tolist()} must be > 0 and "
                          f"task.link_masses={masses.tolist()} >= 0")
    body = ArmBody(tuple(lengths), tuple(masses), _positive(spec["body_mass"], "task.body_mass"))
    lo = _vector(spec["joint_lo"], "task.joint_lo", 3)
    hi = _vector(spec["joint_hi"], "task.joint_hi", 3)
    if np.any(lo >= hi) or lo[0] < -np.pi - 1e-9 or hi[0] > np.pi + 1e-9:
        raise ConfigError(f"task.joint_lo={lo.tolist()} must be < task.joint_hi={hi.tolist()}, "
                          "with q1 within [-pi, pi] (no wrap-around)")
    neutral = _vector(spec["neutral"], "task.neutral", 2)
    support = _vector(spec["support"], "task.support", 2)
    if np.any(neutral <= 0) or np.any(support <= neutral):
        raise ConfigError(f"task.support={support.tolist()} must exceed "
                          f"task.neutral={neutral.tolist()} > 0 on both axes")
    weight = _positive(spec["stability_weight"], "task.stability_weight", allow_zero=True)
    v_max = _positive(spec["v_max"], "task.v_max")
    rects = [(_vector(r["lo"], f"task.obstacles[{i}].lo", 2),
              _vector(r["hi"], f"task.obstacles[{i}].hi", 2))
             for i, r in enumerate(spec.get("obstacles") or [])]
    for i, (a, b) in enumerate(rects):
        if np.any(a > b):
            raise ConfigError(f"task.obstacles[{i}]: lo={a.tolist()} must be <= hi={b.tolist()}")
    obstacles = Rectangles(np.array([a for a, _ in rects]).reshape(-1, 2),
                           np.array([b for _, b in rects]).reshape(-1, 2))
    start = _vector(spec["start"], "task.start", 3)
    if not np.all((start >= lo) & (start <= hi)):
        raise ConfigError(f"task.start={start.tolist()} is outside the joint limits "
                          f"[{lo.tolist()}, {hi.tolist()}]")
    if bool(collides(start, body, obstacles.lo, obstacles.hi)):
        raise ConfigError(f"task.start={start.tolist()} puts the arm inside an obstacle")
    g = spec["goal"]
    goal = TipDisk(_vector(g["center"], "task.goal.center", 2),
                   _positive(g["radius"], "task.goal.radius"), body, lo, hi)
    if bool(goal.contains(start)):
        raise ConfigError(f"task.start={start.tolist()} is already inside the goal region")
    try:
        goal.distance(start)  # builds the inverse-kinematics sample once
    except ValueError as err:
        raise ConfigError(f"task.goal: {err}") from None
    noise = _positive(variant.get("velocity_noise", 0.0), "variant.velocity_noise", True)
    prior = Prior(lo=lo, hi=hi, start=start, goal=goal, v_max=v_max,
                  controller=build_controller(controller, v_max),
                  optimistic_value=_optimistic(goal.distance, v_max,
                                               bool(variant.get("known_goal", True))),
                  goal_known=bool(variant.get("known_goal", True)))

    def make_world(rng: np.random.Generator) -> ArmWorld:
        return ArmWorld(start=start, rng=rng, velocity_noise=noise, lo=lo, hi=hi, body=body,
                        obstacles=obstacles, neutral=neutral, support=support, weight=weight)

    return Task(
        name=str(spec.get("name", "arm3")), prior=prior,
        max_episode_time=_positive(spec["max_episode_time"], "task.max_episode_time"),
        make_world=make_world,
        cost_rate=lambda q: stability_cost_rate(q, body, neutral, support, weight),
        blocked=lambda q: collides(q, body, obstacles.lo, obstacles.hi),
        # 3-D grids: README (arm3) gives the refinement these reach
        oracle_resolutions=(161, 241, 321))


BUILDERS = {"puddle": build_puddle, "arm3": build_arm}


def build_task(spec: Mapping[str, Any], controller: Mapping[str, Any],
               variant: Mapping[str, Any] | None = None) -> Task:
    # a task config is recognised by its keys (the puddle family has `puddles`, the arm has
    # `obstacles`), so a user's own layout file needs no extra marker
    kind = spec.get("kind") or ("puddle" if "puddles" in spec
                                else "arm3" if "obstacles" in spec else spec.get("name"))
    if kind not in BUILDERS:
        raise ConfigError(f"task.kind={kind!r} is not one of: {', '.join(BUILDERS)}")
    return BUILDERS[kind](spec, controller, variant)
