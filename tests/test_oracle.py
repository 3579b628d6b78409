"""Tests for the fast-marching oracle (graphrl.oracle.fmm) against closed-form answers."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize_scalar

from graphrl.oracle.fmm import (
    OracleSolution,
    grid_shape_for_resolution,
    interpolate,
    oracle_return,
    solve_near_start,
    solve_time_to_goal,
)

UNIT = ((0.0, 0.0), (1.0, 1.0))


def ones(p: np.ndarray) -> np.ndarray:
    return np.ones(len(p))


def disk(centre, radius):
    centre = np.asarray(centre, dtype=float)
    return lambda p: np.linalg.norm(p - centre, axis=1) - radius


def goal_x_at_least(x_goal):
    return lambda p: x_goal - p[:, 0]


def half_plane_sum(p: np.ndarray) -> np.ndarray:
    """Signed distance to the goal x + y >= 1.9 (negative inside)."""
    return (1.9 - p[:, 0] - p[:, 1]) / np.sqrt(2.0)


def rel_err(value: float, expected: float) -> float:
    return abs(value - expected) / abs(expected)


# --------------------------------------------------------------------------- closed forms


def test_half_plane_goal_matches_distance_to_line():
    # Start on the diagonal so the foot of the perpendicular, (0.925, 0.975), lies on the
    # goal edge inside the box: T = (1.9 - (x + y)) / sqrt(2).
    sol = oracle_return(ones, half_plane_sum, *UNIT, start=(0.4, 0.45), resolutions=(201, 401))
    expected = -(1.9 - 0.85) / np.sqrt(2.0)
    assert isinstance(sol, OracleSolution)
    assert sol.grid_shape == (401, 401)
    assert sol.grid_shapes == ((201, 201), (401, 401))
    assert len(sol.returns) == 2 and sol.returns[-1] == sol.optimal_return
    assert rel_err(sol.optimal_return, expected) < 0.002


def test_half_plane_goal_respects_box_walls():
    # From (0.25, 0.6) the perpendicular foot (0.775, 1.125) is outside [0, 1]^2; paths are
    # confined to the box, so the optimum runs to the goal-edge end point (0.9, 1.0), which is
    # ~2.8 % longer than the unconstrained -(1.9 - 0.85) / sqrt(2).
    sol = oracle_return(ones, half_plane_sum, *UNIT, start=(0.25, 0.6), resolutions=(201, 401))
    expected = -np.hypot(0.9 - 0.25, 1.0 - 0.6)
    assert rel_err(sol.optimal_return, expected) < 0.002
    assert rel_err(sol.optimal_return, -(1.9 - 0.85) / np.sqrt(2.0)) > 0.02


def test_disk_goal_uniform_cost():
    centre, radius, start = np.array([0.7, 0.6]), 0.15, np.array([0.2, 0.3])
    sol = oracle_return(ones, disk(centre, radius), *UNIT, start=start, resolutions=(201, 401))
    expected = -(np.linalg.norm(start - centre) - radius)
    assert rel_err(sol.optimal_return, expected) < 0.005


def test_uniform_cost_scales_return():
    goal, start, res = disk((0.7, 0.6), 0.15), (0.2, 0.3), (101, 201)
    base = oracle_return(ones, goal, *UNIT, start=start, resolutions=res)
    tripled = oracle_return(lambda p: 3.0 * ones(p), goal, *UNIT, start=start, resolutions=res)
    assert tripled.optimal_return == pytest.approx(3.0 * base.optimal_return, rel=1e-9)
    assert np.allclose(tripled.returns, 3.0 * np.asarray(base.returns), rtol=1e-9)


def test_two_region_band_straight_path():
    # Cost 1 for x < 0.5, 4 for x >= 0.5, goal x >= 0.9, start (0.1, 0.5): every path crosses
    # [0.1, 0.5] at cost >= 1 per unit and [0.5, 0.9] at cost >= 4 per unit, and the
    # horizontal segment attains both bounds: T = 0.4 * 1 + 0.4 * 4 = 2.0.
    def cost(p):
        return np.where(p[:, 0] < 0.5, 1.0, 4.0)

    sol = oracle_return(cost, goal_x_at_least(0.9), *UNIT, start=(0.1, 0.5), resolutions=(201, 401))
    assert rel_err(sol.optimal_return, -2.0) < 0.01


def test_two_region_refraction_snell():
    # Cost 1 for x < 0.5, 2 for x >= 0.5, disk goal inside the costly half: the optimal path is
    # straight to a crossing point (0.5, y) then straight towards the disk centre, so
    # T = min_y |s - (0.5, y)| + 2 (|(0.5, y) - c| - r)  (Snell's law), a 1-D minimisation.
    centre, radius, start = np.array([0.8, 0.75]), 0.05, np.array([0.15, 0.2])

    def cost(p):
        return np.where(p[:, 0] < 0.5, 1.0, 2.0)

    def through(y):
        return np.hypot(0.5 - start[0], y - start[1]) + 2.0 * (
            np.hypot(centre[0] - 0.5, centre[1] - y) - radius
        )

    best = minimize_scalar(through, bounds=(0.0, 1.0), method="bounded", options={"xatol": 1e-10})
    straight = through(
        start[1] + (centre[1] - start[1]) * (0.5 - start[0]) / (centre[0] - start[0])
    )
    assert best.fun < straight - 0.005  # refraction really matters in this set-up
    sol = oracle_return(cost, disk(centre, radius), *UNIT, start=start, resolutions=(201, 401))
    assert rel_err(sol.optimal_return, -best.fun) < 0.01


def test_thin_wall_detour():
    # Wall |x - 0.5| <= w/2, y <= 0.7 between start (0.25, 0.5) and goal x >= 0.9: the
    # shortest path goes to the wall's top-left corner, along its top, then straight across.
    w, start = 0.02, np.array([0.25, 0.5])

    def wall(p):
        return (np.abs(p[:, 0] - 0.5) <= w / 2) & (p[:, 1] <= 0.7)

    goal = goal_x_at_least(0.9)
    free = oracle_return(ones, goal, *UNIT, start=start, resolutions=(201, 401))
    walled = oracle_return(ones, goal, *UNIT, start=start, resolutions=(201, 401), blocked=wall)
    detour = np.hypot(0.5 - w / 2 - start[0], 0.7 - start[1]) + w + (0.9 - (0.5 + w / 2))
    assert free.optimal_return == pytest.approx(-0.65, rel=1e-6)
    assert walled.optimal_return < free.optimal_return - 0.05
    assert rel_err(walled.optimal_return, -detour) < 0.02


def test_ball_goal_3d():
    centre, radius, start = np.array([0.7, 0.7, 0.6]), 0.12, np.array([0.2, 0.3, 0.25])
    sol = oracle_return(
        ones, disk(centre, radius), (0, 0, 0), (1, 1, 1), start=start, resolutions=(31, 61)
    )
    assert sol.grid_shape == (61, 61, 61)
    expected = -(np.linalg.norm(start - centre) - radius)
    assert rel_err(sol.optimal_return, expected) < 0.01


# --------------------------------------------------------------------------- refinement


def test_refinement_difference_decreases_smooth_cost():
    def cost(p):
        return 1.0 + 0.5 * p[:, 0] ** 2 + 0.3 * p[:, 1]

    diffs = [
        oracle_return(
            cost, goal_x_at_least(0.9), *UNIT, start=(0.1, 0.3), resolutions=res
        ).refinement_difference
        for res in ((51, 101), (101, 201), (201, 401))
    ]
    assert diffs[0] > diffs[1] > diffs[2] > 0.0
    assert diffs[-1] < 0.002


def test_refinement_difference_small_for_disk():
    sol = oracle_return(
        ones, disk((0.7, 0.6), 0.15), *UNIT, start=(0.2, 0.3), resolutions=(201, 401)
    )
    assert 0.0 < sol.refinement_difference < 0.002
    t_fine, t_coarse = -sol.returns[1], -sol.returns[0]
    assert sol.refinement_difference == pytest.approx(abs(t_fine - t_coarse) / t_fine)


def test_single_resolution_has_nan_refinement():
    sol = oracle_return(ones, goal_x_at_least(0.9), *UNIT, start=(0.1, 0.5), resolutions=(101,))
    assert np.isnan(sol.refinement_difference)
    assert sol.optimal_return == pytest.approx(-0.8, rel=1e-6)


# --------------------------------------------------------------------------- edge cases


def test_start_inside_goal_returns_zero():
    sol = oracle_return(
        ones, disk((0.5, 0.5), 0.2), *UNIT, start=(0.55, 0.5), resolutions=(51, 101)
    )
    assert sol.optimal_return == 0.0
    assert sol.refinement_difference == 0.0
    assert sol.returns == (0.0, 0.0)
    assert sol.grid_shape == (101, 101)


def test_blocked_start_raises():
    def block(p):
        return np.abs(p[:, 0] - 0.3) < 0.1

    with pytest.raises(ValueError, match="blocked"):
        oracle_return(
            ones, goal_x_at_least(0.9), *UNIT, start=(0.3, 0.5), resolutions=(51,), blocked=block
        )


def test_infinite_cost_is_an_obstacle():
    def cost(p):
        return np.where(np.abs(p[:, 0] - 0.3) < 0.1, np.inf, 1.0)

    with pytest.raises(ValueError, match="blocked"):
        oracle_return(cost, goal_x_at_least(0.9), *UNIT, start=(0.3, 0.5), resolutions=(51,))
    T, _ = solve_time_to_goal(cost, goal_x_at_least(0.9), *UNIT, shape=(51, 51))
    assert np.isinf(T[15, 25]) and np.isfinite(T[40, 25])


def test_goal_not_on_grid_raises():
    # Outside the box entirely, and a disk too small to contain any node.
    with pytest.raises(ValueError, match="goal is not on the grid"):
        oracle_return(ones, goal_x_at_least(1.5), *UNIT, start=(0.1, 0.5), resolutions=(51,))
    with pytest.raises(ValueError, match="goal is not on the grid"):
        oracle_return(ones, disk((0.51, 0.51), 0.001), *UNIT, start=(0.1, 0.5), resolutions=(51,))


def test_goal_fully_blocked_raises():
    with pytest.raises(ValueError, match="goal is not on the grid"):
        oracle_return(
            ones,
            goal_x_at_least(0.9),
            *UNIT,
            start=(0.1, 0.5),
            resolutions=(51,),
            blocked=lambda p: p[:, 0] > 0.8,
        )


def test_unreachable_start_raises():
    def moat(p):
        return np.abs(np.linalg.norm(p - 0.5, axis=1) - 0.2) < 0.03

    with pytest.raises(ValueError, match="unreachable"):
        oracle_return(
            ones, goal_x_at_least(0.95), *UNIT, start=(0.5, 0.5), resolutions=(101,), blocked=moat
        )


def test_bad_arguments_raise():
    with pytest.raises(ValueError, match="outside the box"):
        oracle_return(ones, goal_x_at_least(0.9), *UNIT, start=(1.2, 0.5), resolutions=(51,))
    with pytest.raises(ValueError, match="strictly increasing"):
        oracle_return(ones, goal_x_at_least(0.9), *UNIT, start=(0.1, 0.5), resolutions=(101, 51))
    with pytest.raises(ValueError, match="cost_rate must be > 0"):
        solve_time_to_goal(lambda p: 0.0 * ones(p), goal_x_at_least(0.9), *UNIT, shape=(11, 11))


# --------------------------------------------------------------------------- grid + interpolation


def test_grid_shape_keeps_dx_equal():
    assert grid_shape_for_resolution((0, 0), (2, 1), 201) == (201, 101)
    assert grid_shape_for_resolution((0, 0, 0), (1, 0.5, 0.25), 101) == (101, 51, 26)
    sol = oracle_return(
        ones, goal_x_at_least(1.8), (0, 0), (2, 1), start=(0.3, 0.5), resolutions=(101, 201)
    )
    assert sol.grid_shape == (201, 101)
    assert sol.optimal_return == pytest.approx(-1.5, rel=1e-6)


def test_solve_time_to_goal_layout():
    T, axes = solve_time_to_goal(ones, goal_x_at_least(0.8), (0, -1), (1, 1), shape=(11, 21))
    assert T.shape == (11, 21) and not np.ma.isMaskedArray(T)
    assert np.allclose(axes[0], np.linspace(0, 1, 11))
    assert np.allclose(axes[1], np.linspace(-1, 1, 21))
    assert np.all(T[8:] == 0.0)  # goal nodes x >= 0.8
    assert np.allclose(T[:8], (0.8 - axes[0][:8])[:, None] * np.ones((1, 21)))


def test_interpolate_linear_exact_and_obstacle_corners():
    axes = [np.linspace(0, 1, 5), np.linspace(0, 2, 9)]
    X, Y = np.meshgrid(*axes, indexing="ij")
    T = 2.0 * X + 3.0 * Y + 1.0
    assert interpolate(T, axes, (0.33, 1.41)) == pytest.approx(2 * 0.33 + 3 * 1.41 + 1)
    assert interpolate(T, axes, (1.0, 2.0)) == pytest.approx(9.0)  # upper corner of the box
    T_inf = T.copy()
    T_inf[1, 1] = np.inf  # corner (0.25, 0.25) of the cell holding (0.05, 0.05)
    w = {(0, 0): 0.8 * 0.8, (0, 1): 0.8 * 0.2, (1, 0): 0.2 * 0.8}
    vals = {(0, 0): T[0, 0], (0, 1): T[0, 1], (1, 0): T[1, 0]}
    expected = sum(w[k] * vals[k] for k in w) / sum(w.values())
    assert interpolate(T_inf, axes, (0.05, 0.05)) == pytest.approx(expected)
    masked = np.ma.MaskedArray(T, mask=np.isinf(T_inf))
    assert interpolate(masked, axes, (0.05, 0.05)) == pytest.approx(expected)
    T_all = T.copy()
    T_all[0:2, 0:2] = np.inf
    with pytest.raises(ValueError, match="no finite"):
        interpolate(T_all, axes, (0.1, 0.1))
    with pytest.raises(ValueError, match="outside the grid"):
        interpolate(T, axes, (1.5, 0.1))


def test_obstacle_oracle_is_checked_by_its_two_methods_not_its_grids():
    """With obstacles the whole box's grids need not converge: the reference is verified
    when the two methods agree, and the warning names the methods when they do not."""
    from graphrl.app.run import oracle_warning
    from graphrl.oracle import verified

    arm = {"task": "arm3", "converged": False, "refinement_difference": 0.0317,
           "optimal_return": -1.3332, "methods_difference": 0.00078, "methods_agree": True}
    assert verified(arm) and oracle_warning(arm) is None
    arm |= {"methods_difference": 0.01, "methods_agree": False}
    assert not verified(arm)
    assert oracle_warning(arm).startswith("warning: oracle of task arm3 NOT verified: its two "
                                          "methods differ by 1.00 %")
    assert verified({"converged": True}) and not verified({"converged": False})


def test_a_cached_obstacle_oracle_is_read_without_saying_it_is_computed(compose_cfg, tmp_path,
                                                                         caplog):
    """The run's cache lookup uses the same key as the cache itself (with obstacles the
    key includes the methods' version): a cached arm oracle is read, not announced."""
    import json
    import logging

    from graphrl.app.main import build_run_task
    from graphrl.app.run import optimal_return, task_spec
    from graphrl.oracle import cache_path

    cfg = compose_cfg("task=arm3", f"oracle.cache_dir={tmp_path}")
    task = build_run_task(cfg, label="arm3")
    entry = cache_path(task, task_spec(cfg), tmp_path, tuple(cfg.oracle.resolutions))
    entry.write_text(json.dumps({"optimal_return": -1.5, "converged": True}))
    with caplog.at_level(logging.INFO, logger="graphrl.oracle"):
        assert optimal_return(cfg, task)["optimal_return"] == -1.5
    assert not [r for r in caplog.records if "oracle:" in r.getMessage()]


