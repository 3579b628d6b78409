"""A feasible near-optimal path from the fast-marching solution, refined in continuous space.

Where obstacles exclude grid nodes, fast marching sees them as staircases, so the passage
between two obstacles is narrower on the grid than in the world and T converges only at
first order. The oracle therefore also follows T down from the start to the goal, and
refines that path as a polyline in the continuous space: waypoints move (random local
moves, accepted only when every segment stays collision-free, checked at `resolution`,
and the path integral of the cost falls). The refined path is executable, so its return
is achievable: a certified lower bound on the optimal return, whose value does not depend
on the grid it started from once the refinement has converged.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from graphrl.oracle.fmm import PointFn
from graphrl.oracle.progress import Every

# `refine`'s move sizes: every `ADAPT_EVERY` sweeps, the step shrinks by `SHRINK` when
# fewer than `MIN_ACCEPT_RATE` of the proposals were accepted (moves that large mostly
# overshoot; the step then stops at `min_step`)
ADAPT_EVERY = 100
MIN_ACCEPT_RATE = 0.05
SHRINK = 0.7
# a string-pull move is mostly the pull towards the neighbours' midpoint; the Gaussian
# move is scaled down to this fraction of the step, as a little jitter on top
PULL_JITTER = 0.1
# a move must lower the cost by more than this: a change of rounding size is no gain
MIN_GAIN = 1e-12


def descend(T: np.ndarray, axes: Sequence[np.ndarray], start: np.ndarray) -> np.ndarray:
    """Grid path of steepest descent of T from the node nearest `start` to T = 0."""
    shape = np.array(T.shape)
    steps = np.array([o for o in np.ndindex(*(3,) * T.ndim) if any(c != 1 for c in o)]) - 1
    length = np.linalg.norm(steps * np.array([a[1] - a[0] for a in axes]), axis=1)
    here = np.array([int(np.argmin(np.abs(a - s))) for a, s in zip(axes, start, strict=True)])
    if not np.isfinite(T[tuple(here)]):
        # the start's nearest node may be blocked: take the best finite neighbour
        nb = np.clip(here + steps, 0, shape - 1)
        vals = T[tuple(nb.T)]
        if not np.any(np.isfinite(vals)):
            raise ValueError("no finite value next to the start")
        here = nb[int(np.argmin(vals))]
    path = [here]
    while T[tuple(here)] > 0:
        nb = here + steps
        ok = np.all((nb >= 0) & (nb < shape), axis=1)
        # steepest descent: largest drop per unit length
        slope = np.full(len(steps), -np.inf)
        slope[ok] = (T[tuple(here)] - T[tuple(nb[ok].T)]) / length[ok]
        best = int(np.argmax(slope))
        if not slope[best] > 0:
            break
        here = nb[best]
        path.append(here)
    return np.array([[axes[k][i[k]] for k in range(T.ndim)] for i in path])


def _segment_points(a: np.ndarray, b: np.ndarray, resolution: float) -> tuple[np.ndarray, ...]:
    """Points along each segment a[i]-b[i] at most `resolution` apart: (pts, seg id, dt)."""
    length = np.linalg.norm(b - a, axis=1)
    n = np.maximum(1, np.ceil(length / resolution).astype(int))
    seg = np.repeat(np.arange(len(a)), n + 1)
    # np.linspace(0, 1, k + 1) of every segment at once, bit for bit: j * (1 / k), the
    # last point exactly 1 (a loop of linspace calls took most of a route's refinement)
    first = np.cumsum(n + 1) - (n + 1)
    frac = (np.arange(len(seg)) - first[seg]).astype(float) * (1.0 / n)[seg]
    frac[first + n] = 1.0
    pts = a[seg] + frac[:, None] * (b - a)[seg]
    return pts, seg, length / n


def segment_costs(a: np.ndarray, b: np.ndarray, cost_rate: PointFn, blocked: PointFn | None,
                  v_max: float, resolution: float) -> np.ndarray:
    """∫ c dt along each straight segment at full speed (trapezoid); inf where it collides."""
    pts, seg, step = _segment_points(a, b, resolution)
    c = np.asarray(cost_rate(pts), dtype=float)
    if blocked is not None:
        c = np.where(np.asarray(blocked(pts), dtype=bool), np.inf, c)
    pair = (c[1:] + c[:-1]) / 2
    same = seg[1:] == seg[:-1]
    total = np.bincount(seg[1:][same], weights=pair[same], minlength=len(a))
    inf = np.bincount(seg[1:][same], weights=~np.isfinite(pair[same]), minlength=len(a)) > 0
    return np.where(inf, np.inf, total * step / v_max)


def refine(path: np.ndarray, cost_rate: PointFn, blocked: PointFn | None,
           in_goal: PointFn, lo: np.ndarray, hi: np.ndarray, v_max: float,
           rng: np.random.Generator, sweeps: int = 4000, resolution: float = 0.002,
           step: float = 0.05, min_step: float = 1e-4) -> tuple[np.ndarray, float]:
    """Locally optimal polyline near `path`: (waypoints, its time-integrated cost).

    Random local moves of the waypoints (Gaussian, or a pull towards the neighbours'
    midpoint that tightens the path like a string), accepted when the moved segments stay
    collision-free and in the box, the last waypoint stays in the goal, and the cost falls.
    Odd and even waypoints move alternately, so each batch touches disjoint segments; the
    first waypoint (the start) is fixed. The step shrinks when few moves are accepted.
    """
    w = np.array(path, dtype=float)
    if len(w) < 3:
        w = np.linspace(w[0], w[-1], 3)
    n = len(w)
    cost = segment_costs(w[:-1], w[1:], cost_rate, blocked, v_max, resolution)
    if not np.all(np.isfinite(cost)):
        raise ValueError("the initial path collides")
    accepted = 0
    progress = Every()
    for sweep in range(sweeps):
        progress("oracle: refining, sweep %d of %d, cost %.5f", sweep, sweeps,
                 float(np.sum(cost)))
        idx = np.arange(1 + sweep % 2, n, 2)
        inner = idx < n - 1
        move = rng.normal(0.0, step, (len(idx), w.shape[1]))
        if sweep % 4 >= 2:  # two Gaussian sweeps (odd, even waypoints), then two pulls
            nxt = w[np.minimum(idx + 1, n - 1)]
            move = (PULL_JITTER * move
                    + rng.uniform(0, 1, (len(idx), 1)) * ((w[idx - 1] + nxt) / 2 - w[idx]))
        prop = np.clip(w[idx] + move, lo, hi)
        left = segment_costs(w[idx - 1], prop, cost_rate, blocked, v_max, resolution)
        right = np.zeros(len(idx))
        right[inner] = segment_costs(prop[inner], w[idx[inner] + 1], cost_rate, blocked, v_max,
                                     resolution)
        before = cost[idx - 1] + np.where(inner, cost[np.minimum(idx, n - 2)], 0.0)
        better = left + right < before - MIN_GAIN
        if not inner[-1] and better[-1]:
            better[-1] = bool(in_goal(prop[-1:])[0])
        take = idx[better]
        w[take] = prop[better]
        cost[take - 1] = left[better]
        cost[idx[better & inner]] = right[better & inner]
        accepted += int(np.sum(better))
        if sweep % ADAPT_EVERY == ADAPT_EVERY - 1:
            if accepted < MIN_ACCEPT_RATE * ADAPT_EVERY * len(idx):
                step = max(step * SHRINK, min_step)
            accepted = 0
    return w, float(np.sum(cost))


def resample(path: np.ndarray, spacing: float) -> np.ndarray:
    """Points along the polyline at most `spacing` apart (the path's own corners kept)."""
    a, b = path[:-1], path[1:]
    n = np.maximum(1, np.ceil(np.linalg.norm(b - a, axis=1) / spacing).astype(int))
    parts = [a[i] + np.linspace(0, 1, k, endpoint=False)[:, None] * (b[i] - a[i])
             for i, k in enumerate(n)]
    return np.vstack([*parts, path[-1:]])
