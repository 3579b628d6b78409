"""Which discrete state (node, cell) the agent is at, given where it steered.

Arriving within δ of the state it steered to counts as being there: the local controller
stops once within δ of its target, as the graph agent treats nodes. Otherwise the agent is
at the state `locate` gives (the nearest node, the containing cell). Why not always
`locate`: a state δ short of its target can lie nearer another node (or, with δ above half
a cell width, in the cell before it), and steering again to a target already within δ
would take no time at all.

Used by the greedy graph policy and by prioritized sweeping (training and its greedy
policy).
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

Metric = Callable[[np.ndarray, np.ndarray], float]


def euclidean(a: np.ndarray, b: np.ndarray) -> float:
    """|a - b| of two single states (the norm of a 1-d vector: a dot product)."""
    return float(np.linalg.norm(a - b))


class ArrivalTracker:
    """`aim(i)` before each step, `where(state)` after it; `aim(None)`: no target."""

    def __init__(self, points: np.ndarray, delta: float, locate: Callable[[np.ndarray], int],
                 distance: Metric = euclidean) -> None:
        # `distance` is the caller's metric, kept as it was: the two ways numpy computes a
        # Euclidean norm (1-d dot product, or a sum along an axis) can differ in the last
        # bit, and a state exactly δ away decides which node the agent is at
        self.points, self.delta, self.locate, self.distance = points, delta, locate, distance
        self.expected: int | None = None

    def aim(self, i: int | None) -> None:
        self.expected = i

    def where(self, state: np.ndarray) -> int:
        e = self.expected
        if e is not None and self.distance(state, self.points[e]) <= self.delta:
            return e
        return self.locate(state)
