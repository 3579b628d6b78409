"""A planned path as a greedy policy (no ompl needed: `graphrl evaluate` of a planner run)."""

from __future__ import annotations

import numpy as np
import pyarrow as pa

from graphrl.tasks.base import Prior

# the table of a planner run that holds every budget's waypoints
PATH_TABLE = "known_map_path"


class WaypointPolicy:
    """Follows a planned path waypoint by waypoint with the task's local controller: the
    greedy-policy interface of `graphrl.training.rollout`, so the path is evaluated exactly
    as every agent's greedy policy is. With no path it waits (as an agent with no path)."""

    def __init__(self, waypoints: np.ndarray, delta: float) -> None:
        self.w = np.asarray(waypoints, dtype=float)
        self.delta = delta
        self.i = 1

    def reset(self) -> None:
        self.i = 1

    def act(self, state: np.ndarray) -> np.ndarray | None:
        while self.i < len(self.w) and np.linalg.norm(self.w[self.i] - state) <= self.delta:
            self.i += 1
        if self.i >= len(self.w):
            return None
        return self.w[self.i]


def waypoints_from_table(table: pa.Table, budget: int | None = None) -> np.ndarray:
    """The waypoints of one budget (the last by default) of a `known_map_path` table."""
    t = table.to_pydict()
    dims = sorted((k for k in t if k.startswith("x") and k[1:].isdigit()),
                  key=lambda k: int(k[1:]))
    if not t["budget"]:
        return np.zeros((0, len(dims)))
    b = max(t["budget"]) if budget is None else budget
    keep = [i for i, v in enumerate(t["budget"]) if v == b]
    return np.array([[t[k][i] for k in dims] for i in keep], dtype=float).reshape(-1, len(dims))


def policy_from_tables(tables: dict[str, pa.Table], prior: Prior) -> WaypointPolicy:
    """The last budget's path of a finished planner run, as `graphrl evaluate` replays it."""
    return WaypointPolicy(waypoints_from_table(tables[PATH_TABLE]), prior.controller.delta)
