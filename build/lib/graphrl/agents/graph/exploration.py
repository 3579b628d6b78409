"""Exploration scores by local Gaussian-process regression, and the exploration queue Q."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

NODE, EDGE = 0, 1


@dataclass(frozen=True)
class GPPrediction:
    mean: np.ndarray  # posterior mean of the value, (m,)
    var: np.ndarray   # posterior variance (kernel amplitude 1), (m,)


def se_kernel(sq_dist: np.ndarray, beta: float) -> np.ndarray:
    """k(x, x') = exp(-d(x, x')² / (2β²))."""
    return np.exp(-sq_dist / (2.0 * beta * beta))


def local_gp(query: np.ndarray, train_x: np.ndarray, train_y: np.ndarray,
             prior_query: np.ndarray, prior_train: np.ndarray, beta: float,
             noise: float) -> GPPrediction:
    """GP posterior at m query points, each from its own k training points (batched).

    query (m, d); train_x (m, k, d); train_y, prior_train (m, k); prior_query (m,).
    The prior mean is the optimistic estimate V̂, so far from the training points the
    prediction returns to V̂ and the variance to 1.
    """
    diff = train_x[:, :, None, :] - train_x[:, None, :, :]
    gram = se_kernel(np.einsum("mijd,mijd->mij", diff, diff), beta)
    gram += noise * np.eye(train_x.shape[1])
    k_star = se_kernel(np.sum((train_x - query[:, None, :]) ** 2, axis=-1), beta)
    rhs = np.stack([train_y - prior_train, k_star], axis=-1)
    sol = np.linalg.solve(gram, rhs)  # (m, k, 2)
    mean = prior_query + np.einsum("mk,mk->m", k_star, sol[..., 0])
    var = 1.0 - np.einsum("mk,mk->m", k_star, sol[..., 1])
    return GPPrediction(mean=mean, var=np.maximum(var, 0.0))


def shortcut_points(a: np.ndarray, m: np.ndarray, b: np.ndarray,
                    fraction: np.ndarray) -> np.ndarray:
    """Points from m towards its projection on the segment a-b, `fraction` (k,) of the way.

    a, m, b are consecutive waypoints (d,); fraction 1 is on the chord that skips m.
    """
    ab = b - a
    denom = float(ab @ ab)
    s = 0.0 if denom == 0.0 else float(np.clip((m - a) @ ab / denom, 0.0, 1.0))
    foot = a + s * ab
    return m + fraction[:, None] * (foot - m)


class ExplorationQueue:
    """Q: exploration nodes and exploration edges, ranked by their score σ.

    Stored as flat arrays rather than a heap: the agent needs σ_max, the set of items within
    θσ of it, and the items near a point, each a vectorised scan over a few thousand entries.
    An item's `exit_value` is the reward of its virtual terminal edge from `parent`.
    """

    def __init__(self, dim: int, capacity: int = 4096) -> None:
        self.dim = dim
        self.n = 0
        self.kind = np.zeros(capacity, dtype=np.int8)
        self.parent = np.zeros(capacity, dtype=np.int64)
        self.edge = np.full(capacity, -1, dtype=np.int64)
        self.pos = np.zeros((capacity, dim))
        self.sigma = np.zeros(capacity)
        self.exit_value = np.zeros(capacity)
        self.active = np.zeros(capacity, dtype=bool)
        self.by_parent: dict[int, list[int]] = {}

    def _grow(self, extra: int) -> None:
        need = self.n + extra
        if need <= len(self.kind):
            return
        size = max(need, 2 * len(self.kind))
        for name in ("kind", "parent", "edge", "sigma", "exit_value", "active"):
            old = getattr(self, name)
            new = np.zeros(size, dtype=old.dtype) if name != "edge" else np.full(size, -1)
            new[: self.n] = old[: self.n]
            setattr(self, name, new)
        pos = np.zeros((size, self.dim))
        pos[: self.n] = self.pos[: self.n]
        self.pos = pos

    def push(self, kind: int, parent: int, pos: np.ndarray, sigma: np.ndarray,
             exit_value: np.ndarray, edge: np.ndarray | None = None) -> np.ndarray:
        m = len(sigma)
        self._grow(m)
        ids = np.arange(self.n, self.n + m)
        self.kind[ids] = kind
        self.parent[ids] = parent
        self.pos[ids] = pos
        self.sigma[ids] = sigma
        self.exit_value[ids] = exit_value
        self.edge[ids] = -1 if edge is None else edge
        self.active[ids] = True
        self.by_parent.setdefault(parent, []).extend(ids.tolist())
        self.n += m
        return ids

    def deactivate(self, ids: np.ndarray) -> set[int]:
        """Drop items from Q; returns the parents whose exits change."""
        ids = np.asarray(ids, dtype=np.int64)
        ids = ids[self.active[ids]]
        self.active[ids] = False
        return set(self.parent[ids].tolist())

    def active_ids(self) -> np.ndarray:
        return np.flatnonzero(self.active[: self.n])

    def sigma_max(self) -> float:
        ids = self.active_ids()
        return float(self.sigma[ids].max()) if len(ids) else -np.inf

    def node_items_near(self, x: np.ndarray, radius: float) -> np.ndarray:
        ids = self.active_ids()
        ids = ids[self.kind[ids] == NODE]
        d2 = np.sum((self.pos[ids] - x) ** 2, axis=1)
        return ids[d2 <= radius * radius]

    def best_exit(self, parent: int, mask: np.ndarray | None = None) -> tuple[float | None, int]:
        """Best exit value among the parent's active items (optionally within `mask`)."""
        items = np.asarray(self.by_parent.get(parent, ()), dtype=np.int64)
        if len(items):
            items = items[self.active[items]]
            self.by_parent[parent] = items.tolist()  # prune consumed items as we go
            if mask is not None:
                items = items[mask[items]]
        if not len(items):
            return None, -1
        best = items[np.argmax(self.exit_value[items])]
        return float(self.exit_value[best]), int(best)
