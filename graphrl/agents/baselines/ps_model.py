"""The learned deterministic tabular model of prioritized sweeping on a uniform grid.

Action a in cell c means "steer with the local controller to the centre of neighbour
cell c + offset[a]". Every valid (c, a) starts as the prior's prediction: it arrives in
that neighbour after -dist(centres)/v_max reward (an optimistic guess, as c(x) >= 1).
Observations overwrite the prediction: the next cell is the last observed one, and the
reward and duration are the running mean over consecutive observations of that outcome.
Why the mean: the agent enters a cell at different positions (the start state, blocked
arrivals, the δ arrival tolerance), so observed rewards of one (cell, action) scatter a
little; their mean is the deterministic model's least-squares estimate, where the last
observation would make values jitter and re-prioritise forever. A changed outcome (e.g.
now blocked, or now reaching the goal) restarts the mean, as the old rewards belong to a
different transition.
"""

from __future__ import annotations

import numpy as np
import pyarrow as pa

from graphrl import arrow
from graphrl.agents.common.grid import UniformGrid

GOAL_CELL = -1  # `next_cell` in the saved table: the transition ended in the goal region


class GridModel:
    """next[c, a], reward[c, a], duration[c, a], n[c, a]; index n_cells is the goal state."""

    def __init__(self, grid: UniformGrid, v_max: float) -> None:
        self.grid = grid
        self.terminal = grid.n_cells  # absorbing "in the goal region" state
        nb = grid.neighbour
        self.valid = nb >= 0
        safe = np.where(self.valid, nb, 0)
        dist = np.linalg.norm(grid.centres[safe] - grid.centres[:, None, :], axis=-1)
        self.next = nb.copy()
        self.reward = np.where(self.valid, -dist / v_max, -np.inf)
        self.duration = np.where(self.valid, dist / v_max, np.inf)
        self.n = np.zeros(nb.shape, dtype=np.int64)
        # tried (p, a) whose next cell is not the structural neighbour, keyed by next cell:
        # predecessors the neighbour structure alone would not find
        self._extra: dict[int, set[int]] = {}

    @property
    def n_tried(self) -> int:
        return int(np.count_nonzero(self.n))

    def observe(self, c: int, a: int, nxt: int, reward: float, duration: float) -> None:
        old = int(self.next[c, a])
        if old != nxt or self.n[c, a] == 0:
            self.n[c, a] = 0
            self.reward[c, a] = 0.0
            self.duration[c, a] = 0.0
            self._move(c, a, old, nxt)
        self.n[c, a] += 1
        k = self.n[c, a]
        self.reward[c, a] += (reward - self.reward[c, a]) / k
        self.duration[c, a] += (duration - self.duration[c, a]) / k

    def _move(self, c: int, a: int, old: int, new: int) -> None:
        code = c * self.grid.n_actions + a
        self._extra.get(old, set()).discard(code)
        self.next[c, a] = new
        if new != self.grid.neighbour[c, a]:
            self._extra.setdefault(new, set()).add(code)

    def predecessors(self, s: int) -> np.ndarray:
        """Cells with an action whose (predicted or observed) next cell is s."""
        g = self.grid
        cand = g.neighbour[s, g.opposite]  # the cell that action a would bring to s
        ok = cand >= 0
        acts = np.arange(g.n_actions)
        ok[ok] = self.next[cand[ok], acts[ok]] == s
        preds = cand[ok]
        extra = self._extra.get(s)
        if extra:
            preds = np.concatenate([preds, np.fromiter(extra, np.int64) // g.n_actions])
        return preds

    def table(self) -> pa.Table:
        """The tried entries (what was learned); untried ones are the prior's prediction."""
        c, a = np.nonzero(self.n)
        nxt = self.next[c, a]
        return arrow.table({
            "cell": c.astype(np.int64), "action": a.astype(np.int64),
            "next_cell": np.where(nxt == self.terminal, GOAL_CELL, nxt).astype(np.int64),
            "reward": self.reward[c, a].astype(np.float64),
            "duration": self.duration[c, a].astype(np.float64),
            "n": self.n[c, a].astype(np.int64),
        })
