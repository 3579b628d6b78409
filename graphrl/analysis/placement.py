"""Where the graph agent puts its nodes (the claims of the paper's Fig. 2): the share of
nodes near the optimal route, inside puddles, and in the upper-left part of the box, over
training time, from a run's final graph and the node counts of its evaluations.

Analysis only: it reads the hidden cost rate, as the oracle does, never the agent.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pandas as pd
import pyarrow as pa
import pyarrow.parquet as pq

from graphrl.oracle import REFINE_SPACINGS
from graphrl.oracle.fmm import solve_time_to_goal
from graphrl.oracle.path import descend, refine, resample

ROUTE_RADIUS = 0.1      # "near the optimal route": within this distance of it
ROUTE_GRID = 501        # fast-marching grid of the route (its cell, 0.002, << ROUTE_RADIUS)
# "the upper left part" of Fig. 2, on our maze: the pocket above W3 (x <= 0.55, y >= 0.89,
# between W3's upper edge and the box's top), off every short route to the goal
UPPER_LEFT = (np.array([0.0, 0.89]), np.array([0.55, 1.0]))
TIMES = (100.0, 200.0, 400.0)  # training times of the table (and the end)
# `route_of` on puddle_maze on a free core: 13 s (its 501² grid, then 2 x 4000 refinement
# sweeps, most of it); `graphrl placement` of one run: 19 s, 6 s once the route is cached
ROUTE_SECONDS = "15 s"
ROUTE_CACHE = Path("outputs/.cache/route")  # relative to where graphrl is started, as report's


def optimal_route(cost_rate, goal_signed_distance, lo, hi, start, blocked=None,
                  grid: int = ROUTE_GRID, in_goal=None, v_max: float = 1.0) -> np.ndarray:
    """The optimal route as a polyline: steepest descent of the fast-marching time-to-goal
    from the start, then (given `in_goal`) refined in continuous space as the oracle does
    (the grid's descent follows its 8 directions, up to ~0.07 off the optimum here)."""
    T, axes = solve_time_to_goal(cost_rate, goal_signed_distance, lo, hi, (grid,) * len(lo),
                                 blocked)
    w = np.vstack([np.asarray(start, dtype=float)[None], descend(T, axes, start)])
    if in_goal is None:
        return w
    rng = np.random.default_rng(0)
    for spacing in REFINE_SPACINGS:
        try:
            w, _ = refine(resample(w, spacing), cost_rate, blocked, in_goal, np.asarray(lo),
                          np.asarray(hi), v_max, rng, step=spacing / 2)
        except ValueError:  # a resampled segment grazes an obstacle: keep the last path
            continue
    return w


def route_of(task) -> np.ndarray:
    """The task's optimal route (`optimal_route`, refined)."""
    p = task.prior
    return optimal_route(task.cost_rate, p.goal.signed_distance, p.lo, p.hi, p.start,
                         task.blocked, in_goal=p.in_goal, v_max=p.v_max)


def route_file(task, task_cfg: dict, cache: Path) -> Path:
    """Where `cached_route` keeps the route of a task config: by the config's fingerprint."""
    from graphrl.analysis.results import fingerprint

    return Path(cache) / f"{task.name}-{fingerprint({'task': task_cfg, 'grid': ROUTE_GRID})}.npy"


def cached_route(task, task_cfg: dict, cache: Path | None, note: Callable[[str], None],
                 warn: Callable[[str], None] | None = None) -> np.ndarray:
    """The optimal route of a task config, read from `cache` or computed and written there
    (`route_of`, ROUTE_SECONDS); `note` is told before it is computed, `warn` (default:
    `note`) of an unreadable cache file."""
    path = route_file(task, task_cfg, cache) if cache is not None and task_cfg else None
    if path is not None and path.is_file():
        try:
            return np.load(path)
        except (OSError, ValueError):
            (warn or note)(f"warning: {path}: unreadable, computing the route again")
    note(f"the optimal route of {task.name}: fast marching, then path refinement, about "
         f"{ROUTE_SECONDS} the first time" + (f" (then cached in {cache})" if path else ""))
    route = route_of(task)
    if path is not None:
        from graphrl.files import atomic_write

        def write(tmp: str) -> None:
            with open(tmp, "wb") as f:
                np.save(f, route)
        atomic_write(path, write)
    return route


def distance_to_polyline(points: np.ndarray, line: np.ndarray) -> np.ndarray:
    """Euclidean distance of each point (n, d) to the polyline (m, d)."""
    points = np.asarray(points, dtype=float)
    a, b = line[:-1], line[1:]
    ab = b - a
    length2 = np.maximum(np.sum(ab * ab, axis=1), 1e-300)
    t = np.clip(np.einsum("nsd,sd->ns", points[:, None, :] - a[None], ab) / length2, 0, 1)
    foot = a[None] + t[..., None] * ab[None]
    return np.sqrt(np.min(np.sum((points[:, None, :] - foot) ** 2, axis=-1), axis=1))


def shares(points: np.ndarray, route: np.ndarray,
           cost_rate: Callable[[np.ndarray], np.ndarray]) -> dict[str, float]:
    """Shares of the points near the route, inside a puddle (cost rate > 1), upper left."""
    if not len(points):
        return {"near_route": np.nan, "in_puddle": np.nan, "upper_left": np.nan}
    lo, hi = UPPER_LEFT
    return {"near_route": float(np.mean(distance_to_polyline(points, route) <= ROUTE_RADIUS)),
            "in_puddle": float(np.mean(cost_rate(points) > 1.0)),
            "upper_left": float(np.mean(np.all((points >= lo) & (points <= hi), axis=1)))}


def area_shares(route: np.ndarray, cost_rate, lo, hi, n: int = 200) -> dict[str, float]:
    """The same shares for nodes spread uniformly over the box (what 'no preference' is)."""
    axes = [np.linspace(lo[i], hi[i], n) for i in range(len(lo))]
    grid = np.stack([m.reshape(-1) for m in np.meshgrid(*axes, indexing="ij")], axis=1)
    return shares(grid, route, cost_rate)


def run_graphs(run_dir: Path, times=TIMES) -> list[tuple[str, float, np.ndarray]]:
    """(label, training time, node positions) of a run's graph at the first evaluation that
    reached the goal ("first goal", Fig. 2(b)), at each of `times`, and at the end.

    Nodes are never removed and are stored in the order they were inserted, so the graph
    at an evaluation is the first `n_nodes` rows of the final graph (metrics.parquet has
    n_nodes at every evaluation): one run gives the whole history, without snapshots.
    """
    run_dir = Path(run_dir)
    pos = _positions(run_dir / "graph_nodes.parquet")
    m = pq.read_table(run_dir / "metrics.parquet",
                      columns=["training_time", "n_nodes", "eval_reached_goal"])
    t_eval, n_eval = m.column(0).to_numpy(), m.column(1).to_numpy()
    out = []
    goal = np.flatnonzero(m.column(2).to_numpy(zero_copy_only=False))
    if len(goal):
        out.append(("first goal", float(t_eval[goal[0]]), pos[: int(n_eval[goal[0]])]))
    # a time's graph is the one of the last evaluation before it; before the first goal
    # evaluations can lie far apart (episodes run to their time limit), so that graph
    # could be much older than the time: the "first goal" row stands for that phase
    first_goal = t_eval[goal[0]] if len(goal) else -np.inf
    for t in times:
        before = np.flatnonzero(t_eval <= t + 1e-9)
        if len(before) and t < t_eval.max() and t >= first_goal:
            out.append((f"{t:g}", float(t), pos[: int(n_eval[before[-1]])]))
    out.append(("end", float(np.round(t_eval.max())), pos))
    return out


def _positions(path: Path) -> np.ndarray:
    t = pq.read_table(path)
    cols = sorted((c for c in t.column_names if re.fullmatch(r"x\d+", c)),
                  key=lambda c: int(c[1:]))
    return np.stack([t.column(c).to_numpy() for c in cols], axis=1)


# `graphrl placement`'s table: one row per run and point of training
PLACEMENT_SCHEMA = pa.schema([
    ("task", pa.string()), ("agent", pa.string()), ("seed", pa.int64()), ("when", pa.string()),
    ("training_time", pa.float64()), ("n_nodes", pa.int64()), ("near_route", pa.float64()),
    ("in_puddle", pa.float64()), ("upper_left", pa.float64()), ("run_dir", pa.string())])


def placement_table(df: pd.DataFrame) -> pa.Table:
    return pa.Table.from_pandas(df[PLACEMENT_SCHEMA.names], schema=PLACEMENT_SCHEMA,
                                preserve_index=False)


def placement_rows(run_dir: Path, route: np.ndarray, cost_rate) -> list[dict]:
    meta = json.loads((Path(run_dir) / "run.json").read_text())
    rows = []
    for label, t, pts in run_graphs(run_dir):
        rows.append({"task": meta["task"], "agent": meta["agent"], "seed": int(meta["seed"]),
                     "when": label, "training_time": t, "n_nodes": len(pts)}
                    | shares(pts, route, cost_rate))
    return rows


def placement_markdown(df: pd.DataFrame, uniform: dict[str, float]) -> str:
    """Medians over seeds per agent and point of training (first goal, fixed times, end)."""
    lines = ["| task | agent | when | training time (s) | seeds | nodes | near route (≤ "
             f"{ROUTE_RADIUS:g}) % | in puddles % | upper left % |", "|" + "---|" * 9]
    for (task, agent), g in df.groupby(["task", "agent"]):
        for when in _order(g):
            h = g[g["when"] == when]
            lines.append(f"| {task} | {agent} | {when} | {h.training_time.median():.0f} | "
                         f"{len(h)} | {h.n_nodes.median():.0f} | "
                         f"{100 * h.near_route.median():.1f} | {100 * h.in_puddle.median():.1f}"
                         f" | {100 * h.upper_left.median():.1f} |")
    lines.append(f"| | uniform over the box | | | | | {100 * uniform['near_route']:.1f} | "
                 f"{100 * uniform['in_puddle']:.1f} | {100 * uniform['upper_left']:.1f} |")
    lines.append("\nmedians over seeds; first goal: the first evaluation whose greedy policy "
                 "reached the goal; the route: steepest descent of the fast-marching "
                 f"time-to-goal ({ROUTE_GRID}² grid), refined as the oracle refines its path; "
                 "in puddles: cost rate > 1; upper left: x ≤ 0.55, y ≥ 0.89 (on the maze the "
                 "pocket above W3); last row: the share of the box's area (nodes spread "
                 "uniformly).")
    return "\n".join(lines)


def _order(g: pd.DataFrame) -> list[str]:
    """first goal, then the fixed times, then end."""
    rank = {"first goal": -1.0, "end": np.inf}
    return sorted(g["when"].unique(), key=lambda w: rank.get(w, float(w) if w[0].isdigit()
                                                              else 0.0))


def write_placement_figure(df: pd.DataFrame, uniform: dict[str, dict[str, float]], out: Path,
                           name: str) -> list[Path]:
    """<name>.png/.pdf: per task, the median shares over training time, one line per agent
    and share, the box's area share dotted."""
    from matplotlib import rc_context

    from graphrl.analysis.plots import STYLE, _figure, save_png_pdf

    tasks = sorted(df.task.unique())
    kinds = (("near_route", "near route", "-"), ("in_puddle", "in puddles", "--"),
             ("upper_left", "upper left", ":"))
    written = []
    with rc_context(STYLE):
        fig, axes, _ = _figure(len(tasks), reached_panel=False)
        for ax, task in zip(axes, tasks, strict=True):
            d = df[df.task == task]
            for i, (agent, g) in enumerate(d.groupby("agent")):
                # one point per label: its median time and median shares over the seeds
                med = g.groupby("when")[["training_time"] + [k for k, _, _ in kinds]].median()
                med = med.loc[_order(g)].set_index("training_time")
                for key, label, style in kinds:
                    ax.plot(med.index, 100 * med[key], linestyle=style, color=f"C{i}",
                            marker=".", markersize=3, label=f"{agent}: {label}")
            for key, _label, style in kinds:
                ax.axhline(100 * uniform[task][key], color="0.6", linestyle=style,
                           linewidth=0.7)
            ax.set_xscale("log")
            ax.set_xlabel("training time (s)")
            ax.set_ylabel("share of nodes (%)")
            ax.set_title(f"{task} (grey: share of the box's area)")
            ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.27), ncol=2, frameon=False,
                      handlelength=2.0)
        written += save_png_pdf(fig, out, name)
    return written
