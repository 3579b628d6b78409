"""The end of a run as a picture (`graphrl plot RUN`): the final graph, its nodes coloured
by value, and the greedy path over the world, in the style of Fig. 2; for the arm, its
motion along the greedy path over the obstacles (Fig. 4). Agents without a graph (PS, TD)
get the greedy path alone.

Presentation only: the world (puddles, obstacles) is rebuilt from the run's config to be
drawn; the agent never sees it.
"""

from __future__ import annotations

from pathlib import Path

from matplotlib import rc_context
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.patches import Patch

from graphrl.analysis.graph_plots import (
    EDGE,
    GOAL,
    PATH,
    draw_graph,
    draw_puddles,
    start_goal_frame,
)
from graphrl.analysis.plots import STYLE, save_png_pdf
from graphrl.files import read_json, read_parquet


def has_graph(run_dir: Path) -> bool:
    return all((Path(run_dir) / f"{t}.parquet").exists() for t in ("graph_nodes", "graph_edges"))


def _caption(run_dir: Path) -> str:
    meta = read_json(Path(run_dir) / "run.json")
    ret = meta.get("final_return")
    gap = meta.get("gap_percent")
    parts = [f"{meta.get('task', '?')}/{meta.get('agent', '?')} seed {meta.get('seed', '?')}"]
    if ret is not None:
        parts.append(f"return {ret:.3f}" + (f" (gap {gap:.1f} %)" if gap is not None else ""))
    if meta.get("reached_goal") is False:  # its return is no distance to the optimum
        parts.append("goal not reached")
    return ", ".join(parts)


def plane_figure(task, run_dir: Path, title: str | None = None) -> Figure:
    """A 2-D task: puddles by depth, the final graph (if the agent has one), the greedy
    path, start and goal."""
    run_dir = Path(run_dir)
    fig = Figure(figsize=(3.6, 3.3), layout="constrained")
    ax = fig.subplots()
    draw_puddles(ax, task)
    handles = [Patch(color="#6baed6", label="puddles (darker: deeper; hidden)")]
    subtitle = ""
    if has_graph(run_dir):
        nodes = read_parquet(run_dir / "graph_nodes.parquet").to_pandas()
        edges = read_parquet(run_dir / "graph_edges.parquet").to_pandas()
        sc = draw_graph(ax, nodes, edges)
        fig.colorbar(sc, ax=ax, shrink=0.8, pad=0.01, label="node value (learned)")
        handles += [Line2D([], [], color=EDGE, linewidth=0.6, alpha=0.45,
                           label="traversed edges")]
        subtitle = f", {len(nodes)} nodes"
    path = read_parquet(run_dir / "best_path.parquet").to_pandas()
    ax.plot(path.x0, path.x1, color=PATH, linewidth=1.4, zorder=4)
    start_goal_frame(ax, task)
    handles += [Line2D([], [], color=PATH, linewidth=1.4, label="greedy path"),
                Line2D([], [], color=GOAL, marker="o", linestyle="none", markersize=3,
                       label="start"),
                Line2D([], [], color=GOAL, linewidth=1.0, label="goal boundary")]
    fig.legend(handles=handles, loc="outside lower center", ncol=2, frameon=False,
               fontsize=6)
    ax.set_title(f"{_caption(run_dir)}{subtitle}")
    if title:
        fig.suptitle(title, fontsize=8)
    return fig


def final_figure(task, run_dir: Path, title: str | None = None) -> Figure:
    if task.prior.dim == 3:  # the arm: its motion in the workspace, not its joint space
        from graphrl.analysis.arm_plots import arm_figure

        return arm_figure(task, run_dir, title or _caption(run_dir), nodes=True)
    return plane_figure(task, run_dir, title)


def write_final_figure(task, run_dir: Path, out: Path, name: str,
                       title: str | None = None) -> list[Path]:
    """OUT/NAME.png and .pdf: the run's final graph and greedy path."""
    with rc_context(STYLE):
        return save_png_pdf(final_figure(task, run_dir, title), out, name)
