"""Vector norms with numpy's exact arithmetic, without ``np.linalg.norm``'s per-call cost
(the world steps and the agent call them tens of thousands of times per run)."""

from __future__ import annotations

import math

import numpy as np
from numba import njit


def vector_norm(v: np.ndarray) -> float:
    """``np.linalg.norm(v)`` of a 1-D float vector, without its per-call overhead.

    numpy computes it as ``sqrt(v.dot(v))`` (a BLAS dot); so does this.
    """
    return math.sqrt(v.dot(v))


def axis_norms(v: np.ndarray, axis: int = -1, keepdims: bool = False) -> np.ndarray:
    """``np.linalg.norm(v, axis=axis, keepdims=keepdims)`` of a real array, without its
    per-call overhead: numpy computes it as this very expression (sqrt of the reduced sum of
    squares), so the floats are the same."""
    v = np.asarray(v, dtype=float)
    return np.sqrt(np.add.reduce(v * v, axis=axis, keepdims=keepdims))


def row_norms(v: np.ndarray) -> np.ndarray | np.float64:
    """``np.linalg.norm(v, axis=-1)`` of a float array: sqrt of the sum of squares along the
    last axis. A 1-D vector's sum is added up coordinate by coordinate in Python floats,
    the order numpy's reduction of fewer than 8 numbers uses. Rows of two coordinates go
    to compiled code: a sum of two squares has one order only."""
    if v.ndim == 1 and len(v) < 8:
        s = -0.0
        for c in v.tolist():
            s += c * c
        return np.float64(math.sqrt(s))
    if v.ndim == 2 and v.shape[1] == 2 and v.dtype == np.float64:
        return _row_norms_2(v)
    return axis_norms(v)


@njit(cache=True)
def _row_norms_2(v):
    out = np.empty(v.shape[0])
    for i in range(v.shape[0]):
        out[i] = np.sqrt(v[i, 0] * v[i, 0] + v[i, 1] * v[i, 1])
    return out
