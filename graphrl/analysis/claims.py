"""The paper's claims about its Figures 2 to 5 (Section 5), each decided from the runs by a
criterion written next to it. Thresholds are constants here, so the page states exactly
what was tested.

Section 5 of the paper (Neumann, Pfeiffer & Maass 2007), Figure by Figure:
- Fig. 2: the initial exploration heads for the goal and avoids the puddles; the upper
  left is avoided; at the first goal the path is coarse; later the graph is refined with
  nodes in relevant regions; the final path is almost optimal and avoids every puddle.
- Fig. 3(a): faster to reasonable performance than PS, even with coarse grids; the best
  found policy slightly outperforms all other methods; about 730 nodes, about a fourth of
  PS's fine grid; greedy search on uniform samples finds the goal faster at first but
  converges to a suboptimal policy or needs longer; TD needs thousands of episodes.
- Fig. 3(b): with noise it still converges quickly but cannot reach the deterministic
  performance; with an unknown goal it needs longer but ultimately reaches the same level.
- Fig. 4 (and §5.2): the learned motion reaches the goal, its centre of mass stays in the
  neutral zone, and it takes the narrow passage (better than swinging around).
- Fig. 5: converges much faster to more accurate trajectories than PS at every density.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from graphrl.analysis.experiments import (
    SETTLE_POINTS,
    SETTLE_SHARE,
    Experiment,
    final_gap,
    reached,
    settling,
    time_to,
)
from graphrl.analysis.pages import Claim, fmt_gap, fmt_time, k_of_n, not_evaluated
from graphrl.analysis.results import gap_text

REASONABLE = 10.0      # % gap: "reasonable performance"
ALMOST_OPTIMAL = 2.0   # % gap: "almost optimal"
PAPER_NODES = 730      # "about 730 nodes"
ABOUT = 0.25           # "about": within ±25 %
FOURTH = (0.2, 1 / 3)  # "approximately a fourth": a ratio in [1/5, 1/3]
QUICK = 1.5            # "still converges quickly": settles within 1.5x the deterministic time
IN_ZONE = 0.95         # the centre of mass in the neutral zone for at least this share of time
GRAZE = 0.005          # depth into a puddle that still counts as its edge: the controller's δ
PASSAGE = 5.0          # % gap: the best route around the obstacles is >= 5 % worse (tasks.md)
SETTLE = (f"settles: from then on every seed's greedy policy reaches the goal and the median "
          f"gap over the seeds stays within max({SETTLE_POINTS:g} point, "
          f"{100 * SETTLE_SHARE:g} % of it) of its final value")


def prefixed(exp: Experiment, prefix: str, task: str | None = None) -> list[str]:
    return [x for x in exp.labels(task) if x.startswith(prefix)]


def _gap(exp: Experiment, label: str, task: str | None = None) -> str:
    """`label` median gap [CI] % (k of n reached): the gap is over those k seeds only."""
    g = fmt_gap(*final_gap(exp, label, task))
    return f"`{label}` {g}{'' if g[0].isalpha() else ' %'} ({k_of_n(*reached(exp, label, task))})"


def _gap_key(exp: Experiment, label: str, task: str | None, at: int = 0) -> float:
    """A final-gap statistic for ranking: a label none of whose seeds reaches the goal
    ranks behind every label that has a gap."""
    g = final_gap(exp, label, task)[at]
    return float("inf") if math.isnan(g) else g


def _all_reach(exp: Experiment, label: str, task: str | None) -> bool:
    k, n = reached(exp, label, task)
    return k == n


def _missing(exp: Experiment, labels: list[str], task: str | None) -> list[str]:
    return [x for x in labels if not exp.has(x, task)]


# --- Fig. 3(a) -----------------------------------------------------------------------

def fig3a(exp: Experiment, task: str | None = None, graph: str = "graph") -> list[Claim]:
    ps, uniform = prefixed(exp, "ps_", task), prefixed(exp, "uniform_", task)
    fine = [x for x in ps if x.endswith("fine")]
    claims = []

    text = ("The graph agent achieves reasonable performance faster than PS, even with "
            "coarse discretization")
    crit = (f"the graph agent's median time to within {REASONABLE:g} % of the optimum is "
            f"below every PS grid's (a seed that never gets there counts as infinitely late)")
    if _missing(exp, [graph], task) or not ps:
        claims.append(not_evaluated(text, crit, "no graph or PS runs"))
    else:
        t = {x: time_to(exp, x, REASONABLE, task) for x in [graph, *ps]}
        claims.append(Claim(text, crit, ", ".join(f"`{x}` {fmt_time(v)}" for x, v in t.items()),
                            all(t[graph] < t[x] for x in ps)))

    others = [x for x in exp.labels(task) if x != graph]
    text = "The best found policy slightly outperforms all other methods"
    crit = ("the graph agent's median final gap (over its seeds reaching the goal) is the "
            "lowest of all methods, and no method's final policy reaches the goal on more "
            "seeds")
    if _missing(exp, [graph], task) or not others:
        claims.append(not_evaluated(text, crit, "no graph runs or nothing to compare"))
    else:
        g = _gap_key(exp, graph, task)
        best_other = min(others, key=lambda x: _gap_key(exp, x, task))
        most = max(reached(exp, x, task)[0] for x in others)
        claims.append(Claim(text, crit, f"{_gap(exp, graph, task)}; best other: "
                            f"{_gap(exp, best_other, task)}",
                            g < _gap_key(exp, best_other, task)
                            and reached(exp, graph, task)[0] >= most))

    text = "The refined graph contains about 730 nodes"
    lo, hi = PAPER_NODES * (1 - ABOUT), PAPER_NODES * (1 + ABOUT)
    crit = f"the graph agent's median final node count lies in [{lo:.0f}, {hi:.0f}] (±25 %)"
    if _missing(exp, [graph], task):
        claims.append(not_evaluated(text, crit, "no graph runs"))
    else:
        n = float(exp.row(graph, task).n_nodes_median)
        claims.append(Claim(text, crit, f"{n:.0f} nodes", lo <= n <= hi))

    text = "... approximately a fourth of the states PS uses on the fine grid"
    crit = (f"the graph agent's median nodes / the fine PS grid's cells lie in "
            f"[{FOURTH[0]:.2f}, {FOURTH[1]:.2f}]")
    if _missing(exp, [graph], task) or not fine:
        claims.append(not_evaluated(text, crit, "no graph or fine-grid PS runs"))
    else:
        n = float(exp.row(graph, task).n_nodes_median)
        cells = float(exp.row(fine[0], task).n_nodes_median)
        claims.append(Claim(text, crit, f"{n:.0f} / {cells:.0f} = {n / cells:.2f}",
                            FOURTH[0] <= n / cells <= FOURTH[1]))

    text = "Greedy search on uniformly sampled nodes initially finds the goal faster"
    crit = ("every uniform graph's median first-goal time is below the graph agent's (never "
            "= infinitely late)")
    if _missing(exp, [graph], task) or not uniform:
        claims.append(not_evaluated(text, crit, "no graph or uniform runs"))
    else:
        t = {x: time_to(exp, x, None, task) for x in [graph, *uniform]}
        claims.append(Claim(text, crit, ", ".join(f"`{x}` {fmt_time(v)}" for x, v in t.items()),
                            all(t[x] < t[graph] for x in uniform)))

    text = ("... but it converges to a suboptimal policy (due to the uniform sampling) or "
            "needs longer to optimise it")
    crit = ("for every uniform graph: its median final gap's 95 % CI lies above the graph "
            "agent's (every graph seed reaching the goal; a uniform graph whose final policy "
            "misses the goal on some seed is suboptimal there), or its median time to within "
            "5 % is later than the graph agent's")
    if _missing(exp, [graph], task) or not uniform:
        claims.append(not_evaluated(text, crit, "no graph or uniform runs"))
    else:
        g = final_gap(exp, graph, task)
        ok, parts = [], []
        for x in uniform:
            u = final_gap(exp, x, task)
            slower = time_to(exp, x, 5.0, task) > time_to(exp, graph, 5.0, task)
            worse = _all_reach(exp, graph, task) and (
                not _all_reach(exp, x, task) or u[1] > g[2])
            ok.append(worse or slower)
            parts.append(f"{_gap(exp, x, task)}, within 5 % at "
                         f"{fmt_time(time_to(exp, x, 5.0, task))}")
        parts.append(f"{_gap(exp, graph, task)}, within 5 % at "
                     f"{fmt_time(time_to(exp, graph, 5.0, task))}")
        claims.append(Claim(text, crit, "; ".join(parts), all(ok)))

    if exp.has("td", task):
        text = ("Standard TD-learning with function approximation needs several thousands of "
                "episodes to converge (so it was left out)")
        crit = (f"at the end of the budget fewer than half of TD's seeds are within "
                f"{REASONABLE:g} % of the optimum (a seed whose policy misses the goal is not)")
        seeds = exp.seeds("td", task)
        within = int((seeds.gap_percent <= REASONABLE).sum())  # NaN (missed): not within
        episodes = exp.evaluations("td", task).groupby("run_dir").episode.max().median()
        claims.append(Claim(text, crit, f"{within}/{len(seeds)} within {REASONABLE:g} %; "
                            f"median final gap {_gap(exp, 'td', task)} after "
                            f"{episodes:.0f} episodes", within < len(seeds) / 2))
    return claims


# --- Fig. 3(b) -----------------------------------------------------------------------

def fig3b(exp: Experiment, task: str | None = None, det: str = "none", noise: str = "noise",
          unknown: str = "unknown_goal") -> list[Claim]:
    claims = []
    text = "With 10 % movement noise the algorithm still converges quickly"
    crit = (f"the noisy runs settle within {QUICK:g}x the deterministic runs' time ({SETTLE})")
    if _missing(exp, [det, noise], task):
        claims.append(not_evaluated(text, crit, "no deterministic or noisy runs"))
    else:
        a, b = settling(exp, noise, task), settling(exp, det, task)
        claims.append(Claim(text, crit, f"noise settles at {_settled(a)}, deterministic at "
                            f"{_settled(b)}", math.isfinite(a) and a <= QUICK * b))

    text = "... but due to the stochasticity it cannot reach the same performance"
    crit = ("the noisy runs' median final gap's 95 % CI lies entirely above the deterministic "
            "runs' (every deterministic seed reaching the goal; noisy seeds that miss it "
            "do not reach the deterministic performance either)")
    if _missing(exp, [det, noise], task):
        claims.append(not_evaluated(text, crit, "no deterministic or noisy runs"))
    else:
        n, d = final_gap(exp, noise, task), final_gap(exp, det, task)
        above = not _all_reach(exp, noise, task) or n[1] > d[2]
        claims.append(Claim(text, crit, f"{_gap(exp, noise, task)} against "
                            f"{_gap(exp, det, task)}", _all_reach(exp, det, task) and above))
    claims += unknown_goal(exp, exp, task, det, unknown)
    return claims


def unknown_goal(unknown_exp: Experiment, det_exp: Experiment, task: str | None = None,
                 det: str = "none", unknown: str = "unknown_goal") -> list[Claim]:
    claims = []
    text = ("With an unknown goal the agent has to explore uniformly first and needs longer "
            "to converge")
    crit = f"the unknown-goal runs settle later than the deterministic runs ({SETTLE})"
    have = unknown_exp.has(unknown, task) and det_exp.has(det, task)
    if not have:
        claims.append(not_evaluated(text, crit, "no unknown-goal or deterministic runs"))
    else:
        a, b = settling(unknown_exp, unknown, task), settling(det_exp, det, task)
        claims.append(Claim(text, crit, f"unknown goal settles at {_settled(a)}, known goal "
                            f"at {_settled(b)}", math.isfinite(b) and a > b))
    text = "... but ultimately reaches the same performance level"
    crit = ("every unknown-goal seed reaches the goal and their median final gap is at most "
            "the upper end of the known-goal runs' 95 % CI")
    if not have:
        claims.append(not_evaluated(text, crit, "no unknown-goal or deterministic runs"))
    else:
        u, d = final_gap(unknown_exp, unknown, task), final_gap(det_exp, det, task)
        end_u = unknown_exp.seeds(unknown, task).run_dir
        budget = unknown_exp.evaluations(unknown, task).training_time.max()
        claims.append(Claim(text, crit, f"unknown goal {_gap(unknown_exp, unknown, task)} "
                            f"(at {budget:.0f} s, {len(end_u)} seeds), known goal "
                            f"{_gap(det_exp, det, task)}",
                            _all_reach(unknown_exp, unknown, task) and u[0] <= d[2]))
    return claims


def _settled(t: float) -> str:
    return "never (some seed misses the goal at the end, or it never settles)" \
        if math.isinf(t) else f"{t:.0f} s"


# --- Fig. 5 --------------------------------------------------------------------------

def fig5(exp: Experiment, graph: str = "graph_arm", task: str | None = None) -> list[Claim]:
    ps = prefixed(exp, "ps_", task)
    claims = []
    text = "Graph-based RL converges much faster than PS with different levels of discretization"
    crit = (f"the graph agent's median time to within {REASONABLE:g} % of the optimum is "
            "below every PS grid's (never = infinitely late)")
    if _missing(exp, [graph], task) or not ps:
        claims.append(not_evaluated(text, crit, "no graph or PS runs"))
    else:
        t = {x: time_to(exp, x, REASONABLE, task) for x in [graph, *ps]}
        claims.append(Claim(text, crit, ", ".join(f"`{x}` {fmt_time(v)}" for x, v in t.items()),
                            all(t[graph] < t[x] for x in ps)))
    text = "... to more accurate trajectories than PS"
    crit = ("every graph seed reaches the goal and the graph agent's median final gap's "
            "95 % CI lies entirely below every PS grid's (a grid that misses the goal on some "
            "seed is less accurate there)")
    if _missing(exp, [graph], task) or not ps:
        claims.append(not_evaluated(text, crit, "no graph or PS runs"))
    else:
        g = final_gap(exp, graph, task)
        best = min(ps, key=lambda x: _gap_key(exp, x, task, at=1))
        below = all(not _all_reach(exp, x, task) or g[2] < final_gap(exp, x, task)[1]
                    for x in ps)
        claims.append(Claim(text, crit, f"{_gap(exp, graph, task)}; best PS grid "
                            f"{_gap(exp, best, task)}",
                            _all_reach(exp, graph, task) and below))
    return claims


# --- Fig. 2 (needs the task: the puddles, the optimal route) -------------------------

def _positions(path: Path) -> np.ndarray:
    from graphrl.analysis.placement import _positions as positions

    return positions(path)


def route_of(task) -> np.ndarray:
    """The optimal route as `graphrl placement` computes it (fast marching, then refined as
    the oracle refines its path): a minute or more; `graphrl report` caches it."""
    from graphrl.analysis import placement as pl

    p = task.prior
    return pl.optimal_route(task.cost_rate, p.goal.signed_distance, p.lo, p.hi, p.start,
                            task.blocked, in_goal=p.in_goal, v_max=p.v_max)


def fig2(exp: Experiment, run_dir: Path, task, route: np.ndarray | None = None,
         penalty: float | None = None, delta: float = GRAZE) -> list[Claim]:
    """The graph of one run (Fig. 2: seed 0) at its snapshots: the early one (before the
    goal is found), the first goal, and the end; shares of its nodes near the optimal
    route, in puddles and in the upper left, against the shares of the box's area."""
    from graphrl.analysis import placement as pl
    from graphrl.analysis.graph_plots import snapshot_dirs

    p = task.prior
    route = route_of(task) if route is None else route
    area = pl.area_shares(route, task.cost_rate, p.lo, p.hi)
    snaps = {d.name: d for _, d in snapshot_dirs(run_dir)[:-1]}
    early = [d for name, d in snaps.items() if name != "first_goal"]
    end_pos = _positions(run_dir / "graph_nodes.parquet")
    first_pos = (_positions(snaps["first_goal"] / "graph_nodes.parquet")
                 if "first_goal" in snaps else None)
    early_pos = _positions(early[0] / "graph_nodes.parquet") if early else None
    share = {k: pl.shares(v, route, task.cost_rate) for k, v in
             (("early", early_pos), ("first goal", first_pos), ("end", end_pos))
             if v is not None}

    def pc(x: float) -> str:
        return f"{100 * x:.1f} %"

    claims = []
    text = "(a) The agent directs its initial exploration towards the goal"
    crit = (f"at the early snapshot (before the first goal) a larger share of the nodes lies "
            f"within {pl.ROUTE_RADIUS:g} of the optimal route than of the box's area")
    if "early" not in share:
        claims.append(not_evaluated(text, crit, "the run has no early snapshot"))
    else:
        s = share["early"]
        claims.append(Claim(text, crit, f"{len(early_pos)} nodes: {pc(s['near_route'])} near "
                            f"the route (area {pc(area['near_route'])})",
                            s["near_route"] > area["near_route"]))
    text = "... while avoiding paths through regions of negative reward"
    crit = ("at the early snapshot a smaller share of the nodes lies inside puddles (cost "
            "rate above 1) than of the box's area")
    if "early" not in share:
        claims.append(not_evaluated(text, crit, "the run has no early snapshot"))
    else:
        s = share["early"]
        claims.append(Claim(text, crit, f"{pc(s['in_puddle'])} of the nodes in puddles (area "
                            f"{pc(area['in_puddle'])})", s["in_puddle"] < area["in_puddle"]))

    text = "Less promising regions like the upper left part are avoided"
    crit = ("at every snapshot the share of nodes in the upper-left pocket (x ≤ 0.55, "
            "y ≥ 0.89) is below half its area share")
    parts = [f"{k} {pc(v['upper_left'])}" for k, v in share.items()]
    claims.append(Claim(text, crit, ", ".join(parts) + f" (area {pc(area['upper_left'])})",
                        all(v["upper_left"] < area["upper_left"] / 2 for v in share.values())))

    ev = exp.runs[exp.runs.run_dir == str(run_dir)].sort_values("training_time")
    gaps = 100 * (ev.optimal_return - ev.eval_return) / ev.optimal_return.abs()
    reached = ev.eval_reached_goal.to_numpy()
    text = "(b) When the agent has reached the goal the first time it knows a coarse path"
    crit = ("the first evaluation at the goal exists and its gap is at least twice the final "
            "gap (a coarse path, refined later)")
    if not reached.any():
        claims.append(not_evaluated(text, crit, "the run never reached the goal"))
    elif not reached[-1]:
        claims.append(Claim(text, crit, "the final policy does not reach the goal (no final "
                            "gap)", False))
    else:
        i = int(np.flatnonzero(reached)[0])
        g0, g1 = float(gaps.iloc[i]), float(gaps.iloc[-1])
        claims.append(Claim(text, crit, f"first goal at {ev.training_time.iloc[i]:.0f} s with "
                            f"a gap of {g0:.2f} %, final {g1:.2f} %", g0 >= 2 * g1))

    text = ("(c) With continuing learning the agent refines the graph and adds more nodes "
            "in relevant regions")
    crit = ("the graph grows after the first goal, and of the nodes added since, a larger "
            "share lies near the optimal route than of the box's area")
    if first_pos is None:
        claims.append(not_evaluated(text, crit, "the run has no first-goal snapshot"))
    else:
        added = end_pos[len(first_pos):]
        s = pl.shares(added, route, task.cost_rate)
        claims.append(Claim(text, crit, f"{len(first_pos)} → {len(end_pos)} nodes; of the "
                            f"{len(added)} added, {pc(s['near_route'])} near the route (area "
                            f"{pc(area['near_route'])})",
                            len(added) > 0 and s["near_route"] > area["near_route"]))

    text = "The path is almost optimal and avoids all puddles on the way to the goal"
    crit = (f"the final greedy path's gap is at most {ALMOST_OPTIMAL:g} %, and no point on it "
            f"(its segments sampled every 0.001) lies deeper than {delta:g} (the controller's "
            "δ) inside a puddle: grazing an edge, as the optimal route does, is not going "
            "through")
    g1 = float(gaps.iloc[-1]) if reached[-1] else float("nan")  # missed: no gap
    if penalty is None:
        claims.append(not_evaluated(text, crit, f"gap {gap_text(g1)}; the puddles' penalty "
                                    "is not in the run's config"))
        return claims
    depth = float(np.max(task.cost_rate(_densify(_path_states(run_dir, p.dim), 0.001))) - 1.0
                  ) / penalty
    optimal = float(np.max(task.cost_rate(_densify(route, 0.001))) - 1.0) / penalty
    claims.append(Claim(text, crit, f"gap {gap_text(g1)}; deepest point {depth:.5f} inside a "
                        f"puddle (the optimal route's {optimal:.5f})",
                        bool(reached[-1]) and g1 <= ALMOST_OPTIMAL and depth <= delta))
    return claims


