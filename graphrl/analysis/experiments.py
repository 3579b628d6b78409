"""One experiment's runs for the generated pages: loaded through `summary.collect_runs`
(which upgrades old configs and skips unfinished runs), labelled by their run directory
(`fig3a/ps_maze_fine_s3` is the curve `ps_maze_fine`, `ablation/puddle/no_goal_bias_s0` the
entry `no_goal_bias` on `puddle`), and summarised per task and label."""

from __future__ import annotations

import re
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd

from graphrl.analysis.results import reached_gap
from graphrl.analysis.summary import (
    GAP_THRESHOLDS,
    _pct,
    agent_summary,
    bootstrap_median_ci,
    collect_runs,
    per_run,
)

Warn = Callable[[str], None]
_SEED = re.compile(r"_s\d+$")
# "settled": from this evaluation on, every gap lies within this band of the run's final
# gap (the larger of the two: percentage points, or a share of the final gap)
SETTLE_POINTS = 1.0
SETTLE_SHARE = 0.25


class MissingRuns(Exception):
    """An experiment's directory is absent or holds no completed run."""


# the order of a table's rows: the learner first, then the baselines from coarse to fine
_ORDER = ("none", "graph", "graph_arm", "paper", "graph_paper", "noise", "unknown_goal",
          "coarse", "medium", "fine", "finest", "uniform_500", "uniform_1000", "td")


def _rank(label: str) -> tuple:
    base = label.split(" [")[0]
    for i, key in enumerate(_ORDER):
        if base == key or (key in ("coarse", "medium", "fine", "finest")
                           and base.startswith("ps_") and base.endswith(f"_{key}")):
            return (i, label)
    return (len(_ORDER), label)


def entry_label(run_dir: Path, root: Path, agent: str) -> str:
    """The curve a run belongs to: its directory's name without `_s<seed>` (the sweep's
    subdir), or the agent's label when the experiment directory is the run itself."""
    rel = Path(run_dir).relative_to(root)
    return _SEED.sub("", rel.parts[-1]) if rel.parts else str(agent)


@dataclass
class Experiment:
    """Evaluations (`runs`, column `group` = label), one row per run (`table`, column
    `agent` = label), one per task and label (`summary`)."""

    name: str
    root: Path
    runs: pd.DataFrame
    table: pd.DataFrame
    summary: pd.DataFrame

    def tasks(self) -> list[str]:
        return sorted(self.summary.task.unique())

    def labels(self, task: str | None = None) -> list[str]:
        s = self.summary if task is None else self.summary[self.summary.task == task]
        return sorted(dict.fromkeys(s.agent), key=_rank)

    def has(self, label: str, task: str | None = None) -> bool:
        return self.row(label, task) is not None

    def row(self, label: str, task: str | None = None) -> pd.Series | None:
        s = self.summary[self.summary.agent == label]
        if task is not None:
            s = s[s.task == task]
        return None if s.empty else s.iloc[0]

    def seeds(self, label: str, task: str | None = None) -> pd.DataFrame:
        t = self.table[self.table.agent == label]
        return t if task is None else t[t.task == task]

    def evaluations(self, label: str, task: str | None = None) -> pd.DataFrame:
        r = self.runs[self.runs.group == label]
        return r if task is None else r[r.task == task]

    def subset(self, keep: Callable[[pd.DataFrame], pd.Series]) -> Experiment:
        """The same experiment restricted to the runs whose evaluations `keep` selects."""
        return _summarised(self.name, self.root, self.runs[keep(self.runs)])

    def relabel(self, label: str) -> Experiment:
        """Every run under one label."""
        return _summarised(self.name, self.root, self.runs.assign(group=label))


def combine(name: str, *parts: Experiment) -> Experiment:
    """Several experiments' runs as one (their labels must differ where they should)."""
    runs = pd.concat([p.runs for p in parts if not p.runs.empty], ignore_index=True)
    return _summarised(name, parts[0].root, runs)


def load(root: Path, name: str | None = None, *, seeds: Iterable[int] | None = None,
         normalise=None, warn: Warn | None = None) -> Experiment:
    """The completed runs under root (MissingRuns if there are none), seeds restricted to
    `seeds` when given. A label whose runs hold different configs is split, each part
    named by its config's fingerprint: nothing that differs is pooled."""
    root = Path(root)
    if not root.exists():
        raise MissingRuns(f"run directory {str(root)!r} does not exist")
    runs = collect_runs([root], warn=warn, normalise=normalise)
    if not runs.empty and seeds is not None:
        runs = runs[runs.seed.isin(list(seeds))]
    if runs.empty:
        raise MissingRuns(f"run directory {str(root)!r} holds no completed run")
    runs = runs.copy()
    first = runs.drop_duplicates("run_dir")
    labels = {d: entry_label(Path(d), root, a) for d, a in zip(first.run_dir, first.agent,
                                                               strict=True)}
    runs["group"] = runs.run_dir.map(labels)
    first = runs.drop_duplicates("run_dir")
    for (task, label), g in first.groupby(["task", "group"]):
        fps = sorted(set(g.config_fingerprint))
        if len(fps) < 2:
            continue
        if warn is not None:
            warn(f"warning: {root}: the runs of {label} ({task}) hold {len(fps)} different "
                 "configs: each is its own row")
        for fp in fps:
            at = (runs.task == task) & (runs.group == label) & (runs.config_fingerprint == fp)
            runs.loc[at, "group"] = f"{label} [config {fp[:8]}]"
    return _summarised(name or root.name, root, runs)


def _summarised(name: str, root: Path, runs: pd.DataFrame) -> Experiment:
    runs = runs.reset_index(drop=True)
    return Experiment(name, root, runs, per_run(runs), agent_summary(runs))


