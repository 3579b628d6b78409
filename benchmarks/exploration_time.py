"""Where a graph-agent run's training time goes: every training step, by what line 13 chose
and what came of it.

Runs one graph-agent training run (from `graphrl train` overrides, or from a finished run's
stored config with --from-run: the same seed, so the same run step for step, up to --until
if given) and records each step of training (evaluation rollouts are not training). Each
step is put under

  kind      what line 13 chose: `edge` (a real edge to a known node), `exploration node`
            (a target x̃ of Q, §4.3), `exploration edge` (an untried edge of Q, §4.6) or
            `fallback` (no option at all: the last-resort step);
  outcome   what came of it: `new` (a node was added, line 21), `arrived` (at the chosen
            node), `blocked` (it ended within δ of where it started) or `known` (it ended
            within δ of another known node, line 20);
  phase     the episodes before the first that reached the goal, then the first and the
            second half of those after it.

Columns: steps, training time (s), its share of all training time (%), the mean step (s),
the cost above the steps' duration (what they paid in costly regions) and the share of the
steps that ended in a costly region (%). That last column reads the hidden cost rate, as
the oracle does (analysis only: the agent never sees it); everything else is the run's own.

    python benchmarks/exploration_time.py task=puddle_maze seed=8
    python benchmarks/exploration_time.py --from-run outputs/experiments/fig5/graph_arm_s0 \\
        --until 1150 --out steps.parquet
"""

from __future__ import annotations

import argparse
import contextlib
import sys
import tempfile
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

KINDS = ("edge", "exploration node", "exploration edge", "fallback")
OUTCOMES = ("new", "arrived", "blocked", "known")
PHASES = ("before the first goal", "first half after it", "second half after it")


@dataclass(frozen=True)
class Step:
    episode: int
    kind: str
    outcome: str
    duration: float
    cost: float  # minus the step's reward
    end: np.ndarray
    in_goal: bool


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0].replace("\n", " "),
        epilog=__doc__.split("\n\n", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("overrides", nargs="*",
                    help="`graphrl train` overrides (with --from-run: key=value only)")
    ap.add_argument("--from-run", type=Path, default=None, metavar="RUN_DIR",
                    help="re-run this finished run's config (the overrides go on top)")
    ap.add_argument("--until", type=float, default=None, metavar="T",
                    help="stop at training time T (s): train.max_training_time=T")
    ap.add_argument("--out", type=Path, default=None, metavar="FILE.parquet",
                    help="also write the table here")
    ap.add_argument("--run-dir", type=Path, default=None,
                    help="keep the run's files here (default: a temporary directory)")
    return ap


def run_config(args: argparse.Namespace):
    from hydra import compose, initialize_config_dir
    from omegaconf import OmegaConf

    from graphrl.app.config import CONF_DIR
    from graphrl.app.main import load_run

    if args.from_run is not None:
        cfg, _ = load_run(args.from_run)
        cfg = OmegaConf.merge(cfg, OmegaConf.from_dotlist(list(args.overrides)))
    else:
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            cfg = compose(config_name="train", overrides=list(args.overrides))
    cfg.progress = False
    if args.until is not None:
        cfg.train.max_training_time = args.until
    if cfg.agent.kind != "graph":
        raise SystemExit(f"exploration_time.py: the graph agent's runs only (agent.kind is "
                         f"{cfg.agent.kind!r})")
    return cfg


@contextlib.contextmanager
def recorded_steps() -> Iterator[list[Step]]:
    """Every training step of the graph agents made inside, as it is incorporated (lines
    16-26; evaluation rollouts do not incorporate)."""
    from graphrl.agents.graph.agent import GraphAgent

    steps: list[Step] = []
    plain = GraphAgent.incorporate

    def incorporate(self, x, action, tr):
        n_before = self.graph.n_nodes
        start = self.graph.positions[x].copy()
        x_next = plain(self, x, action, tr)
        if action.item is not None:
            kind = "exploration node" if action.node is None else "exploration edge"
        else:
            kind = "fallback" if action.node is None else "edge"
        if self.graph.n_nodes > n_before:
            outcome = "new"
        elif self.prior.distance(start, tr.state) <= self.controller.delta:
            outcome = "blocked"
        elif action.node is not None and x_next == action.node:
            outcome = "arrived"
        else:
            outcome = "known"
        steps.append(Step(self.episode, kind, outcome, float(tr.duration), -float(tr.reward),
                          np.array(tr.state, dtype=float), bool(self.prior.in_goal(tr.state))))
        return x_next

    GraphAgent.incorporate = incorporate
    try:
        yield steps
    finally:
        GraphAgent.incorporate = plain


def step_table(steps: list[Step], cost_rate):
    """One row per phase, kind and outcome."""
    import pandas as pd

    df = pd.DataFrame({"episode": [s.episode for s in steps], "kind": [s.kind for s in steps],
                       "outcome": [s.outcome for s in steps],
                       "duration": [s.duration for s in steps],
                       "cost": [s.cost for s in steps]})
    ends = np.array([s.end for s in steps])
    df["costly"] = np.asarray(cost_rate(ends), dtype=float) > 1.0
    goal = [s.episode for s in steps if s.in_goal]
    first, last = (goal[0] if goal else df.episode.max() + 1), df.episode.max()
    df["phase"] = np.where(df.episode < first, PHASES[0],
                           np.where(df.episode < (first + last) / 2, PHASES[1], PHASES[2]))
    total = df.duration.sum()
    table = (df.groupby(["phase", "kind", "outcome"])
             .agg(steps=("duration", "size"), time_s=("duration", "sum"),
                  cost=("cost", "sum"), costly=("costly", "mean"))
             .reset_index())
    table["share_pct"] = 100 * table.time_s / total if total > 0 else 0.0
    table["mean_step_s"] = table.time_s / table.steps
    table["cost_above_time"] = table.pop("cost") - table.time_s
    table["costly_end_pct"] = 100 * table.pop("costly")
    order = {name: i for i, name in enumerate(PHASES + KINDS + OUTCOMES)}
    return table.sort_values(["phase", "kind", "outcome"], key=lambda c: c.map(order),
                             ignore_index=True)


def main(argv: list[str] | None = None) -> None:
    args = parser().parse_args(argv)
    cfg = run_config(args)

    from graphrl.app.main import build_run_task, run_train

    with contextlib.ExitStack() as stack:
        run_dir = args.run_dir or Path(stack.enter_context(tempfile.TemporaryDirectory()))
        with recorded_steps() as steps:
            summary = run_train(cfg, run_dir)
    if not steps:
        raise SystemExit("exploration_time.py: the run made no training step")
    table = step_table(steps, build_run_task(cfg).cost_rate)
    print(f"{summary.episodes} episodes, {len(steps)} steps, {summary.training_time:.1f} s "
          f"of training, {summary.n_nodes} nodes, final return {summary.final_return:.4f}")
    for phase, rows in table.groupby("phase", sort=False):
        print(f"\n## {phase}\n")
        print(rows.drop(columns="phase").to_string(index=False, float_format="{:.2f}".format))
    if args.out is not None:
        args.out.parent.mkdir(parents=True, exist_ok=True)
        table.to_parquet(args.out, index=False)
        print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main(sys.argv[1:])
