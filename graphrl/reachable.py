"""Whether an episode can reach the goal at all: an episode time in which no path reaches
the goal is refused before any work is done, in one line. Such a run measures nothing: its
greedy policy never reaches the goal, and a return cut off by the episode time can even lie
above the optimum.

Two lower bounds of the time any path needs from the start to the goal:
- the straight line to the goal at the top speed v_max (the prior's distance to the goal,
  which never exceeds the true one: the arm's is joint-space distance, v_max bounding the
  Euclidean norm of the joint velocities), checked with the config;
- once the oracle is known: every path to the goal costs at least the optimal cost
  -optimal_return, and a cost rate of at most max_cost_rate spends it no faster, so the path
  takes at least -optimal_return / max_cost_rate (for tasks that bound their cost rate).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import Any

import numpy as np

from graphrl import oracle as oracle_lib
from graphrl.params import ConfigError
from graphrl.tasks.registry import Task

# Velocity noise can move the agent faster than it commands; the straight-line bound then
# allows for noise this many standard deviations above the commanded speed on every axis
NOISE_SIGMAS = 10.0
# the oracle's optimal return taken as up to this much better than it computed: a grid's
# error, far above the refinement check's 0.2 %, so only a certain shortfall is refused
ORACLE_MARGIN = 0.05


def straight_line_time(task: Task, velocity_noise: float = 0.0) -> float:
    """A lower bound of the time from the start to the goal: the distance to the goal set
    at the top speed (allowing for velocity noise)."""
    p = task.prior
    distance = float(np.asarray(p.goal.distance(p.start), dtype=float).reshape(-1)[0])
    speed = p.v_max * (1.0 + NOISE_SIGMAS * velocity_noise * math.sqrt(p.dim))
    return max(distance, 0.0) / speed


def cost_bound_time(task: Task, oracle: Mapping[str, Any]) -> float | None:
    """A lower bound of the time of every path to the goal from the optimal cost and the
    task's largest cost rate; None where the task gives no bound or the oracle failed its
    check (its optimum may be off by more than the margin)."""
    if task.max_cost_rate is None or not oracle_lib.verified(oracle):
        return None
    optimum = float(oracle.get("optimal_return", float("nan")))
    if not math.isfinite(optimum) or optimum >= 0.0:
        return None
    return -optimum * (1.0 - ORACLE_MARGIN) / task.max_cost_rate


def _refuse(task: Task, bound: float, why: str) -> None:
    # rounded up, so the allowed value printed is never itself refused
    shown = math.ceil(bound * 100.0) / 100.0
    if task.max_episode_time < bound:
        raise ConfigError("task.max_episode_time",
                          f"={task.max_episode_time:g} is below the optimal path's time "
                          f"(at least {shown:.2f} s: {why}): the goal cannot be reached; "
                          f"allowed: >= {shown:.2f}")


def check_episode_time(task: Task, velocity_noise: float = 0.0) -> None:
    """ConfigError if the episode time is shorter than the straight line at v_max."""
    noisy = f", with {NOISE_SIGMAS:g} σ of velocity noise" if velocity_noise > 0.0 else ""
    _refuse(task, straight_line_time(task, velocity_noise),
            f"the straight line from the start to the goal at v_max{noisy}")


def check_episode_time_oracle(task: Task, oracle: Mapping[str, Any]) -> None:
    """ConfigError if the episode time is shorter than any path to the goal can take, by
    the optimal cost and the task's largest cost rate."""
    bound = cost_bound_time(task, oracle)
    if bound is not None:
        _refuse(task, bound, f"the optimal cost {-float(oracle['optimal_return']):.4f} at a "
                f"cost rate of at most {task.max_cost_rate:g}")
