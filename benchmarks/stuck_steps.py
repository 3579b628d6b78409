"""Where a graph-agent run's training time goes to moves that teach nothing (issue 11).

Re-runs a finished run from its stored config (same seed: the same run, bit for bit) and
counts, per episode, the steps of two kinds that once trapped the arm for whole episodes:

- `fallback`: line 13 had no option at all (no out-edge that moves, no target rooted at
  the node), so the agent took its last-resort step. Before the fix of the blocked cones'
  fallback this step went to the start state when the cones ruled out every candidate,
  and from a node whose way back was blocked it pressed there until the episode's end.
- `repeat`: the same target from the same node as an earlier step of the episode, which
  again did not get there (the goal bias re-proposed its blocked goal state at every step;
  `agent.goal_bias_repeat=until_missed` stops that after the first miss).

Both columns also give the training time those steps took. Analysis only: it reads the
run's transitions, nothing of the hidden world.

    python benchmarks/stuck_steps.py RUN_DIR [override ...]
    python benchmarks/stuck_steps.py RUN_DIR agent.goal_bias_repeat=until_missed
"""
import sys
import tempfile
from collections import defaultdict
from pathlib import Path

import numpy as np
import pandas as pd
from omegaconf import OmegaConf

import graphrl.tasks.base as base
from graphrl.agents.graph.agent import GraphAgent
from graphrl.app.main import load_run, run_train


def main(run_dir: str, *overrides: str) -> None:
    cfg, _ = load_run(Path(run_dir))
    cfg = OmegaConf.merge(cfg, OmegaConf.from_dotlist(list(overrides)))
    cfg.progress = False
    rows: dict[int, dict[str, float]] = defaultdict(lambda: defaultdict(float))
    now: dict = {"episode": None, "action": None, "x": None, "seen": set()}

    select, execute, episode = (GraphAgent.select_action, base.EnvironmentInterface.execute,
                                GraphAgent.train_episode)

    def train_episode(self, *a, **k):
        now.update(episode=self.episode, seen=set())
        try:
            return episode(self, *a, **k)
        finally:
            now["episode"] = None

    def select_action(self, x, state):
        action = select(self, x, state)
        now.update(action=action, x=x)
        return action

    def execute_(self, controller, target, **k):
        tr = execute(self, controller, target, **k)
        if now["episode"] is None or now["action"] is None:
            return tr  # an evaluation rollout
        r, act = rows[now["episode"]], now["action"]
        r["steps"] += 1
        r["time"] += tr.duration
        missed = float(np.linalg.norm(tr.state - target)) > controller.delta
        key = (now["x"], tuple(np.round(target, 9)))
        if act.node is None and act.item is None:
            r["fallback"] += 1
            r["fallback_time"] += tr.duration
        if missed and key in now["seen"]:
            r["repeat"] += 1
            r["repeat_time"] += tr.duration
        if missed:
            now["seen"].add(key)
        now["action"] = None
        return tr

    GraphAgent.train_episode, GraphAgent.select_action = train_episode, select_action
    base.EnvironmentInterface.execute = execute_
    with tempfile.TemporaryDirectory() as tmp:
        summary = run_train(cfg, Path(tmp) / "run")
    table = pd.DataFrame.from_dict({k: dict(v) for k, v in rows.items()}, orient="index")
    table = table.reindex(columns=["steps", "time", "fallback", "fallback_time", "repeat",
                                   "repeat_time"]).fillna(0.0).sort_index()
    total = table.sum()
    print(f"{run_dir}: return {summary.final_return:.4f}, {summary.n_nodes} nodes, "
          f"{len(table)} episodes, {total['time']:.0f} s of training")
    print(f"  fallback steps {int(total['fallback'])} ({total['fallback_time']:.0f} s), "
          f"repeated missed targets {int(total['repeat'])} ({total['repeat_time']:.0f} s)")
    worst = table.sort_values("fallback_time", ascending=False).head(3)
    print("  episodes with the most fallback time:")
    print(worst.round(1).to_string())


if __name__ == "__main__":
    main(*sys.argv[1:])
