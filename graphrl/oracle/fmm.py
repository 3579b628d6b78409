"""Full-knowledge oracle for weighted-region path planning via fast marching.

The optimal return from a start state ``x0`` is ``-T(x0)``, where ``T`` is the viscosity
solution of the eikonal equation

    ||grad T(x)|| = c(x),    T = 0 on the goal region,

with cost rate ``c(x) > 0`` (``c >= 1`` in the paper) and obstacles excluded from the domain.
``T`` is computed with second-order fast marching (``skfmm.travel_time(phi, speed=1/c,
dx=..., order=2)``), where ``phi`` is the goal's signed distance (negative inside the goal),
given as a masked array whose mask marks obstacle nodes.

Conventions
-----------
* Boxes are inclusive node grids: axis ``i`` has the nodes
  ``np.linspace(lo[i], hi[i], shape[i])``, so the grid spacing is
  ``dx[i] = (hi[i] - lo[i]) / (shape[i] - 1)``. The per-axis ``dx`` is passed to scikit-fmm.
* In :func:`oracle_return` a *resolution* ``n`` is the number of nodes along the longest box
  side; every other side gets ``round((n - 1) * L_i / L_max) + 1`` nodes (at least 2), which
  keeps ``dx`` (nearly) equal on all axes while the grid still covers ``[lo, hi]`` exactly.
  Any residual anisotropy is handled exactly by the per-axis ``dx``.
* The box boundary is a wall: paths are confined to ``[lo, hi]``. Infinite or NaN cost rates
  are obstacles (speed 0), like nodes where ``blocked`` is True.
* In the returned ``T``, obstacle nodes and nodes that the front cannot reach are ``+inf``;
  goal nodes (``phi <= 0``) are exactly 0.

Only numpy and scikit-fmm are used (no hydra/omegaconf), and 2-D and 3-D boxes (indeed any
dimension scikit-fmm supports) work the same way.
"""

from __future__ import annotations

import itertools
import logging
import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
import skfmm

__all__ = [
    "OracleSolution",
    "PointFn",
    "grid_shape_for_resolution",
    "interpolate",
    "oracle_return",
    "solve_near_start",
    "solve_time_to_goal",
]

PointFn = Callable[[np.ndarray], np.ndarray]


@dataclass(frozen=True)
class OracleSolution:
    """Oracle optimal return and its grid-refinement evidence."""

    optimal_return: float  # -T(start) on the finest grid
    grid_shape: tuple[int, ...]  # finest grid
    refinement_difference: float  # |T_fine - T_coarse| / |T_fine| between the two finest grids
    returns: tuple[float, ...]  # -T(start) per grid, coarse to fine
    grid_shapes: tuple[tuple[int, ...], ...]


def _as_box(lo: Sequence[float], hi: Sequence[float]) -> tuple[np.ndarray, np.ndarray]:
    lo_a = np.asarray(lo, dtype=float).reshape(-1)
    hi_a = np.asarray(hi, dtype=float).reshape(-1)
    if lo_a.shape != hi_a.shape or lo_a.size == 0:
        raise ValueError(f"lo and hi must be non-empty and of equal length, got {lo!r}, {hi!r}")
    if not (np.all(np.isfinite(lo_a)) and np.all(np.isfinite(hi_a)) and np.all(hi_a > lo_a)):
        raise ValueError(f"box must be finite with hi > lo on every axis, got {lo!r}, {hi!r}")
    return lo_a, hi_a


def grid_shape_for_resolution(
    lo: Sequence[float], hi: Sequence[float], resolution: int
) -> tuple[int, ...]:
    """Grid shape with ``resolution`` nodes on the longest side and (nearly) equal ``dx``."""
    lo_a, hi_a = _as_box(lo, hi)
    n = int(resolution)
    if n != resolution or n < 2:
        raise ValueError(f"resolution must be an integer >= 2, got {resolution!r}")
    lengths = hi_a - lo_a
    cells = np.rint((n - 1) * lengths / lengths.max()).astype(int)
    return tuple(int(max(c, 1)) + 1 for c in cells)


CHUNK = 1 << 20  # points per call: bounds the temporaries of fine 3-D grids
# a finer grid marches to this multiple of a coarser grid's time at the start, not over
# the whole box (on the arm about a fifth of the joint box lies below it)
NARROW_BAND = 1.5


