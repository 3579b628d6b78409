"""The graph's growth as an animation (`graphrl animate RUN`): one frame per snapshot of a
graph agent's run (snapshots/<name>/, `snapshots.every` keeps them by default), then the
final graph, drawn as in Fig. 2 (nodes coloured by value on one scale for every frame,
the traversed edges, the greedy path over the puddles); for the arm, the arm's motion along
each frame's greedy path over the obstacles.

Presentation only: the world is rebuilt from the run's config to be drawn.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib import animation, rc_context
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.cm import ScalarMappable
from matplotlib.colors import Normalize
from matplotlib.figure import Figure

from graphrl.analysis.graph_plots import (
    PATH,
    VALUES,
    Frame,
    draw_graph,
    draw_puddles,
    frames,
    puddle_depth,
    start_goal_frame,
    value_norm,
)
from graphrl.analysis.plots import STYLE
from graphrl.files import atomic_write, read_json, read_parquet

FORMATS = ("gif", "mp4")
# seconds the last frame (the final graph) stays before the animation loops
HOLD_SECONDS = 2.0


class AnimationError(Exception):
    """A run or format that cannot be animated: one line saying why and what to do."""


def check_format(fmt: str) -> None:
    """The writer for `fmt` is there (mp4 needs the ffmpeg program; GIF only Pillow)."""
    if fmt not in FORMATS:
        raise AnimationError(f"--format {fmt!r} is not one of: {', '.join(FORMATS)}")
    if fmt == "mp4" and not animation.writers.is_available("ffmpeg"):
        import matplotlib

        raise AnimationError(
            f"--format mp4 needs ffmpeg, which is not installed (no "
            f"{matplotlib.rcParams['animation.ffmpeg_path']!r} on PATH); install it, or "
            "use --format gif")


def growth_frames(run_dir: Path) -> list[Frame]:
    """The frames of a run: its snapshots, then its end; AnimationError if it has none."""
    run_dir = Path(run_dir)
    if not (run_dir / "snapshots").is_dir() or not any((run_dir / "snapshots").iterdir()):
        every = _snapshot_every(run_dir)
        why = (f"its snapshots.every is {every:g} s, longer than it trained" if every else
               "it was trained with snapshots.every=null")
        raise AnimationError(
            f"{run_dir} has no snapshots (snapshots/; {why}): train it again with "
            "snapshots.every=SECONDS below its training time, or snapshots.times=[...]")
    return frames(run_dir)


def _snapshot_every(run_dir: Path) -> float | None:
    """The run's `snapshots.every` as run.json records it (None: off, or not recorded)."""
    try:
        every = read_json(Path(run_dir) / "run.json")["config"]["snapshots"].get("every")
    except (KeyError, TypeError, AttributeError, OSError, ValueError):
        return None
    return float(every) if isinstance(every, (int, float)) else None


def _meta(frame: Frame) -> dict:
    if (frame.path / "snapshot.json").exists():
        return read_json(frame.path / "snapshot.json")
    meta = read_json(frame.path / "run.json")
    return {"return": meta.get("final_return"), "reached_goal": meta.get("reached_goal")}


def _caption(frame: Frame, n_nodes: int) -> str:
    meta = _meta(frame)
    ret = meta.get("return")
    goal = ("goal not reached" if not meta.get("reached_goal")
            else f"return {ret:.3f}" if ret is not None else "goal reached")
    return f"{frame.label}\n{n_nodes} nodes, {goal}"


class _Plane:
    """A 2-D task's frames: the puddles (drawn once), the graph and path of each frame."""

    def __init__(self, task, fig: Figure, norm: Normalize) -> None:
        self.task, self.norm = task, norm
        self.ax = fig.subplots()
        self.depth = puddle_depth(task, 200)
        fig.colorbar(ScalarMappable(norm, VALUES), ax=self.ax, shrink=0.8, pad=0.01,
                     label="node value (learned)")

    def draw(self, frame: Frame) -> None:
        ax = self.ax
        ax.cla()
        draw_puddles(ax, self.task, self.depth)
        nodes = read_parquet(frame.path / "graph_nodes.parquet").to_pandas()
        edges = read_parquet(frame.path / "graph_edges.parquet").to_pandas()
        draw_graph(ax, nodes, edges, self.norm, node_size=4.0)
        path = read_parquet(frame.path / "best_path.parquet").to_pandas()
        ax.plot(path.x0, path.x1, color=PATH, linewidth=1.4, zorder=4)
        start_goal_frame(ax, self.task)
        ax.set_title(_caption(frame, len(nodes)))


class _Arm:
    """The arm's frames: the obstacles and goal, the nodes' tips, the motion of each frame."""

    def __init__(self, task, fig: Figure, norm: Normalize) -> None:
        self.task, self.norm = task, norm
        self.world = task.make_world(np.random.default_rng(0))
        self.ax = fig.subplots()
        fig.colorbar(ScalarMappable(norm, VALUES), ax=self.ax, shrink=0.8, pad=0.01,
                     label="node value (learned)")

    def draw(self, frame: Frame) -> None:
        from graphrl.analysis.arm_plots import (
            draw_arm_motion,
            draw_arm_world,
            draw_node_tips,
            path_states,
            workspace_frame,
        )

        ax = self.ax
        ax.cla()
        draw_arm_world(ax, self.world, self.task.prior.goal)
        nodes = read_parquet(frame.path / "graph_nodes.parquet").to_pandas()
        draw_node_tips(ax, nodes, self.world.body, self.norm)
        states, times, _ = path_states(frame.path, self.task.prior.dim)
        draw_arm_motion(ax, states, times, self.world.body)
        workspace_frame(ax, self.world.body)
        ax.set_xticks([])
        ax.set_yticks([])
        ax.set_title(_caption(frame, len(nodes)))


def write_animation(task, run_dir: Path, path: Path, fps: float = 2.0, dpi: int = 100,
                    fmt: str = "gif") -> int:
    """The run's growth into `path` (atomically); the number of distinct frames."""
    check_format(fmt)
    shots = growth_frames(run_dir)
    final = read_parquet(Path(run_dir) / "graph_nodes.parquet").to_pandas()
    norm = value_norm(final["value"].to_numpy())
    # frames must keep one size: no tight bounding box (STYLE's), a fixed layout instead
    with rc_context({**STYLE, "savefig.bbox": "standard"}):
        fig = Figure(figsize=(4.2, 3.8), layout="constrained")
        FigureCanvasAgg(fig)
        scene = _Arm(task, fig, norm) if task.prior.dim == 3 else _Plane(task, fig, norm)
        writer = (animation.PillowWriter(fps=fps) if fmt == "gif"
                  else animation.FFMpegWriter(fps=fps))
        hold = max(1, round(HOLD_SECONDS * fps))

        def write(tmp: str) -> None:
            with writer.saving(fig, tmp, dpi):
                for k, frame in enumerate(shots):
                    scene.draw(frame)
                    for _ in range(hold if k == len(shots) - 1 else 1):
                        writer.grab_frame()

        atomic_write(Path(path), write, suffix=f".tmp.{fmt}")
    return len(shots)
