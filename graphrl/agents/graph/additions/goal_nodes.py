"""Addition to §4.2: var_σ of a candidate inside the goal region, from the goal nodes only.

A goal state's value is known (0), so non-goal nodes around it say nothing about whether
reaching the goal there is new: its sampling density is measured among goal nodes.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.graph.hooks import Addition


class GoalVariance(Addition):
    def __init__(self, graph: StateGraph, beta: float, gp_noise: float) -> None:
        self.graph, self.beta, self.gp_noise = graph, beta, gp_noise
        self.applied = 0  # batches whose variance this rule replaced

    @classmethod
    def build(cls, agent: Any, params: Any) -> Addition:
        return cls(agent.graph, agent.p.beta, agent.p.gp_noise)

    def variance(self, points: np.ndarray, in_goal: np.ndarray,
                 var: np.ndarray) -> np.ndarray:
        if not in_goal.any():
            return var
        self.applied += 1
        goals = self.graph.positions[np.flatnonzero(self.graph.in_goal)]
        return np.where(in_goal, self.variance_near(points, goals), var)

    def variance_near(self, points: np.ndarray, known: np.ndarray) -> np.ndarray:
        """GP variance at each point given only its nearest `known` state."""
        if not len(known):
            return np.ones(len(points))
        d2 = np.min(np.sum((points[:, None, :] - known[None]) ** 2, axis=-1), axis=1)
        k = np.exp(-d2 / (2 * self.beta ** 2))
        return 1.0 - k * k / (1.0 + self.gp_noise)
