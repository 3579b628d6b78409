"""The one interface every addition (`additions/`) implements: hooks into Algorithm 1.

Each hook's default is what the paper does, so an addition overrides only the hooks it
changes, and `Additions()` with nothing composed is Algorithm 1 itself. The paper's
modules (planners, exploration, insertion) and the agent's loop call the hooks through
an `Additions`, which applies the composed ones in their fixed order.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np


@dataclass(frozen=True)
class MoveOutcome:
    """What line 15 reported for a move from node x towards `target` (§4.5)."""

    node: int             # x
    origin: np.ndarray    # x's position
    start: np.ndarray     # the true state the move started from (within δ of x)
    target: np.ndarray
    reached: np.ndarray   # x̂'
    blocked: bool         # it ended within δ of x: the controller could not move at all
    short: bool           # it ended farther than δ from its target


class Addition:
    """Hooks into Algorithm 1; every default is the paper's behaviour."""

    # §4.4/§4.6: an episode ends at a goal node, so nothing explores out of one
    ends_at_goal: bool = False

    @classmethod
    def build(cls, agent: Any, params: Any) -> Addition:
        """The addition for `agent` (its graph, queue, planners and scorer exist) with its
        parameters (a `Switch` for one without keys)."""
        return cls()

    # line 2 --------------------------------------------------------------------------
    def start_episode(self, episode: int) -> None:
        """A new episode starts (`episode` counts from 0)."""

    # lines 5-11 (§4.1-§4.3) -----------------------------------------------------------
    def extra_candidates(self, x: int, here: np.ndarray, t_max: float,
                         start: np.ndarray) -> np.ndarray | None:
        """Candidates drawn beside the random steps, subject to the same tests."""
        return None

    def keep_candidates(self, here: np.ndarray, candidates: np.ndarray, keep: np.ndarray,
                        fallback: bool) -> np.ndarray:
        """Which admissible candidates stay (`fallback`: a step with no other option)."""
        return keep

    def path_candidates(self, x: int) -> np.ndarray | None:
        """Candidates exempt from line 8's density test."""
        return None

    def gp_mean(self, mean: np.ndarray, v_hat: np.ndarray, in_goal: np.ndarray) -> np.ndarray:
        """The estimate V̂(x̃) of §4.2 from the GP's posterior mean `mean` (`v_hat`: the
        prior's V̂ there). Kept <= 0, which §4.2 does not say: every reward is negative,
        and the planners need exit costs >= 0 (a mean above 0 stopped 22 of 40 runs)."""
        return np.minimum(mean, 0.0)

    def variance(self, points: np.ndarray, in_goal: np.ndarray,
                 var: np.ndarray) -> np.ndarray:
        """var_σ(x̃) of §4.2 from the GP's posterior variance."""
        return var

    def theta_exp_min(self, x: int, theta: float) -> float:
        """Line 8's threshold for the candidates sampled at node x."""
        return theta

    def candidates_queued(self, x: int) -> None:
        """Line 9 is done for node x; line 12 is next."""

    # lines 12-13 (§4.3-§4.4) ----------------------------------------------------------
    def exploration_edge_floor(self, path_value: np.ndarray) -> float:
        """The σ an exploration edge must beat to be a θσ target (`path_value`: c(x^S, ·))."""
        return -np.inf

    # lines 14-26 (§4.5-§4.6) ----------------------------------------------------------
    def move_outcome(self, outcome: MoveOutcome) -> None:
        """Line 15 reported where a move ended."""

    def neighbours(self, near: set[int], came_from: int) -> set[int]:
        """The nodes a new node gets edges to and from (§4.6: those within the radius)."""
        return near

    def edge_reward(self, x: int, y: int, reward: float) -> float:
        """The reward update_edge records for an observed move x -> y."""
        return reward


_HOOKS = ("start_episode", "extra_candidates", "keep_candidates", "path_candidates",
          "gp_mean", "variance", "theta_exp_min", "candidates_queued",
          "exploration_edge_floor", "move_outcome", "neighbours", "edge_reward")


class Additions(Addition):
    """The composed additions as one `Addition`: each hook applies them in order.

    With none composed every hook is the paper's; the per-hook lists hold only the
    additions that override it, so an unused hook costs one empty loop.
    """

    def __init__(self, specs: Sequence[tuple[str, type[Addition], Any]] = ()) -> None:
        self.specs = list(specs)  # (name, class, parameters), in hook order
        # read by the planners as they are built, before `bind`
        self.ends_at_goal = any(cls.ends_at_goal for _, cls, _ in self.specs)
        self._compose({})

    def bind(self, agent: Any) -> None:
        """Build the additions for `agent` once its paper parts exist."""
        self._compose({name: cls.build(agent, p) for name, cls, p in self.specs})

    def _compose(self, parts: dict[str, Addition]) -> None:
        self.parts = parts
        self._by_hook: dict[str, list[Any]] = {
            hook: [getattr(a, hook) for a in parts.values()
                   if getattr(type(a), hook) is not getattr(Addition, hook)]
            for hook in _HOOKS}

    def __contains__(self, name: str) -> bool:
        return name in self.parts

    def get(self, name: str) -> Any:
        """The composed addition called `name`, or None."""
        return self.parts.get(name)

    def start_episode(self, episode: int) -> None:
        for f in self._by_hook["start_episode"]:
            f(episode)

    def extra_candidates(self, x, here, t_max, start):
        found = [c for f in self._by_hook["extra_candidates"]
                 if (c := f(x, here, t_max, start)) is not None]
        return np.vstack(found) if found else None

    def keep_candidates(self, here, candidates, keep, fallback):
        for f in self._by_hook["keep_candidates"]:
            keep = f(here, candidates, keep, fallback)
        return keep

    def path_candidates(self, x):
        found = [c for f in self._by_hook["path_candidates"] if (c := f(x)) is not None]
        return np.vstack(found) if found else None

    def gp_mean(self, mean, v_hat, in_goal):
        # an addition replaces the estimate: the paper's is the base class's
        fs = self._by_hook["gp_mean"]
        if len(fs) > 1:
            raise ValueError("only one addition may set the GP mean")
        return fs[0](mean, v_hat, in_goal) if fs else super().gp_mean(mean, v_hat, in_goal)

    def variance(self, points, in_goal, var):
        for f in self._by_hook["variance"]:
            var = f(points, in_goal, var)
        return var

    def theta_exp_min(self, x, theta):
        for f in self._by_hook["theta_exp_min"]:
            theta = f(x, theta)
        return theta

    def candidates_queued(self, x):
        for f in self._by_hook["candidates_queued"]:
            f(x)

    def exploration_edge_floor(self, path_value):
        return max((f(path_value) for f in self._by_hook["exploration_edge_floor"]),
                   default=-np.inf)

    def move_outcome(self, outcome):
        for f in self._by_hook["move_outcome"]:
            f(outcome)

    def neighbours(self, near, came_from):
        for f in self._by_hook["neighbours"]:
            near = f(near, came_from)
        return near

    def edge_reward(self, x, y, reward):
        for f in self._by_hook["edge_reward"]:
            reward = f(x, y, reward)
        return reward


PAPER = Additions()  # no additions: Algorithm 1 as written
