"""Addition to §4.1: goal bias (as in RRT).

Once the known goal region is within one longest step, the nearest goal state is proposed
besides the random candidates, so a small goal is not missed by chance.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from graphrl.agents.graph.hooks import Addition
from graphrl.tasks.base import Prior

# On the goal's doorstep (its nearest state within δ of x, so the target would be x itself)
# the proposal is pushed this many δ deep into the region.
GOAL_DOORSTEP_MARGIN = 2.0


class GoalBias(Addition):
    def __init__(self, prior: Prior) -> None:
        assert prior.goal_known, "goal bias needs a known goal region"
        self.prior = prior
        self.proposed = 0  # candidates proposed so far
        self._goal_distance: dict[bytes, float] = {}      # see _distance
        self._goal_state: dict[bytes, np.ndarray] = {}    # see _nearest_goal_state

    @classmethod
    def build(cls, agent: Any, params: Any) -> Addition:
        # with an unknown goal there is nothing to propose: the paper's sampling
        return cls(agent.prior) if agent.prior.goal_known else Addition()

    def extra_candidates(self, x: int, here: np.ndarray, t_max: float,
                         start: np.ndarray) -> np.ndarray | None:
        return self.candidates(here, t_max)

    def candidates(self, here: np.ndarray, t_max: float) -> np.ndarray | None:
        """The goal state to propose from `here` (1, d), or None when the goal is out of reach.

        The proposal is a function of `here` alone, so a node proposes the same state at
        every step there.
        """
        reach = t_max * self.prior.v_max
        key = np.asarray(here, dtype=float).tobytes()
        if self._distance(here, key) > reach:
            return None
        near = self._nearest_goal_state(here, key)
        self.proposed += 1
        return near[None]

    # Both are functions of `here` alone, kept per state: the agent proposes from the same
    # nodes step after step, and on the arm each answer is a nearest-neighbour query of the
    # goal's boundary sample.
    def _distance(self, here: np.ndarray, key: bytes) -> float:
        d = self._goal_distance.get(key)
        if d is None:
            d = self._goal_distance[key] = float(self.prior.goal.distance(here))
        return d

    def _nearest_goal_state(self, here: np.ndarray, key: bytes) -> np.ndarray:
        near = self._goal_state.get(key)
        if near is None:
            prior, delta = self.prior, self.prior.controller.delta
            near = prior.goal.nearest_point(here)
            if float(prior.distance(near, here)) <= delta:
                near = prior.goal.nearest_point(here, margin=GOAL_DOORSTEP_MARGIN * delta)
            self._goal_state[key] = near
        return near.copy()
