"""The oracle's path refinement: a feasible polyline that converges to the taut string."""

from __future__ import annotations

import numpy as np
import pytest

from graphrl.oracle.fmm import grid_shape_for_resolution, solve_time_to_goal
from graphrl.oracle.path import descend, refine, resample, segment_costs

LO, HI = np.zeros(2), np.ones(2)
START = np.array([0.1, 0.5])
GOAL, RADIUS = np.array([0.9, 0.5]), 0.05


def wall(p):  # a wall from the floor up to y = 0.7 between x = 0.45 and 0.55
    p = np.atleast_2d(p)
    return (p[:, 0] >= 0.45) & (p[:, 0] <= 0.55) & (p[:, 1] <= 0.7)


def ones(p):
    return np.ones(len(np.atleast_2d(p)))


def goal_sd(p):
    return np.linalg.norm(np.atleast_2d(p) - GOAL, axis=1) - RADIUS


def in_goal(p):
    return goal_sd(p) <= 0


@pytest.mark.slow
def test_refined_path_is_feasible_and_near_the_taut_string():
    # shortest path: to the wall's top corners, across, then straight to the goal disk
    corner_a, corner_b = np.array([0.45, 0.7]), np.array([0.55, 0.7])
    exact = (np.linalg.norm(corner_a - START) + 0.1
             + np.linalg.norm(GOAL - corner_b) - RADIUS)
    shape = grid_shape_for_resolution(LO, HI, 101)
    T, axes = solve_time_to_goal(ones, goal_sd, LO, HI, shape, wall)
    grid_path = np.vstack([START, descend(T, axes, START)])
    assert in_goal(grid_path[-1:])[0]
    grid_cost = segment_costs(grid_path[:-1], grid_path[1:], ones, wall, 1.0, 0.001).sum()
    w, cost = refine(resample(grid_path, 0.05), ones, wall, in_goal, LO, HI, 1.0,
                     np.random.default_rng(0), resolution=0.001, step=0.025)
    # feasible at the checking resolution (the world's own sub-step), the end in the goal,
    # and the cost is the polyline's length at speed 1
    assert np.all(np.isfinite(segment_costs(w[:-1], w[1:], ones, wall, 1.0, 0.001)))
    assert in_goal(w[-1:])[0]
    assert abs(cost - np.linalg.norm(np.diff(w, axis=0), axis=1).sum()) < 1e-9
    assert cost < grid_cost
    assert exact - 1e-6 <= cost <= exact * 1.005


def test_segment_costs_integrate_the_cost_rate_and_flag_collisions():
    a, b = np.array([[0.0, 0.2], [0.2, 0.9]]), np.array([[0.3, 0.2], [0.8, 0.9]])
    c = segment_costs(a, b, lambda p: 1.0 + np.atleast_2d(p)[:, 0], None, 2.0, 0.01)
    # ∫ (1 + x) dt at speed 2: length/2 * (1 + mean x)
    np.testing.assert_allclose(c, [0.3 / 2 * 1.15, 0.6 / 2 * 1.5], rtol=1e-9)
    blocked = segment_costs(np.array([[0.3, 0.5]]), np.array([[0.7, 0.5]]), ones, wall, 1.0,
                            0.01)
    assert np.isinf(blocked[0])


def test_segment_points_are_linspace_s_bit_for_bit():
    """The points along the segments, computed at once, are every segment's
    np.linspace(0, 1, k + 1) exactly: the refined paths (oracle, routes, gaps) do not move."""
    from graphrl.oracle.path import _segment_points

    rng = np.random.default_rng(7)
    for _ in range(200):
        a = rng.uniform(-3, 3, (int(rng.integers(1, 40)), int(rng.integers(2, 4))))
        b = a + rng.normal(0, rng.choice([0.001, 0.05, 1.0]), a.shape)
        resolution = float(rng.choice([0.001, 0.002, 0.01]))
        pts, seg, step = _segment_points(a, b, resolution)
        length = np.linalg.norm(b - a, axis=1)
        n = np.maximum(1, np.ceil(length / resolution).astype(int))
        frac = np.concatenate([np.linspace(0.0, 1.0, k + 1) for k in n])
        want = np.repeat(np.arange(len(a)), n + 1)
        np.testing.assert_array_equal(seg, want)
        np.testing.assert_array_equal(pts, a[want] + frac[:, None] * (b - a)[want])
        np.testing.assert_array_equal(step, length / n)
