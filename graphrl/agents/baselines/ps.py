"""Prioritized sweeping (Moore & Atkeson 1993) on a uniform grid: the paper's PS baseline.

The state maps to its grid cell; an action steers with the local controller to the centre
of one of the 3^d - 1 neighbouring cells (neighbours outside the box are not actions). The
agent learns a deterministic tabular model (`GridModel`) and keeps undiscounted values
V(cell) of the return to the goal. After every real step the cell just left is backed up
first, then the highest-priority cells, at most `k_backups` backups in all; a backup that
changes V(s) by more than `theta` promotes every predecessor of s with that change as its
priority (the model is deterministic, so P(s | p, a) = 1).

Optimism drives exploration: an untried action keeps the prior's prediction (it arrives in
its neighbour after -distance/v_max) and V starts at V̂ = prior.optimistic_value at the
cell centres, an upper bound on the return-to-go. Terminal handling: a cell whose centre
lies in the goal region has value 0 and is never backed up (only used when the goal is
known: with an unknown goal the agent may only test states it visited); and every
observed transition that ended inside the goal region leads to an absorbing goal state of
value 0, so a boundary cell whose centre is outside the goal becomes "one step from the
goal" as soon as such a step has been seen.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

import numpy as np
import pyarrow as pa

from graphrl import arrow
from graphrl.agents.baselines import ps_kernels
from graphrl.agents.baselines.ps_model import GOAL_CELL, GridModel
from graphrl.agents.common.arrival import ArrivalTracker
from graphrl.agents.common.grid import UniformGrid
from graphrl.agents.common.shortest_paths import cost_to_terminal, edge_cost, reverse_csr
from graphrl.agents.common.stats import EpisodeStats, EpisodeTally
from graphrl.agents.common.ties import greedy_random_tie
from graphrl.params import at_least, in_range
from graphrl.tasks.base import EnvironmentInterface, Prior


@dataclass(frozen=True)
class PSParams:
    """Values and reasons: graphrl/conf/agent/ps_*.yaml (this is also their schema)."""

    name: str             # the curve's label
    cells_per_axis: int
    k_backups: int        # backups per real step, the experienced cell's included
    theta: float          # smallest |ΔV| that promotes predecessors
    epsilon: float        # ε-greedy; 0: exploration by optimism alone
    kind: str = "ps"

    def __post_init__(self) -> None:
        at_least(self, "cells_per_axis", 2)
        at_least(self, "k_backups", 1)
        at_least(self, "theta", 0.0)
        in_range(self, "epsilon", 0.0, 1.0)


class _Queue:
    """Max-priority queue over cells, one live entry per cell (lazy deletion).

    A heapq of (-priority, cell) tuples kept as two arrays, `key` and `cell` (the first
    `size` entries), so the compiled sweep (ps_kernels) can push and pop in place; the
    arrays double when full, and the sweep hands back the grown ones.
    """

    def __init__(self, n: int) -> None:
        self.prio = np.zeros(n)
        self.key = np.zeros(max(n, 1))
        self.cell = np.zeros(max(n, 1), dtype=np.int64)
        self.size = 0

    @property
    def heap(self) -> list[tuple[float, int]]:
        """The (-priority, cell) entries in heap order, stale ones included."""
        n = self.size
        return list(zip(self.key[:n].tolist(), self.cell[:n].tolist(), strict=True))

    def pop(self) -> int | None:
        c, self.size = ps_kernels.pop(self.prio, self.key, self.cell, self.size)
        return None if c < 0 else int(c)

    def __len__(self) -> int:
        return int(np.count_nonzero(self.prio))


class PrioritizedSweepingAgent:
    name = "ps"

    def __init__(self, prior: Prior, params: PSParams, rng: np.random.Generator) -> None:
        self.prior, self.p, self.rng = prior, params, rng
        self.grid = UniformGrid(prior.lo, prior.hi, params.cells_per_axis)
        self.model = GridModel(self.grid, prior.v_max)
        n = self.grid.n_cells
        self.goal_cell = (np.asarray(prior.in_goal(self.grid.centres), dtype=bool)
                          if prior.goal_known else np.zeros(n, dtype=bool))
        self.fixed = np.append(self.goal_cell, True)  # values never backed up (last: goal)
        self.V = np.append(np.asarray(prior.optimistic_value(self.grid.centres), float), 0.0)
        self.V[:n][self.goal_cell] = 0.0
        self.queue = _Queue(n + 1)
        self.episode = 0
        self.training_time = 0.0
        self.n_backups = 0

    # values ------------------------------------------------------------------------------
    def q_values(self, c: int) -> np.ndarray:
        """R(c, a) + V(next(c, a)) for every action; -inf for actions leaving the box."""
        m = self.model
        q = m.reward[c] + self.V[np.where(m.valid[c], m.next[c], 0)]
        return np.where(m.valid[c], q, -np.inf)

    def sweep(self, c: int) -> None:
        """Back up the cell just experienced first, then up to k - 1 queued cells; a backup
        that changes V(s) by more than theta queues the predecessors of s with that change.
        Compiled (ps_kernels.sweep): the loop was most of a fine grid's run time."""
        q, m, g = self.queue, self.model, self.grid
        q.key, q.cell, q.size, done = ps_kernels.sweep(
            c, self.p.k_backups, float(self.p.theta), self.V, self.fixed, m.next, m.reward,
            m.valid, g.neighbour, g.opposite, m.extra_head, m.extra_link, q.prio, q.key,
            q.cell, q.size)
        self.n_backups += int(done)

    def choose(self, c: int) -> int:
        """Greedy on the model (random among exact ties), ε-random otherwise."""
        q = self.q_values(c)
        valid = np.flatnonzero(np.isfinite(q))
        if self.p.epsilon > 0 and self.rng.random() < self.p.epsilon:
            return int(valid[self.rng.integers(len(valid))])
        return int(valid[greedy_random_tie(q[valid], self.rng)])

    # the episode -------------------------------------------------------------------------
    def train_episode(self, env: EnvironmentInterface, max_episode_time: float,
                      time_left: float) -> EpisodeStats:
        state = env.reset()
        tracker = cell_tracker(self.grid, self.prior.controller.delta)
        tally = EpisodeTally()
        while (not bool(self.prior.in_goal(state)) and tally.duration < max_episode_time
               and tally.duration < time_left):
            c = tracker.where(state)
            a = self.choose(c)
            target_cell = int(self.grid.neighbour[c, a])
            tracker.aim(target_cell)
            tr = env.execute(self.prior.controller, self.grid.centres[target_cell])
            state = tr.state
            nxt = self.model.terminal if bool(self.prior.in_goal(state)) else tracker.where(state)
            self.model.observe(c, a, nxt, tr.reward, tr.duration)
            self.sweep(c)
            tally.add(tr)
        self.episode += 1
        self.training_time += tally.duration
        return tally.stats(self.prior.in_goal(state))

    # outputs -----------------------------------------------------------------------------
    def greedy_policy(self) -> PSGreedyPolicy:
        return policy_from_tables({"ps_model": self.model.table()}, self.prior, self.p)

    def size(self) -> tuple[int, int]:
        return self.grid.n_cells, self.model.n_tried

    def tables(self) -> dict[str, pa.Table]:
        model = self.model.table()
        known = policy_from_tables({"ps_model": model}, self.prior, self.p).values
        n = self.grid.n_cells
        values = {"cell": np.arange(n, dtype=np.int64)}
        for k in range(self.grid.dim):
            values[f"x{k}"] = self.grid.centres[:, k].copy()
        values.update(goal_cell=self.goal_cell.copy(), value=self.V[:n].copy(),
                      value_known=known[:n].copy())
        return {"ps_model": model, "ps_values": arrow.table(values)}


