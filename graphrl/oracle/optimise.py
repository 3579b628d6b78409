"""The oracle's second method: continuous path optimisation in the task's own space.

The path is a polyline from the start to a point in the goal region. Its waypoints (all
but the start) are the variables of a smooth constrained problem, solved by SLSQP:

    minimise   Σ_k ∫ c(x) dt along segment k at full speed      (the true cost rate)
    subject to clearance(x) ≥ margin at points along every segment   (no collision)
               -goal_signed_distance(last waypoint) ≥ 0            (the end in the goal)
               lo ≤ waypoints ≤ hi                                 (the box)

Each segment carries a fixed number of sample points at fixed fractions of its length, so
the objective and the constraints are smooth functions of the waypoints. Every waypoint
touches only its two segments, so a finite-difference Jacobian needs only 3 × dim
perturbed evaluations (waypoints 0, 3, 6, ... moved together, then 1, 4, ..., then 2, 5,
...). The problem is solved on a coarse polyline first and then on successively finer
resamplings of its solution. The result is only a candidate: the oracle replays it in the
hidden world (`graphrl.oracle.replay`), and only the replayed return counts.

No grid is involved, so the value does not share fast marching's staircase error: it is
an independent check of the grid values, and an achievable return once replayed.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from graphrl.oracle.fmm import PointFn
from graphrl.oracle.progress import Every

# the coarse-to-fine rounds: waypoints in the first (start and end included), then each
# round puts a waypoint at the middle of every segment of the last round's solution
FIRST_WAYPOINTS = 16
ROUNDS = 3
# points per segment of the cost's quadrature (the cost rate is smooth)
SAMPLES_PER_SEGMENT = 8
# the collision constraint's points along the path, at most this far apart: each segment
# has a fixed number of them, for GROWTH times the longest segment at the start of the
# round, and may not grow beyond that; between two points a link can pass an obstacle's
# corner, hence the margin
CHECK_SPACING = 0.001
GROWTH = 1.5
MARGIN = 5e-4
# check points farther than this (m) from every obstacle at the start of a round are left
# out of its constraints; if one of them ends up closer than the margin, the round is
# solved again with every point
NEAR = 0.05
# the last waypoint is this far inside the goal (in the goal's signed distance), so that a
# replay, whose floats differ in the last digits, ends inside too
GOAL_MARGIN = 1e-6
# finite-difference step (in the space's own units) and SLSQP's stopping tolerance
FD_STEP = 1e-7
FTOL = 1e-10
MAX_ITER = 300
# a solution counts as feasible when no constraint is violated by more than this (m, or
# the goal's signed distance): well inside the collision and goal margins
FEASIBILITY_TOL = 1e-7


@dataclass(frozen=True)
class OptimisedPath:
    """A locally optimal polyline and what the optimiser thinks it costs."""

    waypoints: np.ndarray
    cost: float            # Σ ∫ c dt by the optimiser's own quadrature
    feasible: bool         # SLSQP's constraints hold at its sample points
    iterations: int        # SLSQP iterations, all rounds
    history: tuple[tuple[int, float], ...]  # (waypoints, cost) after each round


def resample_evenly(path: np.ndarray, n: int) -> np.ndarray:
    """n points along the polyline at equal arc-length spacing, its end points kept."""
    path = np.asarray(path, dtype=float)
    seg = np.linalg.norm(np.diff(path, axis=0), axis=1)
    s = np.concatenate([[0.0], np.cumsum(seg)])
    if s[-1] <= 0:
        return np.repeat(path[:1], n, axis=0)
    t = np.linspace(0.0, s[-1], n)
    return np.column_stack([np.interp(t, s, path[:, k]) for k in range(path.shape[1])])


def pulled_taut(path: np.ndarray, clearance: PointFn | None, margin: float,
                spacing: float) -> np.ndarray:
    """A feasible polyline through some of the path's own vertices: from each kept vertex,
    straight to the farthest later vertex whose segment keeps `margin` (checked every
    `spacing`); the next vertex when none does."""
    path = np.asarray(path, dtype=float)
    if clearance is None:
        return path[[0, -1]]

    def clear(a: np.ndarray, b: np.ndarray) -> bool:
        n = max(2, int(np.ceil(np.linalg.norm(b - a) / spacing)) + 1)
        pts = a + np.linspace(0.0, 1.0, n)[:, None] * (b - a)
        return bool(np.all(np.asarray(clearance(pts), float) >= margin))

    keep, i = [0], 0
    while i < len(path) - 1:
        j = next((j for j in range(len(path) - 1, i + 1, -1) if clear(path[i], path[j])),
                 i + 1)
        keep.append(j)
        i = j
    return path[keep]


def subdivide(path: np.ndarray, n: int) -> np.ndarray:
    """About n points: each segment cut into pieces in proportion to its length (at least
    one), the polyline itself unchanged."""
    a, b = path[:-1], path[1:]
    length = np.linalg.norm(b - a, axis=1)
    pieces = np.maximum(1, np.rint(length / max(length.sum(), 1e-300) * (n - 1))).astype(int)
    parts = [a[i] + np.linspace(0, 1, k, endpoint=False)[:, None] * (b[i] - a[i])
             for i, k in enumerate(pieces)]
    return np.vstack([*parts, path[-1:]])


def spaced(path: np.ndarray, min_length: float) -> np.ndarray:
    """The path without the vertices closer than `min_length` to the last one kept (the
    end is kept, in place of a kept vertex too close to it)."""
    keep = [0]
    for i in range(1, len(path) - 1):
        if np.linalg.norm(path[i] - path[keep[-1]]) >= min_length:
            keep.append(i)
    if len(keep) > 1 and np.linalg.norm(path[-1] - path[keep[-1]]) < min_length:
        keep.pop()
    return path[[*keep, len(path) - 1]]


class _Problem:
    """Objective, constraints and their Jacobians for waypoints w[1:] (w[0] fixed)."""

    def __init__(self, start: np.ndarray, n: int, cost_rate: PointFn, clearance: PointFn | None,
                 goal_slack: PointFn, v_max: float, margin: float, m_cost: int,
                 m_check: int) -> None:
        self.start, self.n, self.dim = start, n, len(start)
        self.cost_rate, self.clearance, self.goal_slack = cost_rate, clearance, goal_slack
        self.v_max, self.margin, self.m = v_max, margin, m_check
        self.s = np.linspace(0.0, 1.0, m_cost + 1)  # the cost's quadrature points
        self.weights = np.full(m_cost + 1, 1.0 / m_cost)  # trapezoid on [0, 1]
        self.weights[[0, -1]] /= 2
        self.s_check = np.arange(m_check) / m_check  # the collision checks (s < 1)
        self.keep = np.arange((n - 1) * m_check)  # which of them are constraints
        self.max_length = np.inf  # the longest a segment may grow (its checks' spacing)
        self.min_length = 0.0     # ... and the shortest it may shrink to

    def waypoints(self, z: np.ndarray) -> np.ndarray:
        return np.vstack([self.start, z.reshape(self.n - 1, self.dim)])

    @staticmethod
    def _points(w: np.ndarray, s: np.ndarray) -> np.ndarray:
        a, b = w[:-1], w[1:]
        return a[:, None, :] + s[None, :, None] * (b - a)[:, None, :]  # (K, len(s), d)

    def segment_costs(self, w: np.ndarray) -> np.ndarray:
        pts = self._points(w, self.s)
        c = np.asarray(self.cost_rate(pts.reshape(-1, self.dim)), float).reshape(pts.shape[:2])
        length = np.linalg.norm(w[1:] - w[:-1], axis=1)
        return length / self.v_max * (c @ self.weights)

    def check_points(self, w: np.ndarray) -> np.ndarray:
        return self._points(w, self.s_check).reshape(-1, self.dim)  # (K * m, d)

    def constraint_values(self, w: np.ndarray) -> np.ndarray:
        """The clearance at the kept check points (`keep`, indices into the K × m points of
        `check_points`), each segment's room below `max_length`; then the end's clearance
        and goal slack (only the goal slack with no obstacles)."""
        end_goal = np.asarray(self.goal_slack(w[-1:]), float).reshape(1)
        if self.clearance is None:
            return end_goal
        pts = self.check_points(w)[self.keep]
        c = np.asarray(self.clearance(pts), float) - self.margin
        # no segment may outgrow its check points' spacing, nor shrink below min_length
        length = np.linalg.norm(w[1:] - w[:-1], axis=1)
        end = np.asarray(self.clearance(w[-1:]), float).reshape(1) - self.margin
        return np.concatenate([c, self.max_length - length, length - self.min_length, end,
                               end_goal])

    # -- the functions SLSQP calls -----------------------------------------------------
    def fun(self, z: np.ndarray) -> float:
        return float(np.sum(self.segment_costs(self.waypoints(z))))

    def _colour_moves(self, z: np.ndarray, h: float):
        """(colour, axis, moved waypoints, their indices): 3 × dim perturbations of w[1:]."""
        w = self.waypoints(z)
        for colour in range(3):
            idx = np.arange(1 + colour, self.n, 3)
            for k in range(self.dim):
                moved = w.copy()
                moved[idx, k] += h
                yield k, moved, idx

    def jac(self, z: np.ndarray) -> np.ndarray:
        g = np.zeros((self.n, self.dim))
        h = FD_STEP
        for k, moved, idx in self._colour_moves(z, h):
            up = self.segment_costs(moved)
            moved[idx, k] -= 2 * h
            down = self.segment_costs(moved)
            d = (up - down) / (2 * h)  # per segment; segment j touches waypoints j, j+1
            g[idx, k] = d[idx - 1] + np.where(idx < self.n - 1, d[np.minimum(idx, self.n - 2)],
                                              0.0)
        return g[1:].reshape(-1)

    def cons(self, z: np.ndarray) -> np.ndarray:
        return self.constraint_values(self.waypoints(z))

    def cons_jac(self, z: np.ndarray) -> np.ndarray:
        base = self.cons(z)
        J = np.zeros((len(base), self.n, self.dim))
        h = FD_STEP
        last = self.n - 1
        if self.clearance is not None:
            # a check point of segment j, and its length, move with waypoints j and j + 1
            seg = np.concatenate([self.keep // self.m, np.arange(self.n - 1),
                                  np.arange(self.n - 1)])
            rows = np.arange(len(seg))
        for k, moved, idx in self._colour_moves(z, h):
            d = (self.constraint_values(moved) - base) / h
            if self.clearance is not None:
                for end in (seg, seg + 1):
                    hit = np.isin(end, idx)
                    J[rows[hit], end[hit], k] = d[:len(rows)][hit]
                if last in idx:
                    J[len(rows), last, k] = d[len(rows)]
            if last in idx:
                J[-1, last, k] = d[-1]
        return J[:, 1:, :].reshape(len(base), -1)


def _progress(fun: Callable[[np.ndarray], float], stage: str) -> Callable[[np.ndarray], None]:
    """SLSQP's per-iteration callback: a log line every few seconds on a long solve."""
    every, count = Every(), [0]

    def step(z: np.ndarray) -> None:
        count[0] += 1
        every("oracle: path optimisation, %s, iteration %d, cost %.5f", stage, count[0],
              fun(z))
    return step


