"""A uniform grid over the state box, and the 3^d - 1 neighbour directions.

Shared by prioritized sweeping (cells and their neighbour actions) and the TD agent (its
headings are the same directions, normalised).
"""

from __future__ import annotations

import itertools

import numpy as np


def neighbour_offsets(dim: int) -> np.ndarray:
    """All offsets in {-1, 0, 1}^d except 0, shape (3^d - 1, d), in a fixed order."""
    offsets = [o for o in itertools.product((-1, 0, 1), repeat=dim) if any(o)]
    return np.asarray(offsets, dtype=np.int64)


def headings(dim: int) -> np.ndarray:
    """The neighbour offsets as unit vectors: axis directions and (normalised) diagonals."""
    off = neighbour_offsets(dim).astype(float)
    return off / np.linalg.norm(off, axis=1, keepdims=True)


class UniformGrid:
    """`cells_per_axis`^d equal cells over [lo, hi]; cells are numbered in C order."""

    def __init__(self, lo: np.ndarray, hi: np.ndarray, cells_per_axis: int) -> None:
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        self.dim = len(self.lo)
        self.n_axis = int(cells_per_axis)
        self.shape = (self.n_axis,) * self.dim
        self.n_cells = self.n_axis ** self.dim
        self.width = (self.hi - self.lo) / self.n_axis
        grid_idx = np.indices(self.shape).reshape(self.dim, -1).T  # (n_cells, d), C order
        self.index = grid_idx
        self.centres = self.lo + (grid_idx + 0.5) * self.width
        self.offsets = neighbour_offsets(self.dim)
        self.n_actions = len(self.offsets)
        # opposite[a]: the action whose offset is -offsets[a] (to walk edges backwards)
        code = {tuple(o): i for i, o in enumerate(self.offsets.tolist())}
        self.opposite = np.array([code[tuple((-o).tolist())] for o in self.offsets])
        # neighbour[c, a]: the cell that action a from cell c aims at, -1 outside the box
        nb = grid_idx[:, None, :] + self.offsets[None, :, :]
        inside = np.all((nb >= 0) & (nb < self.n_axis), axis=-1)
        flat = np.ravel_multi_index(tuple(np.clip(nb, 0, self.n_axis - 1).transpose(2, 0, 1)),
                                    self.shape)
        self.neighbour = np.where(inside, flat, -1).astype(np.int64)

    def cell_of(self, x: np.ndarray) -> int:
        """The cell containing x (states on the box boundary belong to the edge cells)."""
        i = np.floor((np.asarray(x, dtype=float) - self.lo) / self.width).astype(np.int64)
        i = np.clip(i, 0, self.n_axis - 1)
        return int(np.ravel_multi_index(tuple(i), self.shape))
