"""Greedy choice among action values, uniformly random among ties.

Shared by prioritized sweeping and Sarsa(λ): both start with many exactly equal values
(optimistic V̂ on a symmetric grid, all-zero weights), and always taking the first of
them would bias exploration towards one direction.
"""

from __future__ import annotations

import numpy as np

# relative tolerance under which two action values count as tied: values reached by
# different sums of the same rewards differ by rounding only
TIE = 1e-12


def greedy_random_tie(q: np.ndarray, rng: np.random.Generator) -> int:
    """Index of the largest q (random among ties; no draw when the best is unique)."""
    best = q.max()
    ties = np.flatnonzero(q >= best - TIE * (1.0 + abs(best)))
    return int(ties[0] if len(ties) == 1 else ties[rng.integers(len(ties))])
