"""Hidden worlds for tests: parts of the environment that no prior describes."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from graphrl.tasks.puddle import PuddleWorld


@dataclass(kw_only=True)
class HiddenWallWorld(PuddleWorld):
    """A puddle world with no puddles and a wall at x = 0.8 that the prior knows nothing
    about."""

    lo: np.ndarray = field(default_factory=lambda: np.zeros(2))
    hi: np.ndarray = field(default_factory=lambda: np.ones(2))
    puddles: tuple = ()
    penalty: float = 0.0
    combine: str = "max"

    def advance(self, x, u, taus):
        path = super().advance(x, u, taus)
        path[:, 0] = np.minimum(path[:, 0], 0.8)
        return path