class PSGreedyPolicy:
    """Greedy on the learned model over TRIED actions only: the best known return to the
    goal region (Dijkstra over observed transitions, the goal state as the only terminal),
    and at each cell the tried action maximising R + V_known(next) (first action on ties).
    Returns None where no tried action leads to the goal (the evaluation then waits)."""

    def __init__(self, grid: UniformGrid, model: pa.Table, prior: Prior) -> None:
        self.grid, self.prior = grid, prior
        n, A = grid.n_cells, grid.n_actions
        cell = arrow.values(model["cell"])
        act = arrow.values(model["action"])
        nxt = arrow.values(model["next_cell"])
        nxt = np.where(nxt == GOAL_CELL, n, nxt)
        reward = arrow.values(model["reward"])
        self.next = np.full((n, A), -1, dtype=np.int64)
        self.reward = np.full((n, A), -np.inf)
        self.next[cell, act] = nxt
        self.reward[cell, act] = reward
        self.values = self._known_values(cell, nxt, reward, n)
        self.tracker = cell_tracker(grid, prior.controller.delta)

    @staticmethod
    def _known_values(cell: np.ndarray, nxt: np.ndarray, reward: np.ndarray,
                      n: int) -> np.ndarray:
        """Best known return to the goal from each cell; index n is the goal state."""
        keep = nxt != cell  # a step that stayed in its cell never helps
        src, dst = cell[keep], nxt[keep]
        cost = edge_cost(reward[keep])
        # csr_matrix sums duplicate (src, dst) pairs: keep the cheapest action per pair
        order = np.lexsort((cost, dst, src))
        src, dst, cost = src[order], dst[order], cost[order]
        first = np.ones(len(src), dtype=bool)
        first[1:] = (src[1:] != src[:-1]) | (dst[1:] != dst[:-1])
        reverse = reverse_csr(src[first], dst[first], cost[first], n + 1)
        values = -cost_to_terminal(reverse, n)
        values[n] = 0.0  # +0, not the -0 of -dist
        return values

    def reset(self) -> None:
        self.tracker.aim(None)

    def act(self, state: np.ndarray) -> np.ndarray | None:
        c = self.tracker.where(state)
        nxt = self.next[c]
        ok = (nxt >= 0) & (nxt != c)
        q = np.where(ok, self.reward[c] + self.values[np.where(ok, nxt, 0)], -np.inf)
        a = int(np.argmax(q))
        if not np.isfinite(q[a]):
            self.tracker.aim(None)
            return None
        target = int(self.grid.neighbour[c, a])
        self.tracker.aim(target)
        return self.grid.centres[target]