def _eval_points(fn: PointFn, points: np.ndarray, name: str, dtype=float) -> np.ndarray:
    parts = []
    for i in range(0, points.shape[0], CHUNK):
        chunk = points[i:i + CHUNK]
        out = np.asarray(fn(chunk), dtype=dtype).reshape(-1)
        if out.shape != (chunk.shape[0],):
            raise ValueError(f"{name} must return shape ({chunk.shape[0]},), got {out.shape}")
        parts.append(out)
    return np.concatenate(parts)


def solve_time_to_goal(
    cost_rate: PointFn,
    goal_signed_distance: PointFn,
    lo: Sequence[float],
    hi: Sequence[float],
    shape: Sequence[int],
    blocked: PointFn | None = None,
    narrow: float = 0.0,
) -> tuple[np.ndarray, list[np.ndarray]]:
    """Time-to-goal ``T`` on the inclusive node grid covering the box ``[lo, hi]``.

    Axis ``i`` has nodes ``np.linspace(lo[i], hi[i], shape[i])``. ``cost_rate(points)`` and
    ``goal_signed_distance(points)`` map ``(n, d)`` points to ``(n,)`` values (the signed
    distance is negative inside the goal); ``blocked(points)`` returns a boolean ``(n,)`` mask
    (True = obstacle) or is ``None``. Returns ``(T, axes)``: ``T`` is a float array of
    ``shape`` with ``+inf`` at obstacle and unreachable nodes and 0 inside the goal; ``axes``
    are the per-axis node coordinates. With ``narrow > 0`` the front stops at that time:
    nodes beyond it are ``+inf`` too, those before it have the values of the whole march.
    """
    lo_a, hi_a = _as_box(lo, hi)
    shape_t = tuple(int(s) for s in shape)
    if len(shape_t) != lo_a.size or any(s < 2 for s in shape_t):
        raise ValueError(f"shape must have {lo_a.size} entries, each >= 2, got {tuple(shape)!r}")
    axes = [np.linspace(lo_a[i], hi_a[i], shape_t[i]) for i in range(lo_a.size)]
    dx = (hi_a - lo_a) / (np.asarray(shape_t) - 1)

    mesh = np.meshgrid(*axes, indexing="ij")
    points = np.stack([m.reshape(-1) for m in mesh], axis=1)
    del mesh

    phi = _eval_points(goal_signed_distance, points, "goal_signed_distance").reshape(shape_t)
    cost = _eval_points(cost_rate, points, "cost_rate").reshape(shape_t)
    mask = ~np.isfinite(cost)  # infinite/NaN cost rate = speed 0 = obstacle
    if blocked is not None:
        mask |= _eval_points(blocked, points, "blocked", dtype=bool).reshape(shape_t)
    del points
    if np.any(~mask & ~np.isfinite(phi)):
        raise ValueError("goal_signed_distance must be finite at every non-blocked node")
    if np.any(~mask & (cost <= 0)):
        raise ValueError(f"cost_rate must be > 0 at non-blocked nodes, min {cost[~mask].min():g}")

    free = ~mask
    in_goal = free & (phi <= 0)
    if not np.any(in_goal):
        raise ValueError(
            "goal is not on the grid: no free node has goal_signed_distance <= 0 "
            "(goal too small for the grid, outside the box, or fully blocked)"
        )
    if np.all(phi[free] <= 0):  # the whole free space is goal
        T = np.where(free, 0.0, np.inf)
        return T, axes

    speed = np.ones(shape_t)
    speed[free] = 1.0 / cost[free]
    phi_m = np.ma.MaskedArray(np.where(free, phi, 1.0), mask=mask)
    try:
        T_m = skfmm.travel_time(phi_m, speed, dx=dx, order=2, narrow=narrow)
    except ValueError as exc:  # e.g. "the array phi contains no zero contour"
        raise ValueError(f"goal is not on the grid: scikit-fmm failed ({exc})") from exc
    T = np.ma.filled(np.ma.asarray(T_m, dtype=float), np.inf)
    T = np.array(T, dtype=float)
    T[~np.isfinite(T)] = np.inf
    T[mask] = np.inf
    T[in_goal] = 0.0
    return T, axes


