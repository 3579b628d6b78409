"""Tile coding (CMAC) over the state box: several offset grid tilings.

Each tiling is a grid of `tiles_per_axis` tiles per axis, shifted by a fraction of a tile
and given one extra tile per axis so the shifted grid still covers the box. Offsets follow
the asymmetric displacement vector (1, 3, 5, ...) recommended by Sutton & Barto (2018,
Sec. 9.5.4): tiling t is shifted by t * (2k + 1) / n_tilings tile widths (mod 1) along axis
k, which avoids the diagonal artefacts of shifting every axis by the same amount.
"""

from __future__ import annotations

import numpy as np


class TileCoder:
    def __init__(self, lo: np.ndarray, hi: np.ndarray, n_tilings: int,
                 tiles_per_axis: int) -> None:
        self.lo = np.asarray(lo, dtype=float)
        self.hi = np.asarray(hi, dtype=float)
        self.dim = len(self.lo)
        self.n_tilings = int(n_tilings)
        self.tiles_per_axis = int(tiles_per_axis)
        self.side = self.tiles_per_axis + 1  # tiles per axis of one (shifted) tiling
        self.per_tiling = self.side ** self.dim
        self.n_features = self.n_tilings * self.per_tiling
        self.width = (self.hi - self.lo) / self.tiles_per_axis
        t = np.arange(self.n_tilings)[:, None]
        k = np.arange(self.dim)[None, :]
        # (n_tilings, d) shift in tile widths, in [0, 1)
        self.shift = (t * (2 * k + 1) / self.n_tilings) % 1.0
        self._strides = self.side ** np.arange(self.dim - 1, -1, -1)
        self._base = np.arange(self.n_tilings) * self.per_tiling

    def tiles(self, x: np.ndarray) -> np.ndarray:
        """Indices of the n_tilings active tiles of one state, shape (n_tilings,)."""
        u = (np.asarray(x, dtype=float) - self.lo) / self.width  # position in tile widths
        # shifting the grid back by s tile widths == moving the point forward by s
        idx = np.floor(u[None, :] + self.shift).astype(np.int64)
        idx = np.clip(idx, 0, self.side - 1)  # states on (or, clipped, beyond) the box edge
        return self._base + idx @ self._strides
