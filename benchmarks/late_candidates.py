"""What becomes of the candidates late in a run (issue 15): the density test of line 8.

Runs `graphrl train` with the given overrides and records, for every candidate scored at
line 7 from episode FROM on, its var_σ, whether it passed line 8 (var_σ > θexp_min), and
σ minus the best return found so far. Prints the share that passed and the quantiles.

    python benchmarks/late_candidates.py FROM task=puddle seed=0 hydra.run.dir=DIR
"""
import sys

import numpy as np

from graphrl.agents.graph.agent import GraphAgent
from graphrl.agents.graph.exploration import ExplorationScorer
from graphrl.app.cli import app

if len(sys.argv) < 2 or not sys.argv[1].isdigit():
    sys.exit("usage: python benchmarks/late_candidates.py FROM [overrides...]")
FROM = int(sys.argv[1])
rows: list[tuple[float, bool, float]] = []
current: list[GraphAgent] = []
plain_score = ExplorationScorer.exploration_score
plain_episode = GraphAgent.train_episode


def train_episode(self, env, max_episode_time, time_left):
    current[:] = [self]
    return plain_episode(self, env, max_episode_time, time_left)


def exploration_score(self, candidates, parent):
    score = plain_score(self, candidates, parent)
    agent = current[0] if current else None
    if agent is not None and agent.episode >= FROM and len(candidates):
        theta = agent._sched(agent.p.schedule.theta_exp_min)
        best = agent.planners.best_return()
        rows.extend(zip(score.var.tolist(), (score.var > theta).tolist(),
                        (score.sigma - best).tolist(), strict=True))
    return score


def report() -> None:
    if not rows:
        print(f"no candidate scored from episode {FROM} on")
        return
    r = np.array(rows, dtype=float)
    q = (0.1, 0.5, 0.9, 0.99)
    print(f"candidates scored from episode {FROM} on: {len(r)}; passed line 8: "
          f"{100 * r[:, 1].mean():.2f} %")
    for name, col, digits in (("var_σ", 0, 5), ("σ - best return", 2, 4)):
        quantiles = np.quantile(r[:, col], q)
        print(f"{name} quantiles", {k: round(float(v), digits)
                                    for k, v in zip(q, quantiles, strict=True)})
    print(f"σ above the best return: {100 * (r[:, 2] > 0).mean():.1f} %")


GraphAgent.train_episode = train_episode
ExplorationScorer.exploration_score = exploration_score
sys.argv = ["graphrl", "train", "progress=false", *sys.argv[2:]]
try:
    app()
finally:  # app() ends by sys.exit
    report()
