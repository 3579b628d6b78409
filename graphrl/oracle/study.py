"""Grid-refinement study of fast marching in a sub-box around the optimal corridor.

Fast marching on the whole joint box cannot go finer than about 0.02 rad on this machine.
The optimal route of a reaching task uses a small part of the box, so the study solves
the eikonal equation only in a box around a known near-optimal path (padded on every
side), on successively finer grids of equal spacing on all axes. The box's faces are
walls: the value is the optimum among the paths that stay inside, which is the optimum if
the optimal path does not touch a face (checked: the grid path's distance to the faces).
With a constant spacing ratio, the last three values give an observed order of
convergence and a Richardson extrapolation; the extrapolation means something only where
the order is steady.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from typing import Any

import numpy as np

from graphrl.oracle.fmm import interpolate, solve_near_start
from graphrl.oracle.path import descend
from graphrl.oracle.progress import NODE_SECONDS_OBSTACLES, duration, log


def corridor_box(path: np.ndarray, lo: np.ndarray, hi: np.ndarray,
                 pad: float) -> tuple[np.ndarray, np.ndarray]:
    """The path's bounding box, padded by `pad` on every side, within [lo, hi]."""
    return (np.maximum(np.min(path, axis=0) - pad, lo),
            np.minimum(np.max(path, axis=0) + pad, hi))


def grid_for_spacing(lo: np.ndarray, hi: np.ndarray,
                     h: float) -> tuple[np.ndarray, tuple[int, ...]]:
    """Nodes `lo + h * i` on every axis: the upper corner (returned) is the first node at
    or above `hi`, so the spacing is exactly `h` on all axes."""
    shape = tuple(int(np.ceil((b - a) / h - 1e-9)) + 1 for a, b in zip(lo, hi, strict=True))
    return lo + h * (np.asarray(shape) - 1), shape


def subbox_study(task: Any, path: np.ndarray, spacings: Sequence[float],
                 pad: float = 0.2, bound: float | None = None) -> list[dict[str, Any]]:
    """Fast marching in the padded box around `path` at each grid spacing (coarse to fine).
    `bound`: an estimate of the start's time (the path's), to march the first grid in a
    band (`solve_near_start`); each finer grid takes the one before it as its estimate.

    Rows: spacing, grid shape, -T(start) as a return, the grid path's smallest distance to
    a face of the sub-box that is not a joint limit, and the wall time.
    """
    prior = task.prior
    lo, hi = corridor_box(path, prior.lo, prior.hi, pad)
    _announce(lo, hi, spacings)
    rows = []
    for h in spacings:
        top, shape = grid_for_spacing(lo, hi, float(h))
        low = np.where(top > prior.hi, np.maximum(prior.lo, lo - (top - hi)), lo)
        top = low + float(h) * (np.asarray(shape) - 1)
        t0 = time.perf_counter()
        # marched in a band: the first grid's from the path's time, each finer grid's from
        # the grid before it (the values are the whole march's either way)
        T, axes = solve_near_start(task.cost_rate, prior.goal.signed_distance, low, top,
                                   shape, task.blocked, prior.start,
                                   -rows[-1]["return"] if rows else bound)
        value = interpolate(T, axes, prior.start)
        grid_path = descend(T, axes, prior.start)
        inner = [(k, a) for k, a in enumerate(low) if a > prior.lo[k] + 1e-12]
        inner += [(k, b) for k, b in enumerate(top) if b < prior.hi[k] - 1e-12]
        wall = min((float(np.min(np.abs(grid_path[:, k] - v))) for k, v in inner),
                   default=float("inf"))
        rows.append({"spacing": float(h), "shape": list(shape), "return": -value,
                     "box_lo": low.tolist(), "box_hi": top.tolist(),
                     "path_to_box_face": wall, "seconds": time.perf_counter() - t0})
        log.info("oracle: corridor grid %d of %d (h = %g, %s) solved in %.1f s", len(rows),
                 len(spacings), h, "x".join(map(str, shape)), rows[-1]["seconds"])
        del T, axes
    return rows


def _announce(lo: np.ndarray, hi: np.ndarray, spacings: Sequence[float]) -> None:
    """The corridor grids' size and expected time, now that their box is known."""
    nodes = sum(int(np.prod(grid_for_spacing(lo, hi, float(h))[1])) for h in spacings)
    log.info("oracle: %d corridor grids, %.1f M nodes in all, expected about %s", len(spacings),
             nodes / 1e6, duration(nodes * NODE_SECONDS_OBSTACLES))


def richardson(spacings: Sequence[float], values: Sequence[float]) -> dict[str, float]:
    """Observed order and extrapolated value from the last three (equal-ratio) grids."""
    if len(values) < 3:
        return {}
    (h1, h2, h3), (v1, v2, v3) = spacings[-3:], values[-3:]
    r = h1 / h2
    if not np.isclose(h2 / h3, r, rtol=1e-3) or (v1 - v2) * (v2 - v3) <= 0:
        return {"ratio": float(r)}
    order = float(np.log((v1 - v2) / (v2 - v3)) / np.log(r))
    return {"ratio": float(r), "order": order,
            "extrapolated": float(v3 + (v3 - v2) / (r ** order - 1.0))}
