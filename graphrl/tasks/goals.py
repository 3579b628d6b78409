"""Goal regions: the agent may test membership and measure distance, nothing else."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from graphrl.params import ConfigError, one_of
from graphrl.tasks.norms import axis_norms


class GoalRegion:
    """A region of the state space; both methods take points of shape (..., d)."""

    def contains(self, x: np.ndarray) -> np.ndarray:
        raise NotImplementedError

    def distance(self, x: np.ndarray) -> np.ndarray:
        """Euclidean distance to the region (0 inside)."""
        return np.maximum(self.signed_distance(x), 0.0)

    def signed_distance(self, x: np.ndarray) -> np.ndarray:
        """Negative inside; used by the oracle's fast marching as its zero level set."""
        raise NotImplementedError

    def nearest_point(self, x: np.ndarray, margin: float = 1e-6) -> np.ndarray:
        """The closest goal state to each x, `margin` inside the region."""
        raise NotImplementedError


@dataclass(frozen=True)
class HalfPlane(GoalRegion):
    """{x : a·x >= b}."""

    a: np.ndarray
    b: float

    def __post_init__(self) -> None:
        # the normal as floats and its length, once: V̂ asks for distances at every step
        a = np.asarray(self.a, dtype=float)
        object.__setattr__(self, "_a", a)
        object.__setattr__(self, "_norm", np.linalg.norm(a))

    def signed_distance(self, x: np.ndarray) -> np.ndarray:
        return (self.b - np.asarray(x) @ self._a) / self._norm

    def contains(self, x: np.ndarray) -> np.ndarray:
        return np.asarray(x) @ self._a >= self.b

    def nearest_point(self, x: np.ndarray, margin: float = 1e-6) -> np.ndarray:
        a = np.asarray(self.a, dtype=float)
        unit = a / np.linalg.norm(a)
        step = np.maximum(self.signed_distance(x) + margin, 0.0)
        return np.asarray(x, float) + step[..., None] * unit


@dataclass(frozen=True)
class Box(GoalRegion):
    lo: np.ndarray
    hi: np.ndarray

    def signed_distance(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        lo, hi = np.asarray(self.lo, float), np.asarray(self.hi, float)
        centre, half = (lo + hi) / 2, (hi - lo) / 2
        q = np.abs(x - centre) - half
        outside = np.linalg.norm(np.maximum(q, 0.0), axis=-1)
        inside = np.minimum(np.max(q, axis=-1), 0.0)
        return outside + inside

    def contains(self, x: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        return np.all((x >= self.lo) & (x <= self.hi), axis=-1)

    def nearest_point(self, x: np.ndarray, margin: float = 1e-6) -> np.ndarray:
        lo, hi = np.asarray(self.lo, float), np.asarray(self.hi, float)
        m = np.minimum(margin, (hi - lo) / 2)
        return np.clip(np.asarray(x, float), lo + m, hi - m)


@dataclass(frozen=True)
class Disk(GoalRegion):
    center: np.ndarray
    radius: float

    def signed_distance(self, x: np.ndarray) -> np.ndarray:
        return axis_norms(np.asarray(x, float) - self.center) - self.radius

    def contains(self, x: np.ndarray) -> np.ndarray:
        return self.signed_distance(x) <= 0.0

    def nearest_point(self, x: np.ndarray, margin: float = 1e-6) -> np.ndarray:
        x = np.asarray(x, float)
        off = x - self.center
        norm = axis_norms(off, keepdims=True)
        r = max(self.radius - margin, 0.0)
        scale = np.where(norm > r, r / np.maximum(norm, 1e-300), 1.0)
        return self.center + off * scale


@dataclass(frozen=True)
class GoalParams:
    """A goal region in a config: a half-plane a·x >= b, a box [lo, hi], or a disk."""

    kind: str
    a: list[float] | None = None
    b: float | None = None
    lo: list[float] | None = None
    hi: list[float] | None = None
    center: list[float] | None = None
    radius: float | None = None

    KEYS = {"halfplane": ("a", "b"), "box": ("lo", "hi"), "disk": ("center", "radius")}

    def __post_init__(self) -> None:
        one_of(self, "kind", tuple(self.KEYS))
        need = self.KEYS[self.kind]
        for key in need:
            if getattr(self, key) is None:
                raise ConfigError(key, f" is missing: a {self.kind} goal needs "
                                       f"{' and '.join(need)}")
        for key in sum(self.KEYS.values(), ()):
            if key not in need:
                # `task.goal={kind: disk, ...}` merges into the preset's half-plane: the keys
                # of the other kinds are what the goal replaced, so they are dropped here
                object.__setattr__(self, key, None)

    def region(self, dim: int) -> GoalRegion:
        def vec(key: str) -> np.ndarray:
            v = np.asarray(getattr(self, key), dtype=float)
            if v.shape != (dim,) or not np.all(np.isfinite(v)):
                raise ConfigError(key, f"={v.tolist()} must be a list of {dim} finite numbers")
            return v

        if self.kind == "halfplane":
            a = vec("a")
            if not np.any(a):
                raise ConfigError("a", f"={a.tolist()} must not be the zero vector")
            return HalfPlane(a=a, b=float(self.b))
        if self.kind == "box":
            lo, hi = vec("lo"), vec("hi")
            if np.any(lo > hi):
                raise ConfigError("", f"lo={lo.tolist()} must be <= hi={hi.tolist()} in every axis")
            return Box(lo=lo, hi=hi)
        if not (np.isfinite(self.radius) and self.radius > 0):
            raise ConfigError("radius", f"={self.radius} is out of range: must be > 0")
        return Disk(center=vec("center"), radius=float(self.radius))
