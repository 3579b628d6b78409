"""The grid optimum: the best path through PS's cell centres, costed in the hidden world."""

import numpy as np
import pytest

from graphrl.analysis.grid_optimum import grid_optimum
from graphrl.app.main import build_run_task


def free_task(compose_cfg, goal):
    # no puddles: cost 1 per second; start on a centre of the 10 x 10 grid (width 0.1)
    return build_run_task(compose_cfg("task.puddles=[]", "task.start=[0.25,0.25]",
                                      f"task.goal={{kind:disk,center:{goal},radius:0.05}}"))


def test_on_a_diagonal_the_grid_path_is_the_straight_line(compose_cfg):
    task = free_task(compose_cfg, [0.75, 0.75])
    best = grid_optimum(task, 10, resolution=0.001)
    # to the goal's centre: the world checks the goal when a move ends, at a centre
    straight = -np.hypot(0.5, 0.5)
    assert best.planned_return == pytest.approx(straight, rel=2e-3)
    assert best.replayed_return == pytest.approx(straight, rel=1e-2)
    # the start, then the centres along the diagonal up to the goal's own
    np.testing.assert_allclose(best.waypoints[-1], [0.75, 0.75])
    assert np.allclose(best.waypoints[:, 0], best.waypoints[:, 1])


def test_off_the_grid_directions_a_grid_path_is_longer(compose_cfg):
    task = free_task(compose_cfg, [0.75, 0.45])
    best = grid_optimum(task, 10, resolution=0.001)
    straight = -np.hypot(0.5, 0.2)
    # two diagonal and three straight moves: 0.2√2 + 0.3 = 0.583 against 0.539
    assert best.planned_return == pytest.approx(-(0.2 * np.sqrt(2) + 0.3), rel=2e-3)
    assert best.planned_return < straight - 0.02
    assert np.isfinite(best.replayed_return) and best.replayed_return < straight
