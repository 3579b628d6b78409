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
from graphrl.agents.baselines.ps_kernels import NEXT, PREV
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
        # predecessors the neighbour structure alone would not find. A doubly linked list
        # of action codes p * A + a per next cell (the goal state's included), so the
        # compiled sweep can walk it: extra_head[s] is the first code (-1: none), extra_link
        # rows ps_kernels.NEXT/PREV the neighbours in the list. A code is in the list of
        # next[p, a] iff that is not neighbour[p, a] (`_move` keeps it so)
        self.extra_head = np.full(grid.n_cells + 1, -1, dtype=np.int64)
        self.extra_link = np.full((2, nb.size), -1, dtype=np.int64)
        # the codes c * A + a with n[c, a] > 0, in the order first tried: n never returns to
        # 0, so sorted they are np.nonzero(n) without scanning every (c, a) at each table
        self._tried: list[int] = []

    @property
    def n_tried(self) -> int:
        return len(self._tried)

    def observe(self, c: int, a: int, nxt: int, reward: float, duration: float) -> None:
        if self.n[c, a] == 0:
            self._tried.append(c * self.grid.n_actions + a)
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
        structural = int(self.grid.neighbour[c, a])
        if old != structural:
            self._unlink(code, old)
        self.next[c, a] = new
        if new != structural:
            self._link(code, new)

    def _link(self, code: int, s: int) -> None:
        first = int(self.extra_head[s])
        self.extra_link[NEXT, code], self.extra_link[PREV, code] = first, -1
        if first >= 0:
            self.extra_link[PREV, first] = code
        self.extra_head[s] = code

    def _unlink(self, code: int, s: int) -> None:
        after, before = (int(i) for i in self.extra_link[:, code])
        if before >= 0:
            self.extra_link[NEXT, before] = after
        else:
            self.extra_head[s] = after
        if after >= 0:
            self.extra_link[PREV, after] = before
        self.extra_link[:, code] = -1

    def extra_codes(self, s: int) -> list[int]:
        """The codes p * A + a of the tried (p, a) that lead to s off their neighbour."""
        codes, code = [], int(self.extra_head[s])
        while code >= 0:
            codes.append(code)
            code = int(self.extra_link[NEXT, code])
        return codes

    def predecessors(self, s: int) -> np.ndarray:
        """Cells with an action whose (predicted or observed) next cell is s (the sweep
        enumerates them in compiled code, ps_kernels.sweep; this is for inspection)."""
        g = self.grid
        cand = g.neighbour[s, g.opposite]  # the cell that action a would bring to s
        ok = cand >= 0
        acts = np.arange(g.n_actions)
        ok[ok] = self.next[cand[ok], acts[ok]] == s
        extra = np.array(self.extra_codes(s), dtype=np.int64) // g.n_actions
        return np.concatenate([cand[ok], extra])

    def table(self) -> pa.Table:
        """The tried entries (what was learned); untried ones are the prior's prediction."""
        c, a = np.divmod(np.sort(np.array(self._tried, dtype=np.int64)), self.grid.n_actions)
        nxt = self.next[c, a]
        return arrow.table({
            "cell": c.astype(np.int64), "action": a.astype(np.int64),
            "next_cell": np.where(nxt == self.terminal, GOAL_CELL, nxt).astype(np.int64),
            "reward": self.reward[c, a].astype(np.float64),
            "duration": self.duration[c, a].astype(np.float64),
            "n": self.n[c, a].astype(np.int64),
        })
