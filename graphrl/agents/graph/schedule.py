"""Parameter schedules over training episodes (N_t, t_min, t_max, θexp_min, θσ)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Schedule:
    """Moves from `start` to `end` over the first `episodes` episodes, then stays at `end`.

    `exponential` interpolates geometrically (equal ratios per episode), which suits
    quantities that set a length scale or a density; `linear` interpolates arithmetically.
    """

    start: float
    end: float
    episodes: int = 1
    kind: str = "exponential"

    def __post_init__(self) -> None:
        if self.kind not in ("exponential", "linear"):
            raise ValueError(f"schedule kind={self.kind!r} is not one of: exponential, linear")
        if self.episodes < 1:
            raise ValueError(f"schedule episodes={self.episodes} must be >= 1")
        if self.kind == "exponential" and (self.start <= 0) != (self.end <= 0):
            raise ValueError(f"exponential schedule needs start={self.start} and "
                             f"end={self.end} of the same sign")

    def __call__(self, episode: int) -> float:
        frac = min(max(episode, 0) / self.episodes, 1.0)
        if self.kind == "linear" or self.start == self.end or self.start == 0:
            return float(self.start + (self.end - self.start) * frac)
        return float(self.start * (self.end / self.start) ** frac)

    @classmethod
    def constant(cls, value: float) -> Schedule:
        return cls(start=value, end=value)


def as_schedule(value: float | dict) -> Schedule:
    if isinstance(value, Schedule):
        return value
    if isinstance(value, (int, float, np.floating)):
        return Schedule.constant(float(value))
    return Schedule(**dict(value))
