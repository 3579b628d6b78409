"""§4.1 sample_new_node: candidates x̃ = f̂(x, u) around the current node.

An execution time t is drawn uniformly in [t_min, t_max] and a constant action u uniformly
in U (the ball of radius v_max); the prior's local model f̂ then gives the state reached.

Both functions run in compiled code where the prior is the plain `Prior` (its f̂, box and
metric). The draws stay numpy's (the same calls in the same order); the compiled code does
the same float operations in the same order as the numpy definitions (`*_reference`,
tested equal).
"""

from __future__ import annotations

import numpy as np
from numba import njit

from graphrl.tasks.base import Prior
from graphrl.tasks.norms import axis_norms


def _plain(prior: Prior) -> bool:
    # a Prior subclass may bring its own f̂, box or metric: then numpy's definition runs
    cls = type(prior)
    return (cls.local_model is Prior.local_model and cls.in_box is Prior.in_box
            and cls.distance is Prior.distance)


def sample_new_node(prior: Prior, rng: np.random.Generator, here: np.ndarray, n: int,
                    t_lo: float, t_hi: float) -> np.ndarray:
    """n candidates f̂(here, u) held for t, u uniform in U, t uniform in [t_lo, t_hi]."""
    if prior.dim == 2 and _plain(prior):
        # in 2-D the ball's radius is v_max * sqrt(uniform), which numpy computes as sqrt
        # (its fast path for the power 0.5); other powers call pow, whose SIMD versions
        # differ between machines, so they stay with numpy
        t = rng.uniform(min(t_lo, t_hi), max(t_lo, t_hi), n)
        direction = rng.normal(size=(n, 2))
        radius = rng.uniform(size=n)
        return _sample_2d(np.asarray(here, dtype=float), t, direction, radius,
                          float(prior.v_max))
    return sample_new_node_reference(prior, rng, here, n, t_lo, t_hi)


def sample_new_node_reference(prior: Prior, rng: np.random.Generator, here: np.ndarray,
                              n: int, t_lo: float, t_hi: float) -> np.ndarray:
    """`sample_new_node` in plain numpy: the definition."""
    d = prior.dim
    t = rng.uniform(min(t_lo, t_hi), max(t_lo, t_hi), n)
    direction = rng.normal(size=(n, d))
    direction /= axis_norms(direction, axis=1, keepdims=True)
    speed = prior.v_max * rng.uniform(size=n) ** (1.0 / d)  # uniform in the ball
    return prior.local_model(here, direction * speed[:, None], t)


@njit(cache=True)
def _sample_2d(here, t, direction, radius, v_max):
    out = np.empty((len(t), 2))
    for i in range(len(t)):
        norm = np.sqrt(direction[i, 0] * direction[i, 0] + direction[i, 1] * direction[i, 1])
        speed = v_max * np.sqrt(radius[i])
        for j in range(2):
            out[i, j] = here[j] + ((direction[i, j] / norm) * speed) * t[i]
    return out


def admissible(prior: Prior, here: np.ndarray, candidates: np.ndarray) -> np.ndarray:
    """Which candidates can become new states: inside the box (part of the prior), and
    farther than δ from `here`, as a target within δ of x is x itself for the controller."""
    if _plain(prior) and candidates.ndim == 2 and candidates.shape[1] < 8:
        return _admissible(np.ascontiguousarray(candidates, dtype=float),
                           np.asarray(here, dtype=float), prior.lo.astype(float),
                           prior.hi.astype(float), float(prior.controller.delta))
    return admissible_reference(prior, here, candidates)


def admissible_reference(prior: Prior, here: np.ndarray, candidates: np.ndarray) -> np.ndarray:
    """`admissible` in plain numpy: the definition."""
    keep = prior.in_box(candidates)
    keep &= prior.distance(candidates, here) > prior.controller.delta
    return keep


@njit(cache=True)
def _admissible(candidates, here, lo, hi, delta):
    # the distance's sum of squares is added up coordinate by coordinate, as numpy's
    # reduction of fewer than 8 numbers does
    m, d = candidates.shape
    keep = np.empty(m, dtype=np.bool_)
    for i in range(m):
        inside = True
        s = 0.0
        for j in range(d):
            c = candidates[i, j]
            if not (c >= lo[j] and c <= hi[j]):
                inside = False
            diff = c - here[j]
            s = diff * diff if j == 0 else s + diff * diff
        keep[i] = inside and np.sqrt(s) > delta
    return keep
