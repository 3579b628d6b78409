"""Pictures of a Gymnasium environment's world (graphrl.gym, `render_mode`): the puddles
shaded by depth, or the arm's obstacles; the goal; the trajectory so far and the agent (for
the arm: its links).

Presentation only: drawing reads the hidden task (where the puddles and obstacles are);
the environment still steps the world through `EnvironmentInterface` alone.
"""

from __future__ import annotations

import os
import sys

import numpy as np

from graphrl.tasks.registry import Task

SIZE = 4.0  # inches
DPI = 100   # so an rgb_array is 400 x 400
AGENT, TRAIL = "#D55E00", "#E69F00"  # Okabe & Ito (graphrl.analysis.plots.PALETTE)


def has_display() -> bool:
    """Whether a window can open: on Linux and the BSDs an X or Wayland display is set."""
    if sys.platform.startswith(("linux", "freebsd", "openbsd", "netbsd")):
        return bool(os.environ.get("DISPLAY") or os.environ.get("WAYLAND_DISPLAY"))
    return True


class WorldPicture:
    """The world drawn once; each call adds the trajectory and the agent on top."""

    def __init__(self, task: Task) -> None:
        # here, not at the top: an environment without a render_mode needs no matplotlib
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        self.dim = task.prior.dim
        self.fig = Figure(figsize=(SIZE, SIZE), dpi=DPI)
        self.canvas = FigureCanvasAgg(self.fig)
        ax = self.fig.add_axes((0.0, 0.0, 1.0, 1.0))
        if self.dim == 3:
            from graphrl.analysis.arm_plots import draw_arm_world, workspace_frame

            world = task.make_world(np.random.default_rng(0))
            self.body = world.body
            draw_arm_world(ax, world, task.prior.goal)
            ax.plot(0, 0, "ks", markersize=5)
            workspace_frame(ax, self.body)
            ax.set_xticks([])
            ax.set_yticks([])
        else:
            from graphrl.analysis.graph_plots import draw_puddles, puddle_depth, start_goal_frame

            draw_puddles(ax, task, puddle_depth(task, 200))
            start_goal_frame(ax, task)
        self.ax = ax
        self._drawn: list = []

    def rgb(self, states: list[np.ndarray]) -> np.ndarray:
        """An HxWx3 uint8 picture of the world with `states` (the trajectory so far)."""
        for artist in self._drawn:
            artist.remove()
        ax, xs = self.ax, np.asarray(states, dtype=float)
        if self.dim == 3:
            from graphrl.tasks.arm import joint_positions

            tips = joint_positions(xs, self.body)[:, -1]
            links = joint_positions(xs[-1], self.body)
            self._drawn = [*ax.plot(tips[:, 0], tips[:, 1], color=TRAIL, linewidth=1.0),
                           *ax.plot(links[:, 0], links[:, 1], "-o", color=AGENT,
                                    linewidth=2.5, markersize=3)]
        else:
            self._drawn = [*ax.plot(xs[:, 0], xs[:, 1], color=TRAIL, linewidth=1.2),
                           *ax.plot(*xs[-1], "o", color=AGENT, markersize=6)]
        self.canvas.draw()
        return np.asarray(self.canvas.buffer_rgba())[..., :3].copy()


class Window:
    """render_mode="human": the pictures in a matplotlib window."""

    def __init__(self, fps: float) -> None:
        self.fps = fps
        self._figure = self._image = None

    def show(self, rgb: np.ndarray) -> None:
        import matplotlib.pyplot as plt

        if self._figure is None:
            plt.ion()
            self._figure, ax = plt.subplots(figsize=(SIZE, SIZE))
            ax.set_axis_off()
            self._image = ax.imshow(rgb)
        else:
            self._image.set_data(rgb)
        plt.pause(1.0 / self.fps)

    def close(self) -> None:
        if self._figure is not None:
            import matplotlib.pyplot as plt

            plt.close(self._figure)
            self._figure = None
