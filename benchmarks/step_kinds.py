"""Where a graph-agent run's training time goes, by the kind of step (issue 11).

Re-runs a finished run from its stored config up to a training time T (same seed: the same
run, bit for bit, up to T) and sums each step's duration by

- what line 13 chose: `edge` (a real edge to a known node), `explore` (a θσ target or an
  exploration edge) or `fallback` (the last-resort step);
- what came of it: `new` (a node was added), `arrived` (at the chosen node), `blocked`
  (within δ of where it started), `known` (it ended within δ of another known node: on
  the arm a move stopped by contact at a state reached before, pressing until the
  controller's timeout).

Analysis only: it reads the run's transitions, nothing of the hidden world.

    python benchmarks/step_kinds.py RUN_DIR [T] [override ...]
    python benchmarks/step_kinds.py outputs/experiments/fig5/graph_arm_s0 1150
"""
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

import pandas as pd
from omegaconf import OmegaConf

from graphrl.agents.graph.agent import GraphAgent
from graphrl.app.main import load_run, run_train


def kind_of(agent: GraphAgent, x: int, action, reached, n_before: int, x_next: int) -> str:
    chose = ("fallback" if action.node is None and action.item is None
             else "explore" if action.item is not None else "edge")
    g = agent.graph
    if g.n_nodes > n_before:
        came = "new"
    elif agent.prior.distance(g.positions[x], reached) <= agent.controller.delta:
        came = "blocked"
    elif action.node is not None and x_next == action.node:
        came = "arrived"
    else:
        came = "known"
    return f"{chose}:{came}"


def main(run_dir: str, until: float | None = None, *overrides: str) -> None:
    cfg, _ = load_run(Path(run_dir))
    cfg = OmegaConf.merge(cfg, OmegaConf.from_dotlist(list(overrides)))
    cfg.progress = False
    if until is not None:
        cfg.train.max_training_time = until
    time: dict[str, float] = defaultdict(float)
    steps: dict[str, int] = defaultdict(int)
    incorporate = GraphAgent.incorporate

    def traced(self, x, action, tr):
        n_before = self.graph.n_nodes
        x_next = incorporate(self, x, action, tr)
        key = kind_of(self, x, action, tr.state, n_before, x_next)
        time[key] += tr.duration
        steps[key] += 1
        return x_next

    GraphAgent.incorporate = traced  # evaluation rollouts do not incorporate: training only
    with tempfile.TemporaryDirectory() as tmp:
        run_train(cfg, Path(tmp) / "run")
    table = pd.DataFrame({"steps": pd.Series(steps), "time_s": pd.Series(time)})
    table["share_%"] = 100 * table.time_s / table.time_s.sum()
    table["mean_s"] = table.time_s / table.steps
    print(table.sort_values("time_s", ascending=False).round(3).to_string())


if __name__ == "__main__":
    run, rest = sys.argv[1], sys.argv[2:]
    t = float(rest.pop(0)) if rest and "=" not in rest[0] else None
    main(run, t, *rest)
