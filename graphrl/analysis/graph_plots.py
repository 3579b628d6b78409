"""Figure 2: the adaptive state graph at chosen moments of training, over the puddles.

This is presentation: it rebuilds the task from the run's config to shade the puddles by
depth, which the agent itself never sees.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
from matplotlib import rc_context
from matplotlib.collections import LineCollection
from matplotlib.colors import Normalize
from matplotlib.figure import Figure
from matplotlib.image import AxesImage
from matplotlib.patches import Circle, Rectangle

from graphrl.analysis.plots import STYLE, save_png_pdf
from graphrl.files import read_json, read_parquet
from graphrl.tasks.goals import Box, Disk, HalfPlane


@dataclass(frozen=True)
class Frame:
    """One moment of a run's graph: a snapshot directory, or the run's own (the end)."""

    label: str
    path: Path
    training_time: float
    picture: bool  # a picture snapshot (`snapshots.every`): only what is drawn was kept


def frames(run_dir: Path) -> list[Frame]:
    """Each snapshot in training order, then the final graph."""
    run_dir = Path(run_dir)
    snaps = []
    for d in sorted((run_dir / "snapshots").glob("*")):
        meta = read_json(d / "snapshot.json")
        snaps.append((meta["training_time"], d.name, d, bool(meta.get("picture", False))))
    snaps.sort()
    out = [Frame(_label(name, t), d, t, picture) for t, name, d, picture in snaps]
    final = read_json(run_dir / "run.json")
    t = float(final["training_time"])
    out.append(Frame(f"final (t = {t:.0f} s)", run_dir, t, False))
    return out


def snapshot_dirs(run_dir: Path) -> list[tuple[str, Path]]:
    """(label, directory) of each snapshot in training order, then the final graph."""
    return [(f.label, f.path) for f in frames(run_dir)]


def figure_frames(run_dir: Path) -> list[Frame]:
    """Fig. 2's panels: the snapshots asked for by time or at the first goal, and the end;
    of the picture snapshots only the earliest, when no time was asked for (the early
    graph, before or near the first goal), so that a run's many pictures are its
    animation (`graphrl animate`), not a row of panels."""
    every = frames(run_dir)
    full = [f for f in every[:-1] if not f.picture]
    pictures = [f for f in every[:-1] if f.picture]
    if pictures and not any(f.path.name != "first_goal" for f in full):
        full.append(pictures[0])
    return sorted(full, key=lambda f: f.training_time) + every[-1:]


def _label(name: str, t: float) -> str:
    return f"goal first reached (t = {t:.0f} s)" if name == "first_goal" else f"t = {t:.0f} s"


# Okabe & Ito's colour-blind-safe colours (graphrl.analysis.plots.PALETTE)
PATH, TARGETS, GOAL, EDGE = "#D55E00", "#E69F00", "#009E73", "0.2"
VALUES = "viridis"  # node values: perceptually uniform, and apart from the puddles' blues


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


def puddle_depth(task, n: int = 300) -> np.ndarray:
    """The hidden cost rate − 1 on an n × n grid of the unit box (rows: y)."""
    xs = np.linspace(0, 1, n)
    gx, gy = np.meshgrid(xs, xs)
    return task.cost_rate(np.column_stack([gx.ravel(), gy.ravel()])).reshape(gx.shape) - 1.0


def draw_puddles(ax, task, depth: np.ndarray | None = None) -> AxesImage:
    """The puddles shaded by depth (light blue: shallow, dark: deep)."""
    depth = puddle_depth(task) if depth is None else depth
    return ax.imshow(depth, origin="lower", extent=(0, 1, 0, 1), cmap="Blues", vmin=0,
                     vmax=max(depth.max(), 1e-9), interpolation="bilinear")


def value_norm(values: np.ndarray) -> Normalize:
    """A colour scale for node values: the graph's own range, its lowest 2 % clipped (the
    nodes not yet connected to the goal would otherwise take up the whole scale)."""
    values = np.asarray(values, float)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return Normalize(-1.0, 0.0)
    lo, hi = float(np.percentile(values, 2)), float(values.max())
    return Normalize(lo, hi if hi > lo else lo + 1e-9)


def draw_graph(ax, nodes, edges, norm: Normalize | None = None, node_size: float = 3.0):
    """The traversed edges (thin, light) and the nodes coloured by their value; the nodes'
    scatter (for a colour bar)."""
    pos = nodes[["x0", "x1"]].to_numpy()
    vis = edges[edges.visited]
    segs = np.stack([pos[vis.src.to_numpy()], pos[vis.dst.to_numpy()]], axis=1)
    ax.add_collection(LineCollection(segs.reshape(-1, 2, 2), colors=EDGE, linewidths=0.3,
                                     alpha=0.45))
    values = nodes["value"].to_numpy()
    norm = value_norm(values) if norm is None else norm
    return ax.scatter(pos[:, 0], pos[:, 1], c=values, cmap=VALUES, norm=norm, s=node_size,
                      linewidths=0, zorder=3)


def graph_figure(task, run_dir: Path, title: str | None = None) -> Figure:
    panels = [(f.label, f.path) for f in figure_frames(run_dir)]
    fig = Figure(figsize=(2.4 * len(panels), 2.6), layout="constrained")
    axes = fig.subplots(1, len(panels), squeeze=False)[0]
    depth = puddle_depth(task)
    for k, (ax, (label, d)) in enumerate(zip(axes, panels, strict=True)):
        image = draw_puddles(ax, task, depth)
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
