"""Addition to §4.2: a lower density threshold along the best path.

Late in a run the best path's neighbourhood is dense at β, and nearly all of its random
candidates fail line 8. θexp_min times `factor` for the candidates sampled at a node of
the best path concentrates refinement there (the paper's "refinement in critical
regions"), while exploration elsewhere keeps the schedule's threshold.
"""

from __future__ import annotations

from typing import Any

from graphrl.agents.graph.additions.params import PathRefinementParams
from graphrl.agents.graph.hooks import Addition


class PathRefinement(Addition):
    def __init__(self, planners: Any, factor: float) -> None:
        self.planners, self.factor = planners, factor

    @classmethod
    def build(cls, agent: Any, params: PathRefinementParams) -> Addition:
        return cls(agent.planners, params.factor)

    def theta_exp_min(self, x: int, theta: float) -> float:
        return theta * self.factor if self.planners.on_best_path(x) else theta
