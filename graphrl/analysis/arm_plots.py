"""Figure 4: the learned arm motion among the obstacles, and its centre of mass.

Presentation only: it rebuilds the hidden world from the run's config to draw the
obstacles and the stability zones, which the agent itself never sees.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle

from graphrl.tasks.arm import centre_of_mass, joint_positions

# Okabe & Ito's colour-blind-safe colours (graphrl.analysis.plots.PALETTE)
START, END, TIP, GOAL = "#0072B2", "#D55E00", "#E69F00", "#009E73"


def path_states(run_dir: Path, dim: int) -> tuple[np.ndarray, np.ndarray, float]:
    """States, times and return of the run's best (greedy) path.

    The table's `time` is already the time since the start (`Rollout.table`)."""
    path = pq.read_table(Path(run_dir) / "best_path.parquet").to_pandas()
    states = path[[f"x{k}" for k in range(dim)]].to_numpy()
    return states, path["time"].to_numpy(), float(path["reward"].sum())


def along(states: np.ndarray, times: np.ndarray, every: float) -> np.ndarray:
    """Configurations every `every` seconds (linear in joint space between waypoints)."""
    grid = np.arange(0.0, times[-1], every)
    grid = np.append(grid, times[-1])
    return np.column_stack([np.interp(grid, times, states[:, k]) for k in range(states.shape[1])])


def draw_arm_world(ax, world, goal) -> None:
    """The obstacles and the goal disk (of the tip) in the workspace."""
    for k, (lo, hi) in enumerate(zip(world.obstacles.lo, world.obstacles.hi, strict=True)):
        ax.add_patch(Rectangle(lo, *(hi - lo), color="0.55",
                               label="obstacles" if k == 0 else None))
    ax.add_patch(Circle(goal.center, goal.radius, color=GOAL, alpha=0.5, linewidth=0,
                        label="goal disk (tip)"))


def draw_arm_motion(ax, states: np.ndarray, times: np.ndarray, body,
                    every: float = 0.1) -> None:
    """The arm every `every` seconds along a path (grey, darker later), its start and end
    poses, the tip's path and the base."""
    poses = along(states, times, every) if len(states) > 1 else states
    shades = np.linspace(0.25, 0.9, len(poses))
    for k, (q, shade) in enumerate(zip(poses, shades, strict=True)):
        p = joint_positions(q, body)
        ax.plot(p[:, 0], p[:, 1], "-", color=(0.35, 0.35, 0.35, shade), linewidth=0.8,
                label=f"arm every {every:g} s" if k == 0 else None)
    p = joint_positions(states[0], body)
    ax.plot(p[:, 0], p[:, 1], "-o", color=START, linewidth=2.0, markersize=2.5,
            label="start")
    p = joint_positions(states[-1], body)
    ax.plot(p[:, 0], p[:, 1], "-o", color=END, linewidth=2.0, markersize=2.5,
            label="end")
    fine = along(states, times, 0.01) if len(states) > 1 else states
    tip = joint_positions(fine, body)[:, -1]
    ax.plot(tip[:, 0], tip[:, 1], color=TIP, linewidth=0.8, label="tip path")
    ax.plot(0, 0, "ks", markersize=5, label="base (shoulder)")


def draw_node_tips(ax, nodes, body, norm=None):
    """Where each graph node puts the tip, coloured by the node's value (behind the arm);
    the scatter, for a colour bar."""
    from graphrl.analysis.graph_plots import VALUES, value_norm

    q = nodes[[c for c in nodes.columns if c[:1] == "x"]].to_numpy()
    tips = joint_positions(q, body)[:, -1]
    values = nodes["value"].to_numpy()
    return ax.scatter(tips[:, 0], tips[:, 1], c=values, cmap=VALUES, s=2, linewidths=0,
                      norm=value_norm(values) if norm is None else norm, zorder=1,
                      label="graph nodes (tip)")


def workspace_frame(ax, body) -> None:
    reach = body.reach
    ax.set_xlim(-reach, reach)
    ax.set_ylim(-0.6, reach)
    ax.set_aspect("equal")