# --- statistics over a label's seeds ---------------------------------------------------

def median_all(times: pd.Series | np.ndarray) -> float:
    """Median over every seed, a seed that never got there counting as infinitely late."""
    v = np.asarray(times, dtype=float)
    return float(np.median(np.where(np.isnan(v), np.inf, v))) if len(v) else float("nan")


def time_to(exp: Experiment, label: str, gap: float | None, task: str | None = None) -> float:
    """Median over all seeds of the first training time within `gap` % (None: the first
    goal); never = infinity."""
    col = "time_to_goal" if gap is None else f"time_to_{_pct(gap)}"
    return median_all(exp.seeds(label, task)[col])


def final_gap(exp: Experiment, label: str, task: str | None = None) -> tuple[float, float, float]:
    """Median final gap (%) over the seeds whose final policy reaches the goal and its 95 %
    bootstrap CI (NaN for one such seed; all NaN for none: `reached`)."""
    r = exp.row(label, task)
    return (float(r.gap_percent_median), float(r.gap_percent_median_ci_low),
            float(r.gap_percent_median_ci_high))


def reached(exp: Experiment, label: str, task: str | None = None) -> tuple[int, int]:
    """How many of the label's seeds end with a policy that reaches the goal, of how many."""
    r = exp.row(label, task)
    return int(r.n_reached_goal), int(r.n_seeds)


def settling_time(times: np.ndarray, gaps: np.ndarray,
                  complete: np.ndarray | None = None) -> float:
    """The first time from which every later gap lies within max(SETTLE_POINTS,
    SETTLE_SHARE x the last gap) of the last gap, and (where `complete` is given) every
    seed reaches the goal; infinity if that never happens by the end."""
    gaps = np.asarray(gaps, dtype=float)
    complete = np.ones(len(gaps), bool) if complete is None else np.asarray(complete, bool)
    if np.isnan(gaps[-1]) or not complete[-1]:
        return float("inf")
    band = max(SETTLE_POINTS, SETTLE_SHARE * abs(gaps[-1]))
    with np.errstate(invalid="ignore"):
        off = ~(np.abs(gaps - gaps[-1]) <= band) | ~complete  # a NaN gap is off the band
    outside = np.flatnonzero(off)
    return float(times[outside[-1] + 1 if len(outside) else 0])


def median_gap_curve(exp: Experiment, label: str, task: str | None = None):
    """The label's median gap over the seeds whose policy reaches the goal at each time
    (each run a step function of its evaluations; NaN where none does), up to the end of
    its shortest run, and whether every seed does there."""
    from graphrl.analysis.plots import step_resample

    per = [r.sort_values("training_time", kind="stable")
           for _, r in exp.evaluations(label, task).groupby("run_dir")]
    end = min(float(r.training_time.max()) for r in per)
    grid = np.unique(np.concatenate([r.training_time.to_numpy() for r in per]))
    grid = grid[grid <= end]
    ys = np.stack([step_resample(r.training_time, reached_gap(
        r.eval_return.to_numpy(), r.optimal_return.to_numpy(), r.eval_reached_goal.to_numpy()),
        grid) for r in per])
    at_goal = ~np.isnan(ys)
    with np.errstate(all="ignore"):
        med = np.array([np.median(col[ok]) if ok.any() else np.nan
                        for col, ok in zip(ys.T, at_goal.T, strict=True)])
    return grid, med, at_goal.all(axis=0)


def settling(exp: Experiment, label: str, task: str | None = None) -> float:
    """When the label's median gap curve settles with every seed at the goal
    (`settling_time`; infinity: never)."""
    return settling_time(*median_gap_curve(exp, label, task))


def paired(exp: Experiment, label: str, base: str, task: str) -> pd.DataFrame:
    """Seed by seed: the label's final gap and the base's (NaN: that run's final policy
    misses the goal), for the seeds both have."""
    a = exp.seeds(label, task).set_index("seed").gap_percent
    b = exp.seeds(base, task).set_index("seed").gap_percent
    both = a.index.intersection(b.index)
    return pd.DataFrame({"gap": a[both], "base": b[both]}).sort_index()


def paired_effect(pairs: pd.DataFrame, tie: float = 1e-9) -> dict:
    """Median of the seed-by-seed difference (label − base, percentage points) with its
    95 % bootstrap CI over the seeds on which both reach the goal (`n_both` of `n`), and on
    how many seeds the label is better, the same, or worse: reaching the goal where the
    base misses it is better, missing it where the base reaches it worse; `neither`: both
    miss it."""
    if pairs.empty:
        return {"n": 0}
    gap, base = pairs.gap.to_numpy(dtype=float), pairs.base.to_numpy(dtype=float)
    hit, base_hit = ~np.isnan(gap), ~np.isnan(base)
    d = (gap - base)[hit & base_hit]
    out = {"n": len(pairs), "n_both": len(d), "median": float("nan"), "lo": float("nan"),
           "hi": float("nan"), "neither": int(np.sum(~hit & ~base_hit)),
           "better": int(np.sum(d < -tie) + np.sum(hit & ~base_hit)),
           "same": int(np.sum(np.abs(d) <= tie)),
           "worse": int(np.sum(d > tie) + np.sum(~hit & base_hit))}
    if len(d):
        med, lo, hi = bootstrap_median_ci(d)
        out |= {"median": float(med), "lo": float(lo), "hi": float(hi)}
    return out


__all__ = ["GAP_THRESHOLDS", "Experiment", "MissingRuns", "combine", "load", "median_all",
           "time_to", "final_gap", "reached", "settling", "settling_time", "paired",
           "paired_effect"]
