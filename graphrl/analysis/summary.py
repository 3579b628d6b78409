"""Collect finished runs and tabulate them: per seed with a median row (`graphrl summary`),
and per agent preset with bootstrap confidence intervals (`graphrl plot`)."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa

from graphrl.analysis.results import COLLECTED_SCHEMA, SUMMARY_SCHEMA, gap_percent_of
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
    """One row per run: final return, gap, first times to the goal and to within
    GAP_THRESHOLDS % of the optimum (NaN if never), nodes at the end, wall time."""
    rows = []
    for run_dir, run in runs.groupby("run_dir", sort=False):
        run = run.sort_values("training_time", kind="stable")
        last = run.iloc[-1]
        row = {
            "task": last["task"], "agent": _group(last), "seed": int(last["seed"]),
            "final_return": last["eval_return"], "optimal_return": last["optimal_return"],
            "gap_percent": gap_percent_of(last["eval_return"], last["optimal_return"]),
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
    """As `bootstrap_mean_ci`, for the median: robust to a seed that never reaches the goal."""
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


def seed_table(runs: pd.DataFrame) -> str:
    """Markdown table: one row per run, then the median per task/agent (the time columns
    are medians over the seeds that got there, with k/n how many did)."""
    table = per_run(runs)
    head = ("| task | agent | seed | final return | gap to optimum % | time to goal (s) | "
            "time to 5 % (s) | time to 2 % (s) | nodes | wall (s) |")
    lines = [head, "|" + "---|" * 10]
    for _, r in table.iterrows():
        lines.append(f"| {r.task} | {r.agent} | {r.seed} | {r.final_return:.4f} | "
                     f"{r.gap_percent:.2f} | {_fmt(r.time_to_goal, 1)} | "
                     f"{_fmt(r.time_to_5pct, 1)} | {_fmt(r.time_to_2pct, 1)} | "
                     f"{r.n_nodes} | {r.wall_time:.1f} |")
    for (task, agent), g in table.groupby(["task", "agent"]):
        lines.append(f"| **{task}** | **{agent}** | median of {len(g)} "
                     f"({int(g.reached_goal.sum())}/{len(g)} reach the goal) | "
                     f"{g.final_return.median():.4f} | {g.gap_percent.median():.2f} | "
                     f"{_median_k_of_n(g.time_to_goal)} | {_median_k_of_n(g.time_to_5pct)} | "
                     f"{_median_k_of_n(g.time_to_2pct)} | {g.n_nodes.median():.0f} | "
                     f"{g.wall_time.median():.1f} |")
    lines.append("\ntime columns of the median rows: median over the seeds that got there "
                 "(k/n of them)")
    lines.append(f"optimal return (oracle): {_optima_note(table)}")
    return "\n".join(lines)


def agent_summary(runs: pd.DataFrame) -> pd.DataFrame:
    """One row per task and agent preset (SUMMARY_SCHEMA columns)."""
    rows = []
    for (task, agent), g in per_run(runs).groupby(["task", "agent"]):
        optimal = float(g.optimal_return.median())
        mean, lo, hi = bootstrap_mean_ci(g.final_return.to_numpy())
        row = {"task": task, "agent": agent, "n_seeds": len(g), "optimal_return": optimal,
               "final_return_mean": float(mean), "final_return_ci_low": float(lo),
               "final_return_ci_high": float(hi),
               "final_return_ci_half_width": float(hi - lo) / 2.0,
               "gap_percent": float(gap_percent_of(mean, optimal))}
        med, lo, hi = bootstrap_median_ci(g.gap_percent.to_numpy())
        row |= {"gap_percent_median": float(med), "gap_percent_median_ci_low": float(lo),
                "gap_percent_median_ci_high": float(hi),
                "n_reached_goal": int(g.reached_goal.sum())}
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


def summary_table(summary: pd.DataFrame) -> pa.Table:
    return pa.Table.from_pandas(summary, schema=SUMMARY_SCHEMA, preserve_index=False)


def summary_markdown(summary: pd.DataFrame) -> str:
    times = " | ".join(f"time to {g:g} % (s)" for g in GAP_THRESHOLDS)
    lines = [f"| task | agent | seeds | final return (mean ± 95 % CI) | gap to optimum % | "
             f"final gap %, median [95 % CI] | reach the goal | first goal (s) | "
             f"{times} | nodes | wall per run (s) |",
             "|" + "---|" * (10 + len(GAP_THRESHOLDS))]
    for _, r in summary.iterrows():
        cells = [str(r.task), str(r.agent), str(r.n_seeds),
                 # one seed: no interval to print
                 f"{r.final_return_mean:.4f}" + (
                     f" ± {r.final_return_ci_half_width:.4f}" if r.n_seeds > 1 else ""),
                 f"{r.gap_percent:.2f}",
                 f"{r.gap_percent_median:.2f}" + (
                     f" [{r.gap_percent_median_ci_low:.2f}, {r.gap_percent_median_ci_high:.2f}]"
                     if r.n_seeds > 1 else ""),
                 f"{r.n_reached_goal}/{r.n_seeds}",
                 f"{_fmt(r.time_to_goal_median, 1)} ({r.n_found_goal}/{r.n_seeds})"]
        cells += [f"{_fmt(r[f'time_to_{_pct(g)}_median'], 1)} "
                  f"({r[f'n_within_{_pct(g)}']}/{r.n_seeds})" for g in GAP_THRESHOLDS]
        cells += [f"{r.n_nodes_median:.0f}", f"{r.wall_time_median:.1f}"]
        lines.append("| " + " | ".join(cells) + " |")
    optima = _optima_note(summary)
    lines += ["", f"optimal return (oracle): {optima}. CI: percentile bootstrap over "
              f"seeds (scipy.stats.bootstrap, {BOOTSTRAP_RESAMPLES} resamples; none for one "
              "seed); gap of the mean final return, and the "
              "median of the seeds' final gaps with its CI; reach the goal: final greedy "
              "policy; times: first evaluation reaching the goal / within the gap, median "
              "over the seeds that got there (k/n); "
              "nodes at the end and wall time: medians."]
    if summary.agent.astype(str).str.contains(KNOWN_MAP, regex=False).any():
        lines += ["", f"Rows marked ({KNOWN_MAP}): OMPL's planners given the hidden world "
                  "(cost rate and obstacles), not learning agents. Their final return is "
                  "their path after the last planning budget, replayed in the true world by "
                  "the same evaluation; their times are planning wall time, not training "
                  "time; their nodes are the planner's tree."]
    return "\n".join(lines)
