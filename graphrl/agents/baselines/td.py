"""Sarsa(λ) with tile coding: the TD reference the paper mentions (Sec. 5.1).

On-policy Sarsa(λ), the method of Sutton (1996) on the puddle world, with replacing
traces (the traces of the other actions in the active tiles are cleared, as there):
Q(x, a) = Σ_tiles w[tile, a], one weight per tile and action, step size α / n_tilings per
weight. The actions are the 3^d - 1 headings (axis directions and normalised diagonals):
action a steers the local controller to x + heading_a · v_max · dt, so in free space one
step is a fixed control duration dt; a target outside the box is allowed (the wall clips
the motion, and the controller then runs to its timeout, exactly as in the evaluation).
Undiscounted and episodic with the rewards as observed; the weights start at 0, which is
optimistic because every return is negative, so an ε of 0 still explores. An episode cut
off by the time limit is not terminal: the last update bootstraps from Q(x', a').
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyarrow as pa

from graphrl import arrow
from graphrl.agents.baselines.tiles import TileCoder
from graphrl.agents.common.grid import headings
from graphrl.agents.common.stats import EpisodeStats, EpisodeTally
from graphrl.agents.common.ties import greedy_random_tie
from graphrl.params import at_least, in_range, positive
from graphrl.tasks.base import EnvironmentInterface, Prior


@dataclass(frozen=True)
class TDParams:
    """Values and reasons: graphrl/conf/agent/td.yaml (this is also its schema)."""

    name: str            # the curve's label
    n_tilings: int
    tiles_per_axis: int
    alpha: float         # step size of the whole estimate; α / n_tilings per weight
    lam: float           # λ of the eligibility traces
    epsilon: float
    dt: float            # control duration of one step in free space (s)
    kind: str = "td"

    def __post_init__(self) -> None:
        at_least(self, "n_tilings", 1)
        at_least(self, "tiles_per_axis", 1)
        in_range(self, "alpha", 0.0, 1.0, lo_open=True)
        in_range(self, "lam", 0.0, 1.0)
        in_range(self, "epsilon", 0.0, 1.0)
        positive(self, "dt")


class SarsaLambdaAgent:
    name = "td"

    def __init__(self, prior: Prior, params: TDParams, rng: np.random.Generator) -> None:
        self.prior, self.p, self.rng = prior, params, rng
        self.coder = TileCoder(prior.lo, prior.hi, params.n_tilings, params.tiles_per_axis)
        self.headings = headings(prior.dim)
        self.n_actions = len(self.headings)
        self.w = np.zeros((self.coder.n_features, self.n_actions))
        self.step_size = params.alpha / params.n_tilings
        self.episode = 0
        self.training_time = 0.0

    def target(self, state: np.ndarray, a: int) -> np.ndarray:
        return state + self.headings[a] * (self.prior.v_max * self.p.dt)

    def choose(self, q: np.ndarray) -> int:
        """ε-greedy, random among exact ties (with w = 0 everything ties at first)."""
        if self.p.epsilon > 0 and self.rng.random() < self.p.epsilon:
            return int(self.rng.integers(self.n_actions))
        return greedy_random_tie(q, self.rng)

    def train_episode(self, env: EnvironmentInterface, max_episode_time: float,
                      time_left: float) -> EpisodeStats:
        state = env.reset()
        trace = np.zeros_like(self.w)
        tiles = self.coder.tiles(state)
        q = self.w[tiles].sum(axis=0)
        a = self.choose(q)
        tally = EpisodeTally()
        while (not bool(self.prior.in_goal(state)) and tally.duration < max_episode_time
               and tally.duration < time_left):
            tr = env.execute(self.prior.controller, self.target(state, a))
            tally.add(tr)
            error = tr.reward - q[a]
            trace[tiles] = 0.0  # replacing traces, other actions of these tiles cleared
            trace[tiles, a] = 1.0
            state = tr.state
            if bool(self.prior.in_goal(state)):  # terminal: Q = 0 beyond the goal
                self.w += self.step_size * error * trace
                break
            tiles = self.coder.tiles(state)
            q_next = self.w[tiles].sum(axis=0)
            a_next = self.choose(q_next)
            error += q_next[a_next]
            self.w += self.step_size * error * trace
            trace *= self.p.lam  # γ = 1
            # Q of the next state under the updated weights: the next error is against it
            q = self.w[tiles].sum(axis=0)
            a = a_next
        self.episode += 1
        self.training_time += tally.duration
        return tally.stats(self.prior.in_goal(state))

    # outputs -----------------------------------------------------------------------------
    def greedy_policy(self) -> TDGreedyPolicy:
        return TDGreedyPolicy(self.coder, self.headings, self.w.copy(), self.prior, self.p.dt)

    def size(self) -> tuple[int, int]:
        return self.coder.n_features, int(np.count_nonzero(self.w))

    def tables(self) -> dict[str, pa.Table]:
        cols = {"tile": np.arange(self.coder.n_features, dtype=np.int64)}
        cols.update({f"q{a}": self.w[:, a].copy() for a in range(self.n_actions)})
        return {"td_weights": arrow.table(cols)}


class TDGreedyPolicy:
    """argmax_a Q(x, a) (first action on ties), steering to x + heading · v_max · dt."""

    def __init__(self, coder: TileCoder, heads: np.ndarray, w: np.ndarray, prior: Prior,
                 dt: float) -> None:
        self.coder, self.headings, self.w, self.prior, self.dt = coder, heads, w, prior, dt

    def reset(self) -> None:
        pass

    def act(self, state: np.ndarray) -> np.ndarray:
        q = self.w[self.coder.tiles(state)].sum(axis=0)
        a = int(np.argmax(q))
        return state + self.headings[a] * (self.prior.v_max * self.dt)


def policy_from_tables(tables: dict[str, pa.Table], prior: Prior,
                       params: TDParams) -> TDGreedyPolicy:
    coder = TileCoder(prior.lo, prior.hi, params.n_tilings, params.tiles_per_axis)
    heads = headings(prior.dim)
    t = tables["td_weights"]
    w = np.column_stack([arrow.values(t[f"q{a}"]) for a in range(len(heads))])
    if w.shape[0] != coder.n_features:
        raise ValueError(f"td_weights has {w.shape[0]} tiles, the tile coder {coder.n_features}")
    return TDGreedyPolicy(coder, heads, w, prior, params.dt)
