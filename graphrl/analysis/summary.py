"""Collect finished runs and tabulate them: per seed with a median row (`graphrl summary`),
and per agent preset with bootstrap confidence intervals (`graphrl plot`).

A run whose final greedy policy does not reach the goal has no gap: its return is cut off
by the episode time, not a distance to the optimum (it can even lie above it). Returns and
gaps are taken over the runs that reach the goal, with how many of how many did ("k of n
reached") beside them; a group where none did shows "goal not reached"."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa

from graphrl.analysis.results import (
    COLLECTED_SCHEMA,
    NOT_REACHED,
    SUMMARY_SCHEMA,
    gap_percent_of,
    reached_gap,
)
from graphrl.planners_known_map import KNOWN_MAP

# "time to within x % of the optimum" is reported for these gaps
GAP_THRESHOLDS = (10.0, 5.0, 2.0)
BOOTSTRAP_RESAMPLES = 1000
BOOTSTRAP_SEED = 20070917  # constant: figures and tables are reproducible


def metrics_files(root: Path) -> list[Path]:
    root = Path(root)
    if (root / "metrics.parquet").exists():
        return [root / "metrics.parquet"]
    return sorted(root.rglob("metrics.parquet"))


def collect_runs(paths: Iterable[Path], include_unfinished: bool = False,
                 warn=None, normalise=None) -> pd.DataFrame:
    """Every completed run under the given run or sweep directories, as one frame
    (COLLECTED_SCHEMA columns plus run_wall_time, the run's wall time from run.json, and
    `group`: runs of one config but the seed, named by the keys in which groups differ).
    Unfinished and broken runs below a directory are skipped with a warning line each.
    `normalise`: see `runs.collect`."""
    from graphrl.analysis.runs import collect

    return collect(paths, include_unfinished, normalise=normalise,
                   **({"warn": warn} if warn else {}))


def collected_table(runs: pd.DataFrame) -> pa.Table:
    runs = runs.assign(group=[_group(r) for _, r in runs.iterrows()]) \
        if "group" not in runs else runs
    return pa.Table.from_pandas(runs[COLLECTED_SCHEMA.names], schema=COLLECTED_SCHEMA,
                                preserve_index=False)


def _pct(gap: float) -> str:
    return f"{gap:g}pct"


def first_time(run: pd.DataFrame, gap_percent: float | None) -> float:
    """Training time of the first evaluation that reached the goal (within gap_percent)."""
    ok = run["eval_reached_goal"].to_numpy()
    if gap_percent is not None:
        gap = gap_percent_of(run["eval_return"], run["optimal_return"])
        ok = ok & (gap.to_numpy() <= gap_percent)
    idx = np.flatnonzero(ok)
    return float(run["training_time"].iloc[idx[0]]) if len(idx) else float("nan")


def per_run(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per run: final return, gap (NaN when the final policy misses the goal),
    first times to the goal and to within GAP_THRESHOLDS % of the optimum (NaN if never),
    nodes at the end, wall time."""
    rows = []
    for run_dir, run in runs.groupby("run_dir", sort=False):
        run = run.sort_values("training_time", kind="stable")
        last = run.iloc[-1]
        row = {
            "task": last["task"], "agent": _group(last), "seed": int(last["seed"]),
            "final_return": last["eval_return"], "optimal_return": last["optimal_return"],
            "gap_percent": float(reached_gap(last["eval_return"], last["optimal_return"],
                                             last["eval_reached_goal"])),
            "reached_goal": bool(last["eval_reached_goal"]),
            "time_to_goal": first_time(run, None),
        }
        for g in GAP_THRESHOLDS:
            row[f"time_to_{_pct(g)}"] = first_time(run, g)
        row.update({"n_nodes": int(last["n_nodes"]), "wall_time": float(last["run_wall_time"]),
                    "oracle_converged": bool(last.get("oracle_converged", True)),
                    "optimal_kind": str(last.get("optimal_kind", "oracle")),
                    "run_dir": run_dir})
        rows.append(row)
    return pd.DataFrame(rows).sort_values(["task", "agent", "seed"]).reset_index(drop=True)


