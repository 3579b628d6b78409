"""Where the last percent goes: a run's gap to the optimum, split in two.

The graph agent's policy follows a polyline through its nodes. Its return can fall short of
the optimum for two reasons:

* **placement**: the route is right, but the nodes do not sit where the best path through
  that route would run (a denser or better placed node set in the same corridor removes it);
* **route**: the path goes the wrong way (another homotopy class, e.g. around a puddle on
  the other side), which no local improvement of the nodes can fix.

The split: the run's final path (its greedy rollout) is refined as a polyline in continuous
space by the oracle's local path optimisation (waypoint moves that only ever lower the cost,
so the path keeps its route), and replayed in the hidden world. What that removes is
placement; what is left to the optimum is route. Analysis only: it reads the hidden world,
as the oracle does; no agent sees it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graphrl.analysis.results import gap_percent_of
from graphrl.oracle import COLLISION_RESOLUTION, refine_polyline, replay_polyline
from graphrl.tasks.registry import Task


@dataclass(frozen=True)
class GapSplit:
    agent_return: float     # the run's final evaluation return
    corridor_return: float  # its path, optimised within its route, replayed (-inf: failed)
    optimal_return: float   # the oracle's

    @property
    def gap_percent(self) -> float:
        return float(gap_percent_of(self.agent_return, self.optimal_return))

    @property
    def placement_percent(self) -> float:
        """What better placed nodes along the same route would remove."""
        return float(gap_percent_of(self.agent_return, self.optimal_return)
                     - gap_percent_of(self.corridor_return, self.optimal_return))

    @property
    def route_percent(self) -> float:
        """What is left with the best path along the run's route: the route's own cost."""
        return float(gap_percent_of(self.corridor_return, self.optimal_return))


def corridor_optimum(task: Task, path: np.ndarray, seed: int = 0) -> tuple[np.ndarray, float]:
    """The best polyline near `path` (same route), and its replayed return in the hidden
    world. A fixed seed: the split is a function of the run, not of a new draw."""
    rng = np.random.default_rng(seed)
    w = refine_polyline(task, np.asarray(path, dtype=float), rng,
                        resolution=COLLISION_RESOLUTION if task.blocked is not None else 0.002)
    return w, replay_polyline(task, w, rng)


def split_gap(task: Task, path: np.ndarray, agent_return: float,
              optimal_return: float) -> tuple[GapSplit, np.ndarray]:
    corridor, corridor_return = corridor_optimum(task, path)
    return GapSplit(agent_return, corridor_return, optimal_return), corridor