def test_a_march_in_a_band_has_the_whole_march_s_values_near_the_start():
    """solve_near_start marches only to NARROW_BAND x the estimate: the nodes it reaches
    have the whole march's values bit for bit, and the oracle's return and descent are the
    same; with an estimate far too low (free nodes next to the start beyond the band) it
    marches the whole box."""
    from graphrl.oracle.path import descend

    start = np.array([0.25, 0.5])

    def wall(p):
        return (np.abs(p[:, 0] - 0.5) <= 0.01) & (p[:, 1] <= 0.7)

    def cost(p):
        return 1.0 + 2.0 * np.exp(-((p[:, 0] - 0.7) ** 2 + (p[:, 1] - 0.4) ** 2) / 0.02)

    goal, shape = goal_x_at_least(0.9), (301, 301)
    full, axes = solve_time_to_goal(cost, goal, *UNIT, shape, blocked=wall)
    t0 = interpolate(full, axes, start)
    band, _ = solve_near_start(cost, goal, *UNIT, shape, wall, start, bound=t0)
    reached = np.isfinite(band)
    assert 0.1 < reached.mean() < np.isfinite(full).mean()  # a band, not the box
    np.testing.assert_array_equal(band[reached], full[reached])
    assert interpolate(band, axes, start) == t0
    np.testing.assert_array_equal(descend(band, axes, start), descend(full, axes, start))
    # too low an estimate: the start lies beyond the band, so the whole box is marched
    low, _ = solve_near_start(cost, goal, *UNIT, shape, wall, start, bound=0.1 * t0)
    np.testing.assert_array_equal(low, full)


def test_the_oracle_computes_on_one_blas_thread(compose_cfg, monkeypatch):
    """With more BLAS threads OpenBLAS sums the path optimisation's products in another
    order (the arm's reference moved by 3e-7 between 1 and 2 threads): `compute` pins one."""
    from threadpoolctl import threadpool_info

    import graphrl.oracle as oracle
    from graphrl.app.main import build_run_task

    seen = []

    def record(task):
        seen.extend(pool["num_threads"] for pool in threadpool_info())
        raise RuntimeError("stop")

    monkeypatch.setattr(oracle, "check_task", record)
    with pytest.raises(RuntimeError, match="stop"):
        oracle.compute(build_run_task(compose_cfg()))
    assert seen and all(n == 1 for n in seen)