def _group(row) -> str:
    """The run's group (its agent preset, plus the keys in which its config differs from
    other groups of that preset); the preset alone for frames made without `collect_runs`."""
    group = row.get("group") if hasattr(row, "get") else None
    return str(group) if isinstance(group, str) and group else str(row["agent"])


def _optima_note(table: pd.DataFrame) -> str:
    """Each group's own optimum (one number when they agree), marked when the oracle's
    refinement check failed."""
    parts = []
    for (task, agent), g in table.groupby(["task", "agent"], sort=True):
        opt = float(g.optimal_return.median())
        ok = bool(g.oracle_converged.all()) if "oracle_converged" in g else True
        parts.append((task, agent, opt, ok))
    per_task: dict[str, set] = {}
    for task, _, opt, _ in parts:
        per_task.setdefault(task, set()).add(round(opt, 12))
    out = []
    for task in sorted(per_task):
        mine = [p for p in parts if p[0] == task]
        mark = "" if all(p[3] for p in mine) else " (oracle NOT converged)"
        kinds = (sorted(set(table.loc[table.task == task, "optimal_kind"]) - {"oracle"})
                 if "optimal_kind" in table else [])
        if kinds:  # what the reference is, where the runs stored it
            mark += f" ({'; '.join(kinds)})"
        if len(per_task[task]) == 1:
            out.append(f"{task} {mine[0][2]:.4f}{mark}")
        else:
            out.extend(f"{task}/{a} {o:.4f}" + ("" if ok else " (oracle NOT converged)")
                       for _, a, o, ok in mine)
    return ", ".join(out)


def _bootstrap(values, statistic, n_resamples: int, level: float, seed: int):
    """`statistic` over axis 0 (the seeds) and its percentile bootstrap interval by
    `scipy.stats.bootstrap` (the seeds resampled with replacement, a generator seeded with
    `seed`). With fewer than two seeds there is no interval: lo and hi are NaN."""
    from scipy.stats import bootstrap

    values = np.asarray(values, dtype=float)
    n = values.shape[0]
    flat = values.reshape(n, -1)
    shape = values.shape[1:]
    centre = statistic(flat, axis=0)
    if n < 2:
        nan = np.full(flat.shape[1], np.nan)
        return centre.reshape(shape), nan.reshape(shape), nan.reshape(shape)
    # percentile: identical seeds give an interval of exactly zero width (BCa is undefined)
    ci = bootstrap((flat,), statistic, n_resamples=n_resamples, confidence_level=level,
                   method="percentile", axis=0, vectorized=True,
                   rng=np.random.default_rng(seed)).confidence_interval
    lo, hi = np.asarray(ci.low, dtype=float), np.asarray(ci.high, dtype=float)
    return centre.reshape(shape), lo.reshape(shape), hi.reshape(shape)


def bootstrap_mean_ci(values, n_resamples: int = BOOTSTRAP_RESAMPLES, level: float = 0.95,
                      seed: int = BOOTSTRAP_SEED):
    """Mean over axis 0 (the seeds) and its percentile bootstrap interval (scipy.stats.
    bootstrap). values: (n_seeds,) or (n_seeds, n_points). Returns mean, lo, hi; lo and hi
    are NaN for one seed. Identical seeds give an interval of exactly zero width."""
    return _bootstrap(values, np.mean, n_resamples, level, seed)


def bootstrap_median_ci(values, n_resamples: int = BOOTSTRAP_RESAMPLES, level: float = 0.95,
                        seed: int = BOOTSTRAP_SEED):
    """As `bootstrap_mean_ci`, for the median: robust to one seed far from the others."""
    return _bootstrap(values, np.median, n_resamples, level, seed)


def _fmt(v, digits: int) -> str:
    return "—" if v is None or np.isnan(v) else f"{v:.{digits}f}"


def _median_of_reached(times: pd.Series) -> tuple[float, int, int]:
    """Median over the seeds that got there, how many did, and of how many."""
    got = times.dropna()
    return (float(got.median()) if len(got) else float("nan")), len(got), len(times)


