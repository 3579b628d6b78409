"""Where the graph agent's training time goes (issue 15): every step of a real run, by kind.

Runs `graphrl train` with the given overrides and records each executed step: what line 13
chose (a graph edge, a random exploration node, a shortcut candidate, an exploration edge),
how long it took, whether it made a new node, and whether it ended in a costly region.
Prints one table per phase of the run (the first and the second half of the episodes after
the first goal) and writes it to RUN_DIR/exploration_time.parquet.

Analysis only: the costly-region column reads the hidden cost rate, as the oracle does;
the agent never sees it.

    python benchmarks/exploration_time.py task=puddle_maze seed=8 hydra.run.dir=outputs/et8
"""
import sys
from pathlib import Path

import numpy as np
import pyarrow as pa

from graphrl.agents.graph.additions.shortcuts import ShortcutCandidates
from graphrl.agents.graph.agent import GraphAgent
from graphrl.agents.graph.queue import NODE
from graphrl.app.cli import app

SCHEMA = pa.schema([("phase", pa.string()), ("kind", pa.string()), ("steps", pa.int64()),
                    ("time", pa.float64()), ("excess_cost", pa.float64()),
                    ("new_nodes", pa.int64()), ("costly_share", pa.float64())])
KINDS = ("graph edge", "exploration node", "shortcut node", "exploration edge")
steps: list[tuple] = []
shortcut_targets: set[tuple] = set()
first_goal: list[int] = []
plain_candidates = ShortcutCandidates.candidates
plain_incorporate = GraphAgent.incorporate
plain_episode = GraphAgent.train_episode


def candidates(self, x):
    pts = plain_candidates(self, x)
    shortcut_targets.update(map(tuple, pts))
    return pts


def incorporate(self, x, action, tr):
    nodes = self.graph.n_nodes
    if action.item is None:
        kind = 0
    elif self.queue.kind[action.item] == NODE:
        kind = 2 if tuple(action.target) in shortcut_targets else 1
    else:
        kind = 3
    y = plain_incorporate(self, x, action, tr)
    steps.append((self.episode, kind, tr.duration, -tr.reward, self.graph.n_nodes > nodes,
                  *tr.state))
    return y


def train_episode(self, env, max_episode_time, time_left):
    stats = plain_episode(self, env, max_episode_time, time_left)
    if stats.reached_goal and not first_goal:
        first_goal.append(self.episode)
    return stats


def report() -> None:
    import pyarrow.parquet as pq

    from graphrl.app.main import build_run_task, load_run

    run = Path(out_dir[0])
    if not steps:
        return
    cfg, meta = load_run(run, unfinished_ok=True)
    task = build_run_task(cfg, label=meta["task"])
    s = np.array(steps, dtype=float)
    costly = np.asarray(task.cost_rate(s[:, 5:]), dtype=float) > 1.0
    g = first_goal[0] if first_goal else int(s[-1, 0]) + 1
    last = int(s[-1, 0])
    phases = [("before the first goal", s[:, 0] < g),
              ("first half after it", (s[:, 0] >= g) & (s[:, 0] < (g + last) / 2)),
              ("second half after it", s[:, 0] >= (g + last) / 2)]
    rows = []
    lines = ["| phase | step kind | steps | training time (s) | cost above time | "
             "new nodes | steps ending in a costly region |", "|---|---|---|---|---|---|---|"]
    for phase, m in phases:
        for k, name in enumerate(KINDS):
            sel = m & (s[:, 1] == k)
            if not sel.any():
                continue
            row = {"phase": phase, "kind": name, "steps": int(sel.sum()),
                   "time": float(s[sel, 2].sum()),
                   "excess_cost": float((s[sel, 3] - s[sel, 2]).sum()),
                   "new_nodes": int(s[sel, 4].sum()),
                   "costly_share": float(costly[sel].mean())}
            rows.append(row)
            lines.append(f"| {phase} | {name} | {row['steps']} | {row['time']:.1f} | "
                         f"{row['excess_cost']:.1f} | {row['new_nodes']} | "
                         f"{100 * row['costly_share']:.0f} % |")
    print("\n".join(lines))
    table = pa.Table.from_pylist(rows, schema=SCHEMA)
    tmp = run / "exploration_time.parquet.tmp"
    pq.write_table(table, tmp)
    tmp.replace(run / "exploration_time.parquet")
    print(f"wrote {run / 'exploration_time.parquet'}")


out_dir = [a.split("=", 1)[1] for a in sys.argv[1:] if a.startswith("hydra.run.dir=")]
if not out_dir:
    sys.exit("exploration_time.py: give hydra.run.dir=DIR (the table is written there)")
ShortcutCandidates.candidates = candidates
GraphAgent.incorporate = incorporate
GraphAgent.train_episode = train_episode
sys.argv = ["graphrl", "train", "progress=false", *sys.argv[1:]]
try:
    app()
finally:  # app() ends by sys.exit; the table is written before the interpreter shuts down
    report()
