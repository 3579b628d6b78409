"""Addition to §4.3: re-score the exploration nodes that are current targets with today's V.

A score is computed when a candidate is created; by the time the agent heads for it,
nearby nodes may have shown that region to be worse. Re-scoring only the few targets within
θσ keeps the planners' exits nearly fixed (no feedback loop through the whole queue) while
the agent stops travelling to targets it already knows are bad.
"""

from __future__ import annotations

import numpy as np

from graphrl.agents.graph.exploration import ExplorationScorer
from graphrl.agents.graph.queue import NODE, ExplorationQueue


class TargetRescoring:
    def __init__(self, queue: ExplorationQueue, scorer: ExplorationScorer) -> None:
        self.queue, self.scorer = queue, scorer
        self.rescored = 0  # items re-scored so far

    def rescore(self, theta_exp_min: float) -> None:
        q = self.queue
        n = q.n
        ids = np.flatnonzero(q.in_targets[:n] & q.active[:n] & (q.kind[:n] == NODE))
        if not len(ids):
            return
        score = self.scorer.score(q.pos[ids], q.parent[ids])
        q.set_exit_values(ids, score.exit_value)
        q.deactivate(ids[score.var <= theta_exp_min])
        self.rescored += len(ids)