def _median_k_of_n(times: pd.Series, digits: int = 1) -> str:
    med, k, n = _median_of_reached(times)
    return f"{_fmt(med, digits)} ({k}/{n})"


def reached_k_of_n(g: pd.DataFrame) -> str:
    """`2 of 3 reached`: how many of a group's runs end with a policy that reaches the goal."""
    return f"{int(g.reached_goal.sum())} of {len(g)} reached"


def _gap_cell(gap: float) -> str:
    return NOT_REACHED if np.isnan(gap) else f"{gap:.2f}"


def seed_table(runs: pd.DataFrame) -> str:
    """Markdown table: one row per run (a run that misses the goal: "goal not reached" for
    its gap), then the median per task/agent: return and gap over the runs that reach the
    goal (k of n reached), times over the seeds that got there (k/n)."""
    table = per_run(runs)
    head = ("| task | agent | seed | final return | gap to optimum % | time to goal (s) | "
            "time to 5 % (s) | time to 2 % (s) | nodes | wall (s) |")
    lines = [head, "|" + "---|" * 10]
    for _, r in table.iterrows():
        lines.append(f"| {r.task} | {r.agent} | {r.seed} | {r.final_return:.4f} | "
                     f"{_gap_cell(r.gap_percent)} | {_fmt(r.time_to_goal, 1)} | "
                     f"{_fmt(r.time_to_5pct, 1)} | {_fmt(r.time_to_2pct, 1)} | "
                     f"{r.n_nodes} | {r.wall_time:.1f} |")
    for (task, agent), g in table.groupby(["task", "agent"]):
        reached = g[g.reached_goal]
        ret = f"{reached.final_return.median():.4f}" if len(reached) else "—"
        gap = _gap_cell(reached.gap_percent.median() if len(reached) else float("nan"))
        lines.append(f"| **{task}** | **{agent}** | median ({reached_k_of_n(g)}) | "
                     f"{ret} | {gap} | "
                     f"{_median_k_of_n(g.time_to_goal)} | {_median_k_of_n(g.time_to_5pct)} | "
                     f"{_median_k_of_n(g.time_to_2pct)} | {g.n_nodes.median():.0f} | "
                     f"{g.wall_time.median():.1f} |")
    lines.append("\nmedian rows: final return and gap over the runs whose final policy "
                 "reaches the goal (k of n reached; a run that misses it has no gap, its "
                 "return is cut off by the episode time); times over the seeds that got "
                 "there (k/n); nodes and wall time over all runs")
    lines.append(f"optimal return (oracle): {_optima_note(table)}")
    return "\n".join(lines)


