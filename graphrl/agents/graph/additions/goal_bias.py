"""Addition to §4.1: goal bias (as in RRT).

Once the known goal region is within one longest step, the nearest goal state is proposed
besides the random candidates, so a small goal is not missed by chance.
"""

from __future__ import annotations

import numpy as np

from graphrl.tasks.base import Prior

# On the goal's doorstep (its nearest state within δ of x, so the target would be x itself)
# the proposal is pushed this many δ deep into the region.
GOAL_DOORSTEP_MARGIN = 2.0


class GoalBias:
    def __init__(self, prior: Prior, once: bool = False) -> None:
        assert prior.goal_known, "goal bias needs a known goal region"
        self.prior = prior
        self.once = once
        self.proposed = 0  # candidates proposed so far
        self._proposed_from: set[int] = set()  # nodes it has proposed from (with `once`)

    def candidates(self, here: np.ndarray, t_max: float,
                   node: int | None = None) -> np.ndarray | None:
        """The goal state to propose from `here` (1, d), or None when the goal is out of reach.

        The proposal is a function of `here` alone. With `once`, node `node` gets it only
        the first time: otherwise, where the straight move to the goal is blocked part way,
        it is proposed again at every step, keeps the best exit value (a goal state's σ
        looks only at goal nodes, and there are none yet) and is tried again and again
        (arm, start in the gap: 900 s of the same 0.5 s move, README "Figure 5").
        """
        prior, delta = self.prior, self.prior.controller.delta
        reach = t_max * prior.v_max
        if self.once and node in self._proposed_from:
            return None
        if float(prior.goal.distance(here)) > reach:
            return None
        near = prior.goal.nearest_point(here)
        if float(prior.distance(near, here)) <= delta:
            near = prior.goal.nearest_point(here, margin=GOAL_DOORSTEP_MARGIN * delta)
        self.proposed += 1
        if self.once and node is not None:
            self._proposed_from.add(node)
        return near[None]
