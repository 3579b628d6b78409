"""Layouts and schedules that make no sense, caught before a run by rule: refused
(`ConfigError`) where no run could mean anything, warned about where a run is possible but
likely not what was meant.

This is the app's check of a user's config; it reads the hidden world (the puddles, the
cost rate) as the oracle does. The agent never sees any of it.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from graphrl.params import ConfigError
from graphrl.tasks.puddle import segment_distance
from graphrl.tasks.registry import Task

# The largest cost rate a return can carry and still show its time part. An episode's
# return is a float64 sum over its integration steps (some 1e4 in a 20 s episode); each
# addition rounds by up to 2^-52 of the sum, so a cost rate R leaves an error of about
# 1e4 · R · T · 2.2e-16 against a time part of order 1 s: 1e6 per second keeps it below
# 1e-4 s, under the 4 decimals every table shows.
MAX_COST_RATE = 1e6
# the key that sets each task kind's cost-rate scale, for the message
_COST_KEYS = {"puddle": "task.penalty", "arm3": "task.stability_weight"}
# grid points per side the box is sampled on for the cost rate and the goal's extent
_SAMPLES = {1: 2001, 2: 201, 3: 31}
# the exploration schedules that shrink in the paper: coarse, long steps and a high
# rejection threshold first, finer ones later (Secs. 4.1, 4.2)
SHRINKING = ("theta_exp_min", "n_candidates", "t_min", "t_max")


def _box_samples(task: Task) -> np.ndarray:
    p = task.prior
    n = _SAMPLES.get(p.dim, 11)
    axes = [np.linspace(lo, hi, n) for lo, hi in zip(p.lo, p.hi, strict=True)]
    return np.stack(np.meshgrid(*axes, indexing="ij"), axis=-1).reshape(-1, p.dim)


def check_layout(task: Task, params: Any) -> list[str]:
    """Refuse what cannot make sense (ConfigError); return the warnings for what may not be
    what was meant. `params`: the task's parameters (e.g. PuddleTaskParams)."""
    warnings: list[str] = []
    pts = _box_samples(task)
    kind = str(getattr(params, "kind", ""))
    if task.cost_rate is not None:
        worst = float(np.max(task.cost_rate(pts)))
        if not np.isfinite(worst) or worst > MAX_COST_RATE:
            key = _COST_KEYS.get(kind)
            value = getattr(params, key.rpartition(".")[2], None) if key else None
            shown = f"={value:g} makes" if value is not None else " (its cost rate): makes"
            raise ConfigError(key or "task", f"{shown} the cost rate reach {worst:.3g} per "
                                             "second, beyond what a return can show beside "
                                             "its time part (about 1 s, at 4 decimals); "
                                             f"allowed: a cost rate up to {MAX_COST_RATE:g} "
                                             "per second")
    if hasattr(params, "puddles"):
        warnings += _puddle_layout(task, params, pts)
    return warnings


def _puddle_layout(task: Task, params: Any, pts: np.ndarray) -> list[str]:
    p = task.prior
    in_goal = pts[np.asarray(p.goal.contains(pts), bool)]
    warnings = []
    for k, q in enumerate(params.puddles):
        a, b = np.asarray(q.a, float), np.asarray(q.b, float)
        start_in = float(segment_distance(p.start[None], a, b)[0]) < q.radius
        goal_in = len(in_goal) > 0 and bool(np.all(segment_distance(in_goal, a, b) < q.radius))
        where = f"task.puddles.{k} (a={q.a}, b={q.b}, radius={q.radius:g})"
        if start_in and goal_in:
            raise ConfigError(f"{where} covers both the start and the goal: every path "
                              "runs inside it; allowed: puddles that leave the start or the "
                              "goal dry")
        if start_in:
            warnings.append(f"warning: task.start={p.start.tolist()} lies inside {where}: "
                            "every episode begins in the puddle")
        if goal_in:
            warnings.append(f"warning: the goal lies inside {where}: every path ends in the "
                            "puddle")
    return warnings


def check_schedules(agent: Any) -> None:
    """A graph agent's schedules that grow where the paper's shrink: one line, refused."""
    schedules = getattr(agent, "schedule", None)
    for name in SHRINKING:
        s = getattr(schedules, name, None)
        if s is not None and s.end > s.start:
            raise ConfigError(f"agent.schedule.{name}.start",
                              f"={s.start:g} is below its end ({s.end:g}): the schedule "
                              "would grow over the episodes where the paper's shrinks "
                              f"(coarse to fine); allowed: start >= {s.end:g}")