def solve_near_start(
    cost_rate: PointFn,
    goal_signed_distance: PointFn,
    lo: Sequence[float],
    hi: Sequence[float],
    shape: Sequence[int],
    blocked: PointFn | None,
    start: Sequence[float],
    bound: float | None,
) -> tuple[np.ndarray, list[np.ndarray]]:
    """`solve_time_to_goal`, marching only to NARROW_BAND x `bound` (an estimate of the
    start's time, e.g. a coarser grid's) when one is given.

    Fast marching fixes the nodes in the order of their times, so the nodes the band
    reaches have exactly the values of the whole march; what the oracle reads of ``T`` (the
    start's cell, then the steepest descent from its nearest node, always downhill) lies
    below the start's time. Should any free node next to the start lie outside the band,
    the whole box is marched instead: the result is the whole march's either way.
    """
    if bound is None or not np.isfinite(bound) or bound <= 0:
        return solve_time_to_goal(cost_rate, goal_signed_distance, lo, hi, shape, blocked)
    T, axes = solve_time_to_goal(cost_rate, goal_signed_distance, lo, hi, shape, blocked,
                                 narrow=NARROW_BAND * float(bound))
    if _free_neighbours_finite(T, axes, start, cost_rate, blocked):
        return T, axes
    return solve_time_to_goal(cost_rate, goal_signed_distance, lo, hi, shape, blocked)


def _free_neighbours_finite(T: np.ndarray, axes: Sequence[np.ndarray], start: Sequence[float],
                            cost_rate: PointFn, blocked: PointFn | None) -> bool:
    """Whether every free node of the 3^d block around the start's nearest node (which holds
    the start's cell) has a finite value."""
    x0 = np.asarray(start, dtype=float).reshape(-1)
    near = [int(np.argmin(np.abs(np.asarray(a) - s))) for a, s in zip(axes, x0, strict=True)]
    block = [np.arange(max(i - 1, 0), min(i + 2, len(a))) for i, a in zip(near, axes,
                                                                          strict=True)]
    idx = np.stack([m.reshape(-1) for m in np.meshgrid(*block, indexing="ij")], axis=1)
    values = T[tuple(idx.T)]
    points = np.stack([np.asarray(axes[k])[idx[:, k]] for k in range(len(axes))], axis=1)
    free = np.isfinite(np.asarray(cost_rate(points), dtype=float).reshape(-1))
    if blocked is not None:
        free &= ~np.asarray(blocked(points), dtype=bool).reshape(-1)
    return bool(np.all(np.isfinite(values[free])))


def interpolate(T: np.ndarray, axes: Sequence[np.ndarray], x: Sequence[float]) -> float:
    """Multilinear interpolation of the grid function ``T`` at the point ``x``.

    ``T`` may be a masked array or contain ``inf``/``nan`` (obstacles, unreachable nodes):
    only the finite corners of the enclosing cell are used and their weights renormalised.
    If the finite corners all have zero weight (``x`` sits on a non-finite node, edge or face)
    their plain mean is returned. Raises ``ValueError`` if no corner is finite or ``x`` lies
    outside the grid.
    """
    T_a = np.ma.filled(np.ma.asarray(T, dtype=float), np.nan)
    x_a = np.asarray(x, dtype=float).reshape(-1)
    d = T_a.ndim
    if len(axes) != d or x_a.size != d:
        raise ValueError(f"need {d} axes and a {d}-D point, got {len(axes)} axes, x={x!r}")
    idx = np.empty(d, dtype=int)
    frac = np.empty(d)
    for i, a in enumerate(axes):
        a = np.asarray(a, dtype=float)
        if a.size != T_a.shape[i] or a.size < 2:
            raise ValueError(f"axis {i} has {a.size} nodes but T has {T_a.shape[i]}")
        tol = 1e-9 * (a[-1] - a[0])
        if not (a[0] - tol <= x_a[i] <= a[-1] + tol):
            raise ValueError(f"point {tuple(x_a)} outside the grid on axis {i}")
        j = int(np.clip(np.searchsorted(a, x_a[i], side="right") - 1, 0, a.size - 2))
        idx[i] = j
        frac[i] = float(np.clip((x_a[i] - a[j]) / (a[j + 1] - a[j]), 0.0, 1.0))

    values, weights = [], []
    for corner in itertools.product((0, 1), repeat=d):
        v = T_a[tuple(idx + np.asarray(corner))]
        if np.isfinite(v):
            w = np.prod([frac[i] if c else 1.0 - frac[i] for i, c in enumerate(corner)])
            values.append(v)
            weights.append(w)
    if not values:
        raise ValueError(f"no finite grid value around {tuple(x_a)} (blocked or unreachable)")
    v_arr, w_arr = np.asarray(values), np.asarray(weights)
    w_sum = w_arr.sum()
    if w_sum <= 0.0:
        return float(v_arr.mean())
    return float(np.dot(w_arr, v_arr) / w_sum)


