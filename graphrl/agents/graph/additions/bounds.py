"""Additions that bound an optimistic estimate by what the agent already knows.

* BoundGPMean (§4.2): the GP's mean is capped at V̂, an upper bound its weights can
  extrapolate above, and is 0 inside the goal, where the value-to-go is known.
* BoundExplorationEdges (§4.6): an exploration edge is a θσ target only if its σ, an
  optimistic return through it, beats the best return found so far. §4.6's own test (it
  shortens the path to its end) also admits edges among the nodes inside a puddle, where
  every path is long, and late in a run those held most of the exploration.
* BoundEdgeRewards (§4.6 update_edge): an observed reward is capped at r̂(x, y), the local
  model's reward for the edge's own ends. Line 20 makes an arrival within δ of y arrive
  at y, so a move that stopped short of y is recorded with less time than the edge takes;
  the best path then collects such edges and its recorded return beats its replay.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from graphrl.agents.graph.hooks import Addition


class BoundGPMean(Addition):
    def gp_mean(self, mean: np.ndarray, v_hat: np.ndarray, in_goal: np.ndarray) -> np.ndarray:
        return np.where(in_goal, 0.0, np.minimum(mean, v_hat))


class BoundExplorationEdges(Addition):
    def __init__(self, planners: Any) -> None:
        self.planners = planners

    @classmethod
    def build(cls, agent: Any, params: Any) -> Addition:
        return cls(agent.planners)

    def exploration_edge_floor(self, path_value: np.ndarray) -> float:
        return self.planners.best_return(path_value)


class BoundEdgeRewards(Addition):
    def __init__(self, prior: Any, graph: Any) -> None:
        self.controller, self.graph = prior.controller, graph

    @classmethod
    def build(cls, agent: Any, params: Any) -> Addition:
        return cls(agent.prior, agent.graph)

    def edge_reward(self, x: int, y: int, reward: float) -> float:
        pos = self.graph.positions
        return min(reward, -float(self.controller.planned_duration(pos[x], pos[y])))
