"""Learning-curve figures for `graphrl plot`: greedy evaluation return over training time,
mean over seeds per agent preset with a 95 % bootstrap band, against the oracle optimum.

A return whose evaluation did not reach the goal is cut off by the episode time: it is no
distance to the optimum and is never averaged with one that is. At each time the curve
(return or gap) is the statistic over the seeds whose greedy policy reaches the goal then,
and is absent where none does; a panel below shows how many of the seeds still running
that is (k of n), so a curve drawn from few seeds is seen to be."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib import rc_context
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from graphrl.analysis.summary import (
    GAP_THRESHOLDS,
    bootstrap_mean_ci,
    bootstrap_median_ci,
    gap_percent_of,
)
from graphrl.files import atomic_write
from graphrl.planners_known_map import KNOWN_MAP

STATISTICS = {"mean": bootstrap_mean_ci, "median": bootstrap_median_ci}
END_SLACK = 0.01  # runs ending within this fraction of a group's longest run count as full

COLUMN = (3.5, 2.6)  # inches: one column of a two-column paper
DPI = 300
Y_CUT = 1.6          # return axis cut at Y_CUT x optimum (before the goal is found, ~ -20)
GAP_FLOOR = 0.1      # % : gaps at or below this (or negative) are drawn at the floor
STYLE = {"font.size": 7, "axes.titlesize": 7, "axes.labelsize": 7, "legend.fontsize": 7,
         "xtick.labelsize": 7, "ytick.labelsize": 7, "lines.linewidth": 1.0,
         "axes.linewidth": 0.6, "pdf.fonttype": 42, "savefig.bbox": "tight",
         "savefig.pad_inches": 0.02}


def step_resample(times, values, grid) -> np.ndarray:
    """A run's evaluations as a step function on grid: the value of the last evaluation at
    or before t; before the first evaluation, the first value."""
    times = np.asarray(times, dtype=float)
    values = np.asarray(values, dtype=float)
    order = np.argsort(times, kind="stable")
    times, values = times[order], values[order]
    idx = np.searchsorted(times, np.asarray(grid, dtype=float), side="right") - 1
    return values[np.clip(idx, 0, None)]


def agent_curves(runs: pd.DataFrame, statistic: str = "mean") -> list[dict]:
    """Per task and group (an agent preset, and the keys in which its config differs from
    the other groups): the time grid (every evaluation time, up to the end of the group's
    longest run), the seeds' step functions on it (NaN where a seed has ended or its policy
    misses the goal), their statistic and 95 % bootstrap band over the seeds still running
    whose policy reaches the goal at each time (NaN where none does), how many those are
    (`n_reached`) of how many are running (`n_running`), and the group's own optimum."""
    curves = []
    key = "group" if "group" in runs else "agent"
    for (task, agent), group in runs.groupby(["task", key], sort=True):
        per = [r for _, r in group.groupby("run_dir", sort=True)]
        ends = np.array([r.training_time.max() for r in per])
        t_end = float(ends.max())
        grid = np.unique(np.concatenate([[0.0, t_end], group.training_time.to_numpy()]))
        grid = grid[grid <= t_end]
        ys = np.stack([step_resample(r.training_time, r.eval_return, grid) for r in per])
        reached = np.stack([step_resample(r.training_time, r.eval_reached_goal.astype(float),
                                          grid) for r in per]) > 0.5
        mean, lo, hi = (np.full(len(grid), np.nan) for _ in range(3))
        # one stretch per set of runs still going: all of them up to the shortest one's end
        # (a run that ended within 1 % of the longest one ran its budget: its last
        # episode merely stopped a little earlier)
        ends = np.where(ends >= (1.0 - END_SLACK) * t_end, t_end, ends)
        running = ends[None, :] >= grid[:, None]
        running[0] = True
        counted = running & reached.T  # (time, seed): a return at the goal, of a running seed
        for pattern in np.unique(counted, axis=0):
            if not pattern.any():
                continue  # no seed at the goal: no curve there
            at = np.all(counted == pattern, axis=1)
            m, low, high = STATISTICS[statistic](ys[np.ix_(pattern, at)])
            mean[at], lo[at], hi[at] = m, low, high
        ys = np.where(counted.T, ys, np.nan)
        curves.append({"task": task, "agent": agent, "n": len(per), "grid": grid, "runs": ys,
                       "statistic": statistic, "n_reached": counted.sum(axis=1),
                       "n_running": running.sum(axis=1),
                       "mean": mean, "lo": lo, "hi": hi,
                       "optimal": float(group.optimal_return.median()),
                       "optimal_kind": (str(group.optimal_kind.iloc[0])
                                        if "optimal_kind" in group else "oracle")})
    return curves