def cell_tracker(grid: UniformGrid, delta: float) -> ArrivalTracker:
    """The agent's cell: the centre it steered to when it arrived within δ of it (with δ
    above half a cell width that state can lie in the cell before), else the containing
    cell."""
    return ArrivalTracker(grid.centres, delta, grid.cell_of)


def policy_from_tables(tables: dict[str, pa.Table], prior: Prior,
                       params: PSParams) -> PSGreedyPolicy:
    """Rebuild the greedy policy from the saved model (the grid follows from the prior)."""
    lo, hi = (np.asarray(b, dtype=float) for b in (prior.lo, prior.hi))
    grid = _shared_grid(lo.tobytes(), hi.tobytes(), int(params.cells_per_axis))
    return PSGreedyPolicy(grid, tables["ps_model"], prior)


@functools.lru_cache(maxsize=4)
def _shared_grid(lo: bytes, hi: bytes, cells_per_axis: int) -> UniformGrid:
    # every evaluation builds a policy, and a fine grid takes tens of ms to build; the grid
    # is a function of the box's exact bits and the cell count only, and read-only here so
    # no policy can change it under another
    grid = UniformGrid(np.frombuffer(lo), np.frombuffer(hi), cells_per_axis)
    for value in vars(grid).values():
        if isinstance(value, np.ndarray):
            value.setflags(write=False)
    return grid
