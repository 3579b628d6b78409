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
import pyarrow as pa

from graphrl.analysis.results import gap_percent_of
from graphrl.oracle import COLLISION_RESOLUTION, refine_polyline, replay_polyline
from graphrl.tasks.registry import Task

# the table `graphrl gaps` writes (explicit: pandas 3 would infer its own string type)
GAP_SCHEMA = pa.schema([("run_dir", pa.string()), ("task", pa.string()), ("agent", pa.string()),
                        ("seed", pa.int64()), ("final_return", pa.float64()),
                        ("corridor_return", pa.float64()), ("optimal_return", pa.float64()),
                        ("gap_percent", pa.float64()), ("placement_percent", pa.float64()),
                        ("route_percent", pa.float64())])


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


def gap_split_figure(panels: list[tuple[str, object, np.ndarray, np.ndarray, GapSplit]]):
    """One panel per run: the hidden cost map, the run's greedy path, and that path
    optimised within its route (what better placed nodes would give)."""
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from graphrl.analysis.graph_plots import GOAL, PATH, start_goal_frame

    corridor_colour = "#0072B2"
    fig = Figure(figsize=(2.8 * len(panels), 3.0), layout="constrained")
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    xs = np.linspace(0, 1, 300)
    gx, gy = np.meshgrid(xs, xs)
    for ax, (label, task, path, corridor, split) in zip(axes, panels, strict=True):
        depth = task.cost_rate(np.column_stack([gx.ravel(), gy.ravel()])).reshape(gx.shape)
        ax.imshow(depth - 1.0, origin="lower", extent=(0, 1, 0, 1), cmap="Blues", vmin=0,
                  interpolation="bilinear")
        ax.plot(path[:, 0], path[:, 1], color=PATH, linewidth=1.2)
        ax.plot(corridor[:, 0], corridor[:, 1], color=corridor_colour, linewidth=1.0,
                linestyle="--")
        start_goal_frame(ax, task)
        ax.set_title(f"{label}\ngap {split.gap_percent:.2f} %: placement "
                     f"{split.placement_percent:.2f}, route {split.route_percent:.2f}",
                     fontsize=7)
    handles = [Line2D([], [], color=PATH, linewidth=1.2, label="the run's greedy path"),
               Line2D([], [], color=corridor_colour, linestyle="--", linewidth=1.0,
                      label="the same route, optimised (replayed in the world)"),
               Line2D([], [], color=GOAL, marker="o", linestyle="none", markersize=3,
                      label="start"),
               Line2D([], [], color=GOAL, linewidth=1.0, label="goal boundary")]
    fig.legend(handles=handles, loc="outside lower center", ncol=2, frameon=False,
               fontsize=6)
    return fig