def oracle_return(
    cost_rate: PointFn,
    goal_signed_distance: PointFn,
    lo: Sequence[float],
    hi: Sequence[float],
    start: Sequence[float],
    resolutions: Sequence[int],
    blocked: PointFn | None = None,
    on_finest: Callable[[np.ndarray, list[np.ndarray]], None] | None = None,
) -> OracleSolution:
    """Optimal return ``-T(start)`` with a grid-refinement check.

    ``resolutions`` are node counts along the longest box side, strictly increasing (coarse to
    fine); see :func:`grid_shape_for_resolution`. ``refinement_difference`` compares the two
    finest grids (``nan`` if only one resolution is given). ``on_finest(T, axes)`` is called
    with the finest grid's solution. A start inside the goal
    (``goal_signed_distance(start) <= 0``) has return 0 and no grid is solved. Raises
    ``ValueError`` if the start is outside the box, blocked or unreachable, or if the goal is
    not on the grid.
    """
    lo_a, hi_a = _as_box(lo, hi)
    x0 = np.asarray(start, dtype=float).reshape(-1)
    if x0.size != lo_a.size:
        raise ValueError(f"start must have {lo_a.size} coordinates, got {tuple(x0)}")
    if np.any(x0 < lo_a) or np.any(x0 > hi_a):
        raise ValueError(f"start {tuple(x0)} is outside the box [{tuple(lo_a)}, {tuple(hi_a)}]")
    res = [int(r) for r in resolutions]
    if not res or any(b <= a for a, b in zip(res, res[1:], strict=False)):
        raise ValueError(f"resolutions must be non-empty and strictly increasing, got {res}")
    shapes = tuple(grid_shape_for_resolution(lo_a, hi_a, r) for r in res)

    p0 = x0[None, :]
    if blocked is not None and bool(np.asarray(blocked(p0), dtype=bool).reshape(-1)[0]):
        raise ValueError(f"start {tuple(x0)} is blocked")
    c0 = float(np.asarray(cost_rate(p0), dtype=float).reshape(-1)[0])
    if not np.isfinite(c0):
        raise ValueError(f"start {tuple(x0)} is blocked (cost rate {c0})")
    if float(np.asarray(goal_signed_distance(p0), dtype=float).reshape(-1)[0]) <= 0.0:
        zeros = tuple(0.0 for _ in shapes)
        return OracleSolution(0.0, shapes[-1], 0.0, zeros, shapes)

    times = []
    log = logging.getLogger("graphrl.oracle")  # a long solve says where it is
    for k, shp in enumerate(shapes):
        log.info("oracle: fast marching, grid %d of %d (%s, %.1f M nodes)...", k + 1,
                 len(shapes), "x".join(map(str, shp)), np.prod(shp) / 1e6)
        t0 = time.perf_counter()
        T, axes = solve_near_start(cost_rate, goal_signed_distance, lo_a, hi_a, shp, blocked,
                                   x0, times[-1] if times else None)
        log.info("oracle: fast marching, grid %d of %d (%s) solved in %.1f s", k + 1,
                 len(shapes), "x".join(map(str, shp)), time.perf_counter() - t0)
        try:
            times.append(interpolate(T, axes, x0))
        except ValueError as exc:
            raise ValueError(f"start {tuple(x0)} unreachable on grid {shp}: {exc}") from exc
    if on_finest is not None:
        on_finest(T, axes)  # e.g. to follow the finest solution down to the goal
    t_fine = times[-1]
    if len(times) < 2:
        diff = float("nan")
    elif t_fine == 0.0:
        diff = 0.0 if times[-2] == 0.0 else float("inf")
    else:
        diff = abs(t_fine - times[-2]) / abs(t_fine)
    return OracleSolution(
        optimal_return=-t_fine,
        grid_shape=shapes[-1],
        refinement_difference=float(diff),
        returns=tuple(-t for t in times),
        grid_shapes=shapes,
    )
