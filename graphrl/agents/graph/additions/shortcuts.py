"""Addition to §4.1: path shortcut candidates.

Random steps from the best path's nodes refine the path only by chance, and late in
training they are short. From p_i = x, the straight chord to p_{i+2} (or to the nearest
goal state once p_{i+1} is a goal node) is the shortcut a smoother path would take. Points
a random fraction of the way from p_{i+1} towards that chord are scored by σ like any
candidate, so the agent visits them only when they promise a better return; where the
chord cuts into an obstacle, the shorter fractions still approach its edge.

With `new_states`, a candidate must also lie farther than δ from every node. Line 20 makes
a state within δ of a node that node, so visiting such a candidate adds nothing: it only
re-walks an edge to a known node. On the maze 95 % of the shortcut visits ended so
(`benchmarks/exploration_time.py`), as the path's neighbourhood fills with nodes. Up to
`NEW_STATE_DRAWS` fractions are drawn per candidate, and the first new states kept.
"""

from __future__ import annotations

import numpy as np

from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.graph.planners import GraphPlanners
from graphrl.tasks.base import Prior

# fractions drawn per candidate when a candidate must be a new state
NEW_STATE_DRAWS = 8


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


class ShortcutCandidates:
    def __init__(self, prior: Prior, rng: np.random.Generator, graph: StateGraph,
                 planners: GraphPlanners, n: int, span: int, new_states: bool = False) -> None:
        self.prior, self.rng, self.graph, self.planners = prior, rng, graph, planners
        self.n = n          # candidates per visit of a best-path node
        self.span = span    # the chord p_i -> p_{i+k} skips up to this many nodes
        self.new_states = new_states  # only candidates farther than δ from every node
        self.proposed = 0   # candidates proposed so far

    def candidates(self, x: int) -> np.ndarray:
        """Candidates between x's successor on the best path and the chord that skips it.

        A shortcut lies next to the node it would replace, so its variance is low by
        construction: the caller exempts these from the var_σ test of line 8.
        """
        none = np.zeros((0, self.prior.dim))
        path = self.planners.best_path()
        where = np.flatnonzero(path[:-1] == x)
        if not len(where):
            return none
        i = int(where[0])
        pos = self.graph.positions
        a, m = pos[path[i]], pos[path[i + 1]]
        if i + 2 < len(path):
            # span 2 draws nothing, so its candidates are the same as before the switch
            k = 2 if self.span == 2 else int(self.rng.integers(2, self.span + 1))
            b = pos[path[min(i + k, len(path) - 1)]]
        elif self.prior.goal_known:
            b = self.prior.goal.nearest_point(a)
        else:
            return none
        draws = self.n * (NEW_STATE_DRAWS if self.new_states else 1)
        pts = shortcut_points(a, m, b, self.rng.uniform(size=draws))
        delta = self.prior.controller.delta
        # within δ of a or of m a point is a state the path already has
        keep = (self.prior.in_box(pts) & (self.prior.distance(pts, a) > delta)
                & (self.prior.distance(pts, m) > delta))
        if self.new_states:
            # ... and within δ of any node, a state the graph already has (line 20)
            nearest, _ = self.graph.k_nearest(pts, 1)
            keep &= nearest[:, 0] > delta
        pts = pts[keep][: self.n]
        self.proposed += len(pts)
        return pts