def _path_states(run_dir: Path, dim: int) -> np.ndarray:
    from graphrl.analysis.arm_plots import path_states

    return path_states(run_dir, dim)[0]


def _densify(states: np.ndarray, step: float) -> np.ndarray:
    out = [states[:1]]
    for a, b in zip(states[:-1], states[1:], strict=True):
        n = max(1, int(math.ceil(np.linalg.norm(b - a) / step)))
        out.append(a + (b - a) * (np.arange(1, n + 1)[:, None] / n))
    return np.concatenate(out)


# --- Fig. 4 (the arm, seed 0) --------------------------------------------------------

def fig4(exp: Experiment, run_dir: Path, task) -> list[Claim]:
    from graphrl.analysis.arm_plots import along, path_states
    from graphrl.tasks.arm import centre_of_mass

    world = task.make_world(np.random.default_rng(0))
    states, times, _ = path_states(run_dir, task.prior.dim)
    seed = exp.table[exp.table.run_dir == str(run_dir)]
    row = seed.iloc[0] if len(seed) else None
    claims = []
    text = ("The solution trajectory found by the algorithm reaches the goal region from "
            "the start, avoiding the obstacles")
    crit = ("the run's final greedy policy reaches the goal (the true dynamics stops the arm "
            "at any obstacle, so a path to the goal passes them)")
    if row is None:
        claims.append(not_evaluated(text, crit, "the run is not among the loaded runs"))
    else:
        claims.append(Claim(text, crit, f"reaches the goal: {'yes' if row.reached_goal else 'no'}"
                            f", return {row.final_return:.4f}, gap {gap_text(row.gap_percent)}",
                            bool(row.reached_goal)))
    text = "The trajectory of the centre of mass stays inside the neutral zone"
    crit = (f"the centre of mass (sampled every 0.01 s along the path) is inside the neutral "
            f"zone for at least {100 * IN_ZONE:g} % of the path's time and never outside the "
            "support polygon")
    com = centre_of_mass(along(states, times, 0.01), world.body)
    inside = float(np.mean(np.all(np.abs(com) <= world.neutral, axis=1)))
    supported = bool(np.all(np.abs(com) <= world.support))
    claims.append(Claim(text, crit, f"{100 * inside:.1f} % inside the neutral zone, "
                        f"{'never' if supported else 'at times'} outside the support polygon",
                        inside >= IN_ZONE and supported))
    text = ("(§5.2) The trajectory manoeuvres through the narrow passage, which beats "
            "rotating the arm around the top-left obstacle")
    crit = (f"the final gap is below {PASSAGE:g} %: the task is built so that the best route "
            f"with the passage blocked is at least {PASSAGE:g} % worse than the optimum")
    if row is None:
        claims.append(not_evaluated(text, crit, "the run is not among the loaded runs"))
    else:
        claims.append(Claim(text, crit, f"gap {gap_text(row.gap_percent)}",
                            bool(row.reached_goal) and row.gap_percent < PASSAGE))
    return claims


__all__ = ["route_of", "fig2", "fig3a", "fig3b", "fig4", "fig5", "unknown_goal", "not_evaluated"]
