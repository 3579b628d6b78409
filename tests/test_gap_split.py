"""The gap split: placement (the same route, better nodes) and route (what is left)."""

import numpy as np
import pytest

from graphrl.analysis.gap_split import split_gap
from graphrl.app.main import build_run_task


@pytest.fixture
def free_task(compose_cfg):
    # no puddles: the optimum is the straight line to the goal disk at cost 1 per second
    return build_run_task(compose_cfg("task.puddles=[]",
                                      "task.goal={kind:disk,center:[0.8,0.8],radius:0.05}"))


@pytest.mark.slow
def test_zigzag_in_free_space_is_all_placement(free_task):
    p = free_task.prior
    goal = p.goal.nearest_point(p.start[None])[0]
    optimal = -float(np.linalg.norm(goal - p.start)) / p.v_max  # to the disk's edge
    t = np.linspace(0.0, 1.0, 9)[:, None]
    path = p.start + t * (goal - p.start)
    path[1:-1:2] += np.array([0.04, -0.04])  # a detour that stays on the same route
    length = float(np.sum(np.linalg.norm(np.diff(path, axis=0), axis=1)))
    split, corridor = split_gap(free_task, path, -length / p.v_max, optimal)
    assert split.gap_percent > 1.0
    # the optimised path is nearly straight, and everything was placement
    assert split.route_percent == pytest.approx(0.0, abs=0.1)
    assert split.placement_percent + split.route_percent == pytest.approx(split.gap_percent)
    assert split.corridor_return <= optimal + 1e-9  # never better than the optimum
    assert corridor[0] == pytest.approx(p.start)


@pytest.mark.slow
def test_the_detour_around_a_puddle_is_route(puddle_task):
    """A path that goes the long way round (through the upper left) keeps that route: the
    optimisation cannot jump across the puddles, so most of its gap is route."""
    p = puddle_task.prior
    goal = p.goal.nearest_point(np.array([[0.95, 0.95]]))[0]
    path = np.array([p.start, [0.05, 0.95], [0.5, 0.99], goal])
    from graphrl.oracle import replay_polyline

    ret = replay_polyline(puddle_task, path, np.random.default_rng(0))
    split, _ = split_gap(puddle_task, path, ret, -1.2034)
    assert split.route_percent > 10.0
    assert split.placement_percent >= 0.0
