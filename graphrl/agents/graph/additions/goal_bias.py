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


# how often a node proposes the goal state (`agent.goal_bias_repeat`)
REPEATS = ("every_step", "once", "until_missed", "until_repeated")


def _move_key(node: int | None, start: np.ndarray) -> tuple[int | None, bytes]:
    """A goal-bias move's identity: its node and the exact state it starts from."""
    return node, np.asarray(start, dtype=float).tobytes()


class GoalBias:
    def __init__(self, prior: Prior, repeat: str = "every_step") -> None:
        assert prior.goal_known, "goal bias needs a known goal region"
        assert repeat in REPEATS, repeat
        self.prior = prior
        self.repeat = repeat
        self.proposed = 0  # candidates proposed so far
        self._done: set[int] = set()  # nodes that propose no more
        self._missed_from: set[tuple[int, bytes]] = set()  # until_repeated: (node, start)
        self._goal_distance: dict[bytes, float] = {}      # see _distance
        self._goal_state: dict[bytes, np.ndarray] = {}    # see _nearest_goal_state

    def candidates(self, here: np.ndarray, t_max: float, node: int | None = None,
                   start: np.ndarray | None = None) -> np.ndarray | None:
        """The goal state to propose from `here` (1, d), or None when the goal is out of reach.

        The proposal is a function of `here` alone, so by default (`every_step`) a node
        proposes the same state at every step there. Where the straight move to the goal
        is blocked part way, that proposal keeps the best exit value (a goal state's σ
        looks only at goal nodes, and there are none yet) and is tried again and again
        (arm, a start in the gap: 900 s of the same 0.5 s move; README, Figure 5). `once`:
        a node proposes it the first time only; `until_missed`: until a move from the node
        to a goal state missed it (`missed`); `until_repeated`: not from a state `start`
        (where the agent is, up to δ from the node) from which that move missed before. The
        world is deterministic, so the same move from the same state ends where it ended
        (arm, Fig. 5's seed 0: about 200 such tries from one node, out and back along the
        same two states, in 4 episodes); from another state near the node a retry can pass
        a corner where the last one stopped, so only the exact repetition is dropped.
        """
        reach = t_max * self.prior.v_max
        if node in self._done:
            return None
        if (self.repeat == "until_repeated" and start is not None
                and _move_key(node, start) in self._missed_from):
            return None
        key = np.asarray(here, dtype=float).tobytes()
        if self._distance(here, key) > reach:
            return None
        near = self._nearest_goal_state(here, key)
        self.proposed += 1
        if self.repeat == "once" and node is not None:
            self._done.add(node)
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

    def missed(self, node: int, target: np.ndarray, reached: np.ndarray,
               start: np.ndarray | None = None) -> None:
        """A move from `start` at `node` to `target` ended at `reached`: if it was a move to
        a goal state that missed, `until_missed` stops proposing from that node, and
        `until_repeated` from that state."""
        if self.repeat not in ("until_missed", "until_repeated"):
            return
        if (not bool(self.prior.in_goal(target))
                or float(self.prior.distance(reached, target)) <= self.prior.controller.delta):
            return
        if self.repeat == "until_missed":
            self._done.add(node)
        elif start is not None:
            self._missed_from.add(_move_key(node, start))
