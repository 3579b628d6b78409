"""Figure 2: the adaptive state graph at chosen moments of training, over the puddles.

This is presentation: it rebuilds the task from the run's config to shade the puddles by
depth, which the agent itself never sees.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import rc_context
from matplotlib.collections import LineCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle

from graphrl.analysis.plots import STYLE, save_png_pdf
from graphrl.files import read_json, read_parquet
from graphrl.tasks.goals import Box, Disk, HalfPlane


def snapshot_dirs(run_dir: Path) -> list[tuple[str, Path]]:
    """(label, directory) of each snapshot in training order, then the final graph."""
    run_dir = Path(run_dir)
    snaps = []
    for d in sorted((run_dir / "snapshots").glob("*")):
        meta = read_json(d / "snapshot.json")
        snaps.append((meta["training_time"], d.name, d))
    snaps.sort()
    out = [(_label(name, t), d) for t, name, d in snaps]
    final = read_json(run_dir / "run.json")
    out.append((f"final (t = {final['training_time']:.0f} s)", run_dir))
    return out


def _label(name: str, t: float) -> str:
    return f"goal first reached (t = {t:.0f} s)" if name == "first_goal" else f"t = {t:.0f} s"


# Okabe & Ito's colour-blind-safe colours (graphrl.analysis.plots.PALETTE)
PATH, TARGETS, GOAL, EDGE = "#D55E00", "#E69F00", "#009E73", "0.2"


def _goal_patch(ax, goal) -> None:
    style = {"fill": False, "edgecolor": GOAL, "linewidth": 1.0}
    if isinstance(goal, Disk):
        ax.add_patch(Circle(goal.center, goal.radius, **style))
    elif isinstance(goal, Box):
        lo, hi = np.asarray(goal.lo), np.asarray(goal.hi)
        ax.add_patch(Rectangle(lo, *(hi - lo), **style))
    elif isinstance(goal, HalfPlane):
        xs = np.linspace(0, 1, 200)
        a = np.asarray(goal.a, float)
        if abs(a[1]) > 1e-12:
            ax.plot(xs, (goal.b - a[0] * xs) / a[1], color=GOAL, linewidth=1.0)


def start_goal_frame(ax, task) -> None:
    """The start, the goal's boundary, and the unit box as the panel's frame."""
    ax.plot(*task.prior.start, "o", color=GOAL, markersize=3)
    _goal_patch(ax, task.prior.goal)
    ax.set_xlim(0, 1)
    ax.set_ylim(0, 1)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])


def graph_figure(task, run_dir: Path, title: str | None = None) -> Figure:
    panels = snapshot_dirs(run_dir)
    fig = Figure(figsize=(2.4 * len(panels), 2.6), layout="constrained")
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    xs = np.linspace(0, 1, 300)
    gx, gy = np.meshgrid(xs, xs)
    depth = task.cost_rate(np.column_stack([gx.ravel(), gy.ravel()])).reshape(gx.shape) - 1.0
    for k, (ax, (label, d)) in enumerate(zip(axes, panels, strict=True)):
        image = ax.imshow(depth, origin="lower", extent=(0, 1, 0, 1), cmap="Blues",
                          vmin=0, vmax=max(depth.max(), 1e-9), interpolation="bilinear")
        nodes = read_parquet(d / "graph_nodes.parquet").to_pandas()
        edges = read_parquet(d / "graph_edges.parquet").to_pandas()
        pos = nodes[["x0", "x1"]].to_numpy()
        vis = edges[edges.visited]
        segs = np.stack([pos[vis.src.to_numpy()], pos[vis.dst.to_numpy()]], axis=1)
        # light and thin, so a dense graph does not hide the puddles under it
        ax.add_collection(LineCollection(segs, colors=EDGE, linewidths=0.3, alpha=0.45))
        ax.plot(pos[:, 0], pos[:, 1], ".", color="k", markersize=1.2)
        targets = d / "graph_targets.parquet"
        if targets.exists():
            t = read_parquet(targets).to_pandas()
            ax.plot(t.x0, t.x1, ".", color=TARGETS, markersize=0.8)
        path = read_parquet(d / "best_path.parquet").to_pandas()
        ax.plot(path.x0, path.x1, color=PATH, linewidth=1.2)
        start_goal_frame(ax, task)
        ax.set_title(f"({chr(97 + k)}) {label}\n{len(nodes)} nodes")
    # what every colour and marker is, in the figure itself
    from matplotlib.lines import Line2D

    handles = [Line2D([], [], color="k", marker=".", linestyle="none", markersize=3,
                      label="graph nodes"),
               Line2D([], [], color=EDGE, linewidth=0.6, alpha=0.45, label="traversed edges"),
               Line2D([], [], color=TARGETS, marker=".", linestyle="none", markersize=3,
                      label="exploration targets (queue Q)"),
               Line2D([], [], color=PATH, linewidth=1.2, label="greedy path"),
               Line2D([], [], color=GOAL, marker="o", linestyle="none", markersize=3,
                      label="start"),
               Line2D([], [], color=GOAL, linewidth=1.0, label="goal boundary")]
    fig.legend(handles=handles, loc="outside lower center", ncol=6, frameon=False,
               fontsize=6)
    fig.colorbar(image, ax=list(axes), shrink=0.8, pad=0.01,
                 label="cost rate − 1 (hidden: puddle depth × penalty)")
    if title:
        fig.suptitle(title, fontsize=8)
    return fig


def write_graph_figure(task, run_dir: Path, out: Path, name: str,
                       title: str | None = None) -> list[Path]:
    written = []
    with rc_context(STYLE):
        if task.prior.dim == 3:  # the arm: Fig. 4 instead of the graph over the plane
            from graphrl.analysis.arm_plots import arm_figure

            fig = arm_figure(task, run_dir, title)
        else:
            fig = graph_figure(task, run_dir, title)
        written += save_png_pdf(fig, out, name)
    return written