def optimise_path(path: np.ndarray, cost_rate: PointFn, clearance: PointFn | None,
                  goal_signed_distance: PointFn, lo: Sequence[float], hi: Sequence[float],
                  v_max: float, *, margin: float = MARGIN, check_spacing: float = CHECK_SPACING,
                  first_waypoints: int = FIRST_WAYPOINTS, rounds: int = ROUNDS,
                  min_length: float = 0.0,
                  samples_per_segment: int = SAMPLES_PER_SEGMENT,
                  max_iter: int = MAX_ITER) -> OptimisedPath:
    """Locally optimal polyline from `path` (its first point is the fixed start).

    `clearance(points)` is the signed distance to the nearest obstacle (negative inside,
    `None` without obstacles); `goal_signed_distance` is negative inside the goal. With
    obstacles no segment may become shorter than `min_length` (a controller that counts a
    target within δ as reached needs waypoints more than δ apart).
    """
    w = np.asarray(path, dtype=float)
    start = w[0].copy()
    lo_a, hi_a = np.asarray(lo, float), np.asarray(hi, float)
    history, iterations, feasible, cost = [], 0, False, float("inf")
    previous = w
    for r in range(int(rounds)):
        if r == 0:  # a feasible start: the path pulled taut through its own vertices
            w = spaced(subdivide(pulled_taut(w, clearance, margin, check_spacing),
                                 int(first_waypoints)), min_length)
        else:  # the same polyline with its segments halved: a feasible start
            halves = np.column_stack([w[:-1], (w[:-1] + w[1:]) / 2])
            w = np.vstack([halves.reshape(-1, w.shape[1]), w[-1:]])
        longest = float(np.max(np.linalg.norm(np.diff(w, axis=0), axis=1)))
        m_check = max(1, int(np.ceil(GROWTH * longest / check_spacing)))
        prob = _Problem(start, len(w), cost_rate, clearance,
                        lambda p: -np.asarray(goal_signed_distance(p), float) - GOAL_MARGIN,
                        v_max, margin, samples_per_segment, m_check)
        prob.max_length = m_check * check_spacing
        prob.min_length = min(float(min_length),
                              float(np.min(np.linalg.norm(np.diff(w, axis=0), axis=1))))
        if clearance is not None:
            prob.keep = np.flatnonzero(np.asarray(clearance(prob.check_points(w)), float)
                                       < NEAR)
        bounds = list(zip(np.tile(lo_a, len(w) - 1), np.tile(hi_a, len(w) - 1), strict=True))
        z0 = w[1:].reshape(-1)
        step = _progress(prob.fun, f"round {r + 1} of {rounds} ({len(w)} waypoints)")
        # imported here: scipy.optimize takes about 1 s to import, and a run whose oracle
        # is cached never optimises a path
        from scipy.optimize import minimize

        for _ in range(2):
            res = minimize(prob.fun, z0, jac=prob.jac, method="SLSQP", bounds=bounds,
                           constraints=[{"type": "ineq", "fun": prob.cons,
                                         "jac": prob.cons_jac}],
                           options={"maxiter": int(max_iter), "ftol": FTOL}, callback=step)
            iterations += int(res.nit)
            z = np.clip(res.x, np.tile(lo_a, len(w) - 1), np.tile(hi_a, len(w) - 1))
            if clearance is None:
                break
            every = np.asarray(clearance(prob.check_points(prob.waypoints(z))), float)
            if np.all(every[np.setdiff1d(np.arange(len(every)), prob.keep)]
                      >= prob.margin):
                break
            prob.keep = np.arange(len(every))  # a left-out point came near: all of them
        w = prob.waypoints(z)
        if not np.all(prob.cons(z) >= -FEASIBILITY_TOL):
            if r > 0:  # a finer round that failed: the last round's solution stands
                w = previous
                break
            return OptimisedPath(w, prob.fun(z), False, iterations, tuple(history))
        cost, feasible, previous = prob.fun(z), True, w
        history.append((len(w), cost))
    return OptimisedPath(w, cost, feasible, iterations, tuple(history))
