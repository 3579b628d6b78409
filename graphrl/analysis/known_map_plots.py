"""Known-map planners against learning without a map (`graphrl known-map`).

One panel per task: each planner's replayed return against planning wall time (median over
the seeds whose path reaches the goal, with every seed's points), against two lines: the
optimum (oracle) and the graph agent's final return (median over its seeds that reach the
goal, after its whole training budget). The table gives, per task, each planner's return
after each planning budget and the graph agent's final return, both as gaps to the
optimum, with how many seeds reach the goal: a path that misses it has no gap.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib import rc_context

from graphrl.analysis.plots import STYLE, _figure, save_png_pdf
from graphrl.analysis.results import NOT_REACHED, gap_percent_of
from graphrl.planners_known_map import KNOWN_MAP

LEARNER = "graph"  # the learning agent drawn as a line: the graph agent (graph, graph_arm)


def _short(agent: str) -> str:
    """The planner's name without the label the legend's title already carries."""
    return agent.replace(f" ({KNOWN_MAP})", "")


def is_planner_row(agent: pd.Series) -> pd.Series:
    return agent.astype(str).str.contains(KNOWN_MAP, regex=False)


def _learner_finals(runs: pd.DataFrame) -> pd.DataFrame:
    """The graph agent's final evaluation per run (noise-free variant only)."""
    learners = runs[~is_planner_row(runs.agent)
                    & runs.agent.astype(str).str.fullmatch(r"graph(_arm)?")]
    last = learners.sort_values("training_time").groupby("run_dir").tail(1)
    return last


def _reached_median(g: pd.DataFrame) -> float:
    """The median return over the evaluations that reached the goal (NaN for none): a
    return cut off by the episode time is never averaged with one that is not."""
    ok = g.eval_return[g.eval_reached_goal.astype(bool)]
    return float(ok.median()) if len(ok) else float("nan")


def _reached_cells(ret: float, opt: float) -> str:
    if np.isnan(ret):
        return f"— | {NOT_REACHED}"
    return f"{ret:.4f} | {float(gap_percent_of(ret, opt)):.2f}"


def planner_points(runs: pd.DataFrame) -> pd.DataFrame:
    """Per task, planner and planning budget (its index, `episode`): the median planning
    time over seeds, the median replayed return over the seeds whose path reaches the
    goal (NaN for none), and how many those are."""
    p = runs[is_planner_row(runs.agent)]
    rows = []
    for (task, agent, budget), g in p.groupby(["task", "agent", "episode"], sort=True):
        opt = float(g.optimal_return.median())
        ret = _reached_median(g)
        rows.append({"task": task, "agent": agent, "budget": int(budget),
                     "planning_time": float(g.training_time.median()),
                     "return_median": ret, "gap_percent": float(gap_percent_of(ret, opt)),
                     "n_reached_goal": int(g.eval_reached_goal.sum()), "n_seeds": len(g),
                     "optimal_return": opt})
    return pd.DataFrame(rows)


def known_map_markdown(runs: pd.DataFrame) -> str:
    pts = planner_points(runs)
    finals = _learner_finals(runs)
    lines = ["| task | who | after | reach the goal | their return (median) | "
             "gap to optimum % |", "|---|---|---|---|---|---|"]
    for task in sorted(pts.task.unique()) if len(pts) else []:
        opt = float(pts[pts.task == task].optimal_return.median())
        for _, r in pts[pts.task == task].iterrows():
            lines.append(f"| {task} | {r.agent} | {r.planning_time:.0f} s of planning | "
                         f"{r.n_reached_goal} of {r.n_seeds} reached | "
                         f"{_reached_cells(r.return_median, opt)} |")
        f = finals[finals.task == task]
        if len(f):
            t = float(f.training_time.median())
            lines.append(f"| {task} | {f.agent.iloc[0]} (learns without the map) | "
                         f"{t:.0f} s of training | "
                         f"{int(f.eval_reached_goal.sum())} of {len(f)} reached | "
                         f"{_reached_cells(_reached_median(f), opt)} |")
        lines.append(f"| {task} | optimum (oracle) | | | {opt:.4f} | 0 |")
    lines += ["", f"Planners marked ({KNOWN_MAP}) are OMPL's, given the hidden world (cost "
              "rate and obstacles); their time is planning wall time on this machine, one run "
              "at a time, and each return is their path replayed in the true world by the "
              "evaluation every agent's greedy policy gets. The graph agent learns without "
              "the map; its row is its final greedy return after its training budget."]
    return "\n".join(lines)


def known_map_figure(runs: pd.DataFrame, title: str | None = None):
    pts = planner_points(runs)
    finals = _learner_finals(runs)
    planners = runs[is_planner_row(runs.agent)]
    tasks = sorted(pts.task.unique())
    fig, axes, _ = _figure(len(tasks), reached_panel=False)
    for ax, task in zip(axes, tasks, strict=True):
        opt = float(pts[pts.task == task].optimal_return.median())
        for i, (agent, g) in enumerate(pts[pts.task == task].groupby("agent", sort=True)):
            color = f"C{i}"
            seeds = planners[(planners.task == task) & (planners.agent == agent)]
            ax.plot(seeds.training_time, seeds.eval_return, linestyle="none", marker=".",
                    markersize=2.5, color=color, alpha=0.5)
            ax.plot(g.planning_time, g.return_median, marker="o", markersize=3, color=color,
                    label=f"{_short(agent)} (median over the seeds at the goal, "
                          f"n={int(g.n_seeds.max())})")
        ax.axhline(opt, color="black", linestyle="--", linewidth=0.8, label="optimal (oracle)")
        f = finals[finals.task == task]
        learner = _reached_median(f) if len(f) else float("nan")
        if not np.isnan(learner):
            ax.axhline(learner, color="C3", linestyle="-.",
                       linewidth=0.9, label=f"{f.agent.iloc[0]} (learner, no map): final, "
                                            f"{float(f.training_time.median()):.0f} s "
                                            "training (median)")
        ax.set_xscale("log")
        ax.set_xlabel("planning wall time (s)")
        ax.set_ylabel("return of the replayed path")
        seen = planners[planners.task == task]
        ok = seen.eval_return[seen.eval_reached_goal]
        # paths that reach the goal, down to 1.6 x the optimum (no path: about -20)
        low = max(float(ok.min()) if len(ok) else 1.6 * opt, 1.6 * opt)
        if not np.isnan(learner):
            low = min(low, learner)
        bottom = min(low, 1.05 * opt) - 0.02 * abs(opt)
        ax.set_ylim(bottom, opt + 0.05 * abs(opt))
        if float(seen.eval_return.min()) < bottom:  # say so: points leave the axis
            note = (f"axis cut at {bottom:.2f} (points down to "
                    f"{float(seen.eval_return.min()):.1f})").replace("-", "\u2212")
            ax.plot([], [], linestyle="none", label=note)
        ax.set_title(task if len(tasks) > 1 else None)
        ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.33), ncol=1, frameon=False,
                  title="known-map planners (NOT learners) and a learner",
                  title_fontsize=7)
    if title:
        fig.suptitle(title, fontsize=8)
    return fig


def write_known_map(runs: pd.DataFrame, out: Path, name: str,
                    title: str | None = None) -> list[Path]:
    written = []
    with rc_context(STYLE):
        written += save_png_pdf(known_map_figure(runs, title), out, name)
    return written


def has_planner_runs(runs: pd.DataFrame) -> bool:
    return bool(len(runs)) and bool(np.any(is_planner_row(runs.agent)))
