"""scipy's cKDTree, imported at first use.

Importing scipy.spatial takes about a fifth of a second, and most runs never build a tree:
the graph's nearest-node scans run in compiled code and defer to a tree only at a near-tie
(graphrl/agents/common/neighbours.py).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from scipy.spatial import cKDTree


def kd_tree(points: np.ndarray, **kwargs) -> cKDTree:
    from scipy.spatial import cKDTree

    return cKDTree(points, **kwargs)