def agent_summary(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per task and agent preset (SUMMARY_SCHEMA columns): the final return and
    the gaps over the seeds whose final policy reaches the goal (n_reached_goal of n_seeds;
    NaN where none does)."""
    rows = []
    for (task, agent), g in per_run(runs).groupby(["task", "agent"]):
        optimal = float(g.optimal_return.median())
        reached = g[g.reached_goal]
        mean, lo, hi = _over_reached(bootstrap_mean_ci, reached.final_return)
        row = {"task": task, "agent": agent, "n_seeds": len(g), "optimal_return": optimal,
               "final_return_mean": mean, "final_return_ci_low": lo,
               "final_return_ci_high": hi, "final_return_ci_half_width": (hi - lo) / 2.0,
               "gap_percent": float(gap_percent_of(mean, optimal))}
        med, lo, hi = _over_reached(bootstrap_median_ci, reached.gap_percent)
        row |= {"gap_percent_median": med, "gap_percent_median_ci_low": lo,
                "gap_percent_median_ci_high": hi, "n_reached_goal": len(reached)}
        row["time_to_goal_median"], row["n_found_goal"], _ = _median_of_reached(g.time_to_goal)
        for gap in GAP_THRESHOLDS:
            med, k, _ = _median_of_reached(g[f"time_to_{_pct(gap)}"])
            row[f"time_to_{_pct(gap)}_median"] = med
            row[f"n_within_{_pct(gap)}"] = k
        row["n_nodes_median"] = float(g.n_nodes.median())
        row["wall_time_median"] = float(g.wall_time.median())
        row["oracle_converged"] = bool(g.oracle_converged.all())
        row["optimal_kind"] = "; ".join(sorted(set(g.optimal_kind)))
        rows.append(row)
    return pd.DataFrame(rows, columns=SUMMARY_SCHEMA.names)


def _over_reached(statistic, values: pd.Series) -> tuple[float, float, float]:
    """`statistic`'s centre and interval over the seeds that reached the goal; NaN for none."""
    if values.empty:
        return float("nan"), float("nan"), float("nan")
    centre, lo, hi = statistic(values.to_numpy())
    return float(centre), float(lo), float(hi)


def summary_table(summary: pd.DataFrame) -> pa.Table:
    return pa.Table.from_pandas(summary, schema=SUMMARY_SCHEMA, preserve_index=False)


def _with_interval(centre: float, lo: float, hi: float, digits: int, spread: bool) -> str:
    """`centre ± half` (spread) or `centre [lo, hi]`; the centre alone where there is no
    interval (one seed), "goal not reached" where there is no centre (no seed reached)."""
    if np.isnan(centre):
        return NOT_REACHED
    if np.isnan(lo) or np.isnan(hi):
        return f"{centre:.{digits}f}"
    return (f"{centre:.{digits}f} ± {(hi - lo) / 2:.{digits}f}" if spread
            else f"{centre:.{digits}f} [{lo:.{digits}f}, {hi:.{digits}f}]")


def summary_markdown(summary: pd.DataFrame) -> str:
    times = " | ".join(f"time to {g:g} % (s)" for g in GAP_THRESHOLDS)
    lines = [f"| task | agent | seeds | reach the goal | their final return (mean ± 95 % CI) | "
             f"gap of that mean % | their final gap %, median [95 % CI] | first goal (s) | "
             f"{times} | nodes | wall per run (s) |",
             "|" + "---|" * (10 + len(GAP_THRESHOLDS))]
    for _, r in summary.iterrows():
        cells = [str(r.task), str(r.agent), str(r.n_seeds),
                 f"{r.n_reached_goal} of {r.n_seeds} reached",
                 _with_interval(r.final_return_mean, r.final_return_ci_low,
                                r.final_return_ci_high, 4, spread=True),
                 _gap_cell(r.gap_percent),
                 _with_interval(r.gap_percent_median, r.gap_percent_median_ci_low,
                                r.gap_percent_median_ci_high, 2, spread=False),
                 f"{_fmt(r.time_to_goal_median, 1)} ({r.n_found_goal}/{r.n_seeds})"]
        cells += [f"{_fmt(r[f'time_to_{_pct(g)}_median'], 1)} "
                  f"({r[f'n_within_{_pct(g)}']}/{r.n_seeds})" for g in GAP_THRESHOLDS]
        cells += [f"{r.n_nodes_median:.0f}", f"{r.wall_time_median:.1f}"]
        lines.append("| " + " | ".join(cells) + " |")
    optima = _optima_note(summary)
    lines += ["", f"optimal return (oracle): {optima}. CI: percentile bootstrap over "
              f"seeds (scipy.stats.bootstrap, {BOOTSTRAP_RESAMPLES} resamples; none for one "
              "seed). Reach the goal: the final greedy policy; the final return, the gap of "
              "its mean and the median of the final gaps are over those seeds only (a seed "
              "that misses the goal has no gap: its return is cut off by the episode time); "
              "\"goal not reached\": none of the seeds did. Times: first evaluation reaching "
              "the goal / within the gap, median over the seeds that got there (k/n); "
              "nodes at the end and wall time: medians over all seeds."]
    if summary.agent.astype(str).str.contains(KNOWN_MAP, regex=False).any():
        lines += ["", f"Rows marked ({KNOWN_MAP}): OMPL's planners given the hidden world "
                  "(cost rate and obstacles), not learning agents. Their final return is "
                  "their path after the last planning budget, replayed in the true world by "
                  "the same evaluation; their times are planning wall time, not training "
                  "time; their nodes are the planner's tree."]
    return "\n".join(lines)