def save_figure(fig: Figure, path: Path) -> None:
    """Write atomically (temp file in the same directory, then rename), without
    timestamps so the same data gives the same file."""
    fmt = path.suffix.lstrip(".")
    metadata = {"CreationDate": None} if fmt == "pdf" else {"Software": None}
    atomic_write(path, lambda tmp: fig.savefig(tmp, format=fmt, dpi=DPI, metadata=metadata))


def save_png_pdf(fig: Figure, out: Path, stem: str) -> list[Path]:
    """`save_figure` as OUT/STEM.png and OUT/STEM.pdf; returns both paths."""
    paths = [Path(out) / f"{stem}.{ext}" for ext in ("png", "pdf")]
    for path in paths:
        save_figure(fig, path)
    return paths


REACHED_PANEL = 0.9  # inches: the panel of the share of seeds reaching the goal


def _figure(n_tasks: int, reached_panel: bool = True) -> tuple[Figure, list, list]:
    """One column per task: the curves' axes on top, the share of seeds at the goal below
    (without `reached_panel`: one row, and None for the panels below)."""
    if not reached_panel:
        fig = Figure(figsize=(COLUMN[0] * n_tasks, COLUMN[1]), layout="constrained")
        FigureCanvasAgg(fig)
        return fig, list(fig.subplots(1, n_tasks, squeeze=False)[0]), [None] * n_tasks
    fig = Figure(figsize=(COLUMN[0] * n_tasks, COLUMN[1] + REACHED_PANEL), layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(2, n_tasks, squeeze=False, sharex="col",
                        gridspec_kw={"height_ratios": [COLUMN[1] - 0.8, REACHED_PANEL]})
    return fig, list(axes[0]), list(axes[1])


def reached_share(c: dict) -> np.ndarray:
    """The share of the running seeds whose greedy policy reaches the goal at each time."""
    return c["n_reached"] / np.maximum(c["n_running"], 1)


def _reached_panel(ax, cs: list[dict]) -> None:
    """k of n seeds at the goal over time: what each curve above is drawn from."""
    for i, c in enumerate(cs):
        ax.step(c["grid"], reached_share(c), where="post", color=_color(i),
                linestyle=_style(i))
    ax.set_ylim(-0.05, 1.05)
    ax.set_yticks([0, 0.5, 1])
    ax.set_yticklabels(["0", "½", "all"])
    ax.set_ylabel("seeds at\nthe goal")
    ax.set_xlabel("training time (s of agent movement)")


def _tasks(curves: list[dict]) -> list[str]:
    return sorted({c["task"] for c in curves})


# Okabe & Ito's colour-blind-safe palette (black is the optimum's line); no pink and
# brown pair to confuse
PALETTE = ("#0072B2", "#E69F00", "#009E73", "#D55E00", "#CC79A7", "#56B4E9", "#F0E442")


def _color(i: int) -> str:
    return PALETTE[i % len(PALETTE)]


def _style(i: int) -> str:
    """Solid for the first curves, then dashed, then dotted: the palette repeats."""
    return ("-", "--", ":")[(i // len(PALETTE)) % 3]


def _finite(*arrays) -> np.ndarray:
    """The finite values of the arrays (a one-seed curve has no band: NaN)."""
    values = np.concatenate([np.ravel(a) for a in arrays])
    return values[np.isfinite(values)]


def _label(c: dict) -> str:
    return f"{c['agent']} (n={c['n']})"


def curves_figure(curves: list[dict], title: str | None = None) -> Figure:
    tasks = _tasks(curves)
    fig, axes, shares = _figure(len(tasks))
    for ax, share, task in zip(axes, shares, tasks, strict=True):
        cs = [c for c in curves if c["task"] == task]
        optima = [c["optimal"] for c in cs]
        shared = bool(np.allclose(optima, optima[0], rtol=1e-12, atol=0.0))
        opt = optima[0] if shared else float(min(optima))
        cut = Y_CUT * opt
        for i, c in enumerate(cs):
            color = _color(i)
            ax.fill_between(c["grid"], c["lo"], c["hi"], step="post", color=color,
                            alpha=0.25, linewidth=0)
            ax.step(c["grid"], c["mean"], where="post", color=color, label=_label(c),
                    linestyle=_style(i))
            if opt < 0:  # where the curve is below the axis cut: a thick bar at the cut
                ax.step(c["grid"], np.where(c["mean"] < cut, cut, np.nan), where="post",
                        color=color, linewidth=3.0, clip_on=False, solid_capstyle="butt")
            if not shared:  # each group against its own optimum
                ax.axhline(c["optimal"], color=color, linestyle="--", linewidth=0.8,
                           label=f"optimal return ({c['agent']})")
        t_max = max(c["grid"][-1] for c in cs)
        if shared:
            kinds = sorted({c.get("optimal_kind", "oracle") for c in cs})
            ax.axhline(opt, color="black", linestyle="--", linewidth=0.8,
                       label="optimal return\n(" + ";\n".join(k.replace("; ", ";\n")
                                                            for k in kinds) + ")")
        ax.set_xlim(0, t_max)
        lowest = min((float(v.min()) for c in cs if len(v := _finite(c["lo"], c["mean"]))),
                     default=opt)
        if opt < 0:
            top = max([*optima, *(float(v.max()) for c in cs
                                  if len(v := _finite(c["hi"], c["mean"])))])
            ax.set_ylim(cut, top + 0.05 * abs(opt))
            if lowest < cut:  # say so in the legend: curves leave the axis
                note = (f"thick bar: below the axis cut\n({Y_CUT:g} × optimum; down to "
                        f"{lowest:.1f})").replace("-", "\u2212")
                ax.plot([], [], linestyle="none", label=note)
        _reached_panel(share, cs)
        _finish(ax, share, "greedy evaluation return", task if len(tasks) > 1 else None,
                cs[0]["statistic"])
    if title:
        fig.suptitle(title, fontsize=8)
    return fig


def _finish(ax, below, ylabel: str, title: str | None, statistic: str = "mean") -> None:
    ax.set_ylabel(ylabel)
    if title:
        ax.set_title(title)
    _legend(below, ax, statistic)


def _legend(below, ax, statistic: str = "mean") -> None:
    """Below the lower panel, so no curve is ever hidden behind it at column width."""
    handles, labels = ax.get_legend_handles_labels()
    # one column when there are many curves: two columns of long labels overlap the
    # neighbouring panel
    ncol = 2 if len(handles) <= 9 else 1
    below.legend(handles, labels, loc="upper center", bbox_to_anchor=(0.5, -0.55), ncol=ncol,
                 frameon=False, title=f"{statistic} over the seeds at the goal, 95 % "
                 "bootstrap CI (2+ seeds)", title_fontsize=7, handlelength=1.5,
                 columnspacing=1.2)


def gap_figure(curves: list[dict], title: str | None = None) -> Figure:
    """Gap of the mean return to the optimum in % (log axis), over the seeds at the goal:
    nothing cut."""
    tasks = _tasks(curves)
    fig, axes, shares = _figure(len(tasks))
    for ax, share, task in zip(axes, shares, tasks, strict=True):
        cs = [c for c in curves if c["task"] == task]
        for i, c in enumerate(cs):
            color = _color(i)

            def gap(y, c=c):
                return np.maximum(gap_percent_of(y, c["optimal"]), GAP_FLOOR)

            # a lower return is a larger gap: the band's edges swap
            ax.fill_between(c["grid"], gap(c["hi"]), gap(c["lo"]), step="post", color=color,
                            alpha=0.25, linewidth=0)
            ax.step(c["grid"], gap(c["mean"]), where="post", color=color, label=_label(c),
                    linestyle=_style(i))
        for g in GAP_THRESHOLDS:
            ax.axhline(g, color="0.6", linestyle=":", linewidth=0.7)
            ax.text(1.0, g, f" {g:g} %", transform=ax.get_yaxis_transform(), va="center",
                    ha="left", fontsize=6.5, color="0.4")
        ax.set_yscale("log")
        ax.set_xlim(0, max(c["grid"][-1] for c in cs))
        _reached_panel(share, cs)
        _finish(ax, share, "gap to optimum (%)", task if len(tasks) > 1 else None,
                cs[0]["statistic"])
    if title:
        fig.suptitle(title, fontsize=8)
    return fig


def write_figures(runs: pd.DataFrame, out: Path, name: str,
                  title: str | None = None, statistic: str = "mean") -> list[Path]:
    """<name>.png/.pdf (return) and <name>_gap.png/.pdf (log gap) in out."""
    planners = runs.agent.astype(str).str.contains(KNOWN_MAP, regex=False)
    if planners.any() and not planners.all():
        # a known-map planner's x-axis is planning time, not training time: its curve is
        # `graphrl known-map`'s figure; its row stays in the summary table
        runs = runs[~planners]
    curves = agent_curves(runs, statistic)
    written = []
    with rc_context(STYLE):
        for stem, make in ((name, curves_figure), (f"{name}_gap", gap_figure)):
            written += save_png_pdf(make(curves, title), out, stem)
    return written