def arm_figure(task, run_dir: Path, title: str | None = None, every: float = 0.1,
               nodes: bool = False) -> Figure:
    """Fig. 4: the greedy motion over the obstacles, and its centre of mass; with `nodes`
    also the graph's nodes (their tips, coloured by value) behind the arm."""
    world = task.make_world(np.random.default_rng(0))
    states, times, ret = path_states(run_dir, task.prior.dim)
    fig = Figure(figsize=(7.0, 3.2), layout="constrained")
    ax, ax_com = fig.subplots(1, 2, gridspec_kw={"width_ratios": [1.25, 1]})
    draw_arm_world(ax, world, task.prior.goal)
    table = Path(run_dir) / "graph_nodes.parquet"
    if nodes and table.exists():
        sc = draw_node_tips(ax, pq.read_table(table).to_pandas(), world.body)
        fig.colorbar(sc, ax=ax, shrink=0.8, pad=0.01, label="node value (learned)")
    draw_arm_motion(ax, states, times, world.body, every)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    workspace_frame(ax, world.body)
    ax.legend(loc="lower left", fontsize=6, frameon=False, ncol=2)
    ax.set_title(f"learned motion: {times[-1]:.2f} s, return {ret:.3f}")

    com = centre_of_mass(along(states, times, 0.01), world.body)
    for half, colour, label in ((world.support, "k", "support polygon"),
                                (world.neutral, GOAL, "neutral zone")):
        ax_com.add_patch(Rectangle(-half, *(2 * half), fill=False, edgecolor=colour,
                                   label=label))
    ax_com.plot(com[:, 0], com[:, 1], color=END, linewidth=1.0, label="centre of mass")
    lim = 1.15 * world.support
    ax_com.set_xlim(-lim[0], lim[0])
    ax_com.set_ylim(-lim[1], lim[1])
    ax_com.set_aspect("equal")
    ax_com.legend(loc="upper center", bbox_to_anchor=(0.5, -0.3), ncol=3, fontsize=6,
                  frameon=False)
    ax_com.set_xlabel("x (m)")
    ax_com.set_ylabel("y (m)")
    ax_com.set_title("centre of mass")
    if title:
        fig.suptitle(title, fontsize=8)
    return fig



def in_shadow(tips: np.ndarray, lo: np.ndarray, hi: np.ndarray, depth: float) -> np.ndarray:
    """Whether each tip lies under an obstacle (within its x-range, at most `depth` below
    its lower face): where the straight way up to a goal above it is barred."""
    x, y = tips[:, None, 0], tips[:, None, 1]
    under = (x >= lo[None, :, 0]) & (x <= hi[None, :, 0]) & (y < lo[None, :, 1]) \
        & (y >= lo[None, :, 1] - depth)
    return np.any(under, axis=1)


def exploration_figure(task, run_dirs: list[Path], labels: list[str],
                       depth: float = 0.2) -> Figure:
    """Where the arm's exploration went: each node's tip (colour: when it was added), the
    obstacles and the goal, one panel per run; the title gives the share of nodes whose
    tip is in an obstacle's shadow (up to `depth` below it)."""
    world = task.make_world(np.random.default_rng(0))
    lo, hi = np.asarray(world.obstacles.lo), np.asarray(world.obstacles.hi)
    fig = Figure(figsize=(3.4 * len(run_dirs) + 0.8, 3.0), layout="constrained")
    axes = np.atleast_1d(fig.subplots(1, len(run_dirs)))
    for ax, run_dir, label in zip(axes, run_dirs, labels, strict=True):
        nodes = pq.read_table(Path(run_dir) / "graph_nodes.parquet").to_pandas()
        q = nodes[[f"x{k}" for k in range(task.prior.dim)]].to_numpy()
        tips = joint_positions(q, world.body)[:, -1]
        for k, (a, b) in enumerate(zip(lo, hi, strict=True)):
            ax.add_patch(Rectangle(a, *(b - a), color="0.55",
                                   label="obstacles" if k == 0 else None))
        goal = task.prior.goal
        ax.add_patch(Circle(goal.center, goal.radius, color=GOAL, alpha=0.5, linewidth=0,
                            label="goal disk (tip)"))
        sc = ax.scatter(tips[:, 0], tips[:, 1], c=np.arange(len(tips)), s=2, cmap="viridis",
                        linewidths=0)
        shadow = float(np.mean(in_shadow(tips, lo, hi, depth)))
        reached = bool(np.any(nodes["in_goal"]))
        ax.set_title(f"{label}: {len(tips)} nodes, {100 * shadow:.0f} % under an obstacle\n"
                     f"goal {'reached' if reached else 'never reached'}", fontsize=8)
        ax.set_xlim(-0.8, 0.6)
        ax.set_ylim(-0.1, 1.1)
        ax.set_aspect("equal")
        ax.set_xlabel("tip x (m)")
        ax.set_ylabel("tip y (m)")
    fig.colorbar(sc, ax=list(axes), label="node index (order added)", shrink=0.8)
    axes[0].legend(loc="lower left", fontsize=6, frameon=False)
    return fig
