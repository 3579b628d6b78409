"""`make bench`: where the time goes, measured (never asserted in a test).

    python benchmarks/bench.py [--only PART] [--sweep] [--repeat N] [--max-nodes N]
                               [--training-time T] [--tasks puddle,arm3] [--override K=V]
                               [--out DIR]

Parts, each written to benchmarks/results/<part>.parquet (--out: elsewhere) and printed as
a table:

* runs     whole-process wall time and peak memory of `graphrl train task=puddle` (the
           default run; the first of the repeats also pays any one-off compilation, so
           it is reported on its own) and `graphrl train task=arm3` (--tasks: the first
           task is repeated, the others run once); with --sweep also the Fig. 3(a) sweep
           (`graphrl train -m experiment=fig3a`). Each task's oracle is computed (or read
           from its cache) first, so it is not part of the time.
* phases   per-step time of the graph agent's phases on the default puddle run: sampling
           (§4.1), scoring (§4.2), queue (§4.3), planning (§4.4, line 12 and the replan of
           line 23), selection (§4.5), world (the environment executing the controller),
           incorporation (§4.6, without its replan), measured by timing wrappers.
* scaling  time per replan and per step against the node count, on a graph grown the way
           the agent grows it (a new node next to an existing one unless one is nearer than
           a minimum spacing, joined both ways to its neighbours, a visited edge re-costed
           each step, and V^exp's one target moving to the newest node), up to --max-nodes
           nodes, beside a full recompute by scipy's Dijkstra on the same graph; the
           fitted exponents.

A figure of the scaling part goes to benchmarks/results/scaling.png. --training-time sets
the training time of every run (default 900 s, the default run's), and every --override
goes to every run (e.g. `--override oracle.resolutions=[101,201]`, coarser oracle grids).
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from collections import defaultdict
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parent.parent
RESULTS = ROOT / "benchmarks" / "results"
GRAPHRL = str(Path(sys.executable).parent / "graphrl")


# runs ----------------------------------------------------------------------------------------
# how often a run's processes' memory high-water marks are read
PEAK_POLL_S = 0.01


def _tree(pid: int) -> list[int]:
    """pid and its descendants (a sweep's workers), as /proc lists them now."""
    from graphrl.app.cli import child_pids

    out, todo = [], [pid]
    while todo:
        p = todo.pop()
        out.append(p)
        todo += child_pids(p)
    return out


def _high_water_mb(pid: int) -> float:
    """VmHWM of one process (MB), 0 once it has gone."""
    try:
        for line in Path(f"/proc/{pid}/status").read_text().splitlines():
            if line.startswith("VmHWM:"):
                return int(line.split()[1]) / 1024.0
    except (OSError, ValueError):
        pass
    return 0.0


def timed_process(args: list[str]) -> tuple[float, float]:
    """Wall time (s) and peak resident memory (MB) of one graphrl process (of its largest
    process, for a sweep with workers).

    Not the child's ru_maxrss: a child forked from this process starts with this
    process's pages mapped, and Linux keeps that high-water mark through exec, so every
    run would report at least this benchmark's own size (355 MB after the scaling part,
    for runs of 290-330 MB). VmHWM belongs to the process's own image after exec; it is
    read every PEAK_POLL_S until the process ends (a peak in its last few ms can be
    missed, and the wall time can be up to PEAK_POLL_S late).
    """
    t0 = time.perf_counter()
    proc = subprocess.Popen([GRAPHRL, *args], cwd=ROOT, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    peak = 0.0
    while True:
        peak = max([peak, *(_high_water_mb(p) for p in _tree(proc.pid))])
        done, status = os.waitpid(proc.pid, os.WNOHANG)
        if done:
            break
        time.sleep(PEAK_POLL_S)
    wall = time.perf_counter() - t0
    proc.returncode = os.waitstatus_to_exitcode(status)
    if proc.returncode:
        raise SystemExit(f"error: graphrl {' '.join(args)} exited {proc.returncode}")
    return wall, peak


def bench_runs(repeat: int, sweep: bool, tasks: list[str], training_time: float,
               overrides: list[str]) -> pd.DataFrame:
    rows = []
    budget = [f"train.max_training_time={training_time:g}", *overrides]
    with tempfile.TemporaryDirectory() as tmp:
        # every run reads the cached oracle: the optimum is not what is measured here
        for task in tasks:
            done = subprocess.run([GRAPHRL, "oracle", f"task={task}", *overrides,
                                   f"hydra.run.dir={tmp}/oracle_{task}"], cwd=ROOT,
                                  capture_output=True, text=True)
            if done.returncode:
                raise SystemExit(f"error: graphrl oracle task={task} exited "
                                 f"{done.returncode}:\n{done.stderr}")
        for k, task in enumerate(tasks):
            for i in range(repeat if k == 0 else 1):
                wall, mem = timed_process(["train", f"task={task}", "progress=false", *budget,
                                           f"hydra.run.dir={tmp}/{task}_{i}"])
                rows.append({"run": f"{task}, {training_time:g} s", "repeat": i,
                             "wall_s": wall, "peak_mb": mem})
        if sweep:
            wall, mem = timed_process(["train", "-m", "experiment=fig3a", *overrides,
                                       f"hydra.sweep.dir={tmp}/fig3a"])
            rows.append({"run": "Fig. 3(a) sweep (70 runs)", "repeat": 0, "wall_s": wall,
                         "peak_mb": mem})
    return pd.DataFrame(rows)


# phases --------------------------------------------------------------------------------------
def bench_phases(training_time: float, overrides: list[str]) -> pd.DataFrame:
    from hydra import compose, initialize_config_dir

    from graphrl.agents import make_agent
    from graphrl.app.config import CONF_DIR, agent_params, budget
    from graphrl.app.main import build_run_task
    from graphrl.training import train

    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="train", overrides=[
            "progress=false", f"train.max_training_time={training_time:g}", *overrides])
    task = build_run_task(cfg)
    agent_rng, run_rng = np.random.default_rng(int(cfg.seed)).spawn(2)
    agent = make_agent(agent_params(cfg), task.prior, agent_rng)
    spent: dict[str, float] = defaultdict(float)

    def timed(name: str, fn):
        def wrapper(*args, **kwargs):
            t0 = time.perf_counter()
            try:
                return fn(*args, **kwargs)
            finally:
                spent[name] += time.perf_counter() - t0
        return wrapper

    # the replan inside incorporate is planning, so incorporation is timed without it
    agent.planners.replan_values = timed("planning, line 23", agent.planners.replan_values)
    agent.replan = timed("planning", agent.replan)
    agent.sample_new_node = timed("sampling", agent.sample_new_node)
    agent.scorer.exploration_score = timed("scoring", agent.scorer.exploration_score)
    agent.queue.insert_exploration_node = timed("queue", agent.queue.insert_exploration_node)
    agent.select_action = timed("selection", agent.select_action)
    agent.incorporate = timed("incorporation (+ planning)", agent.incorporate)
    steps = [0]
    make_world = task.make_world

    def counted_world(rng):
        world = make_world(rng)
        execute = world.execute

        def run(*args, **kwargs):
            steps[0] += 1
            return execute(*args, **kwargs)
        world.execute = timed("world", run)
        return world

    # the training environment only: evaluation rollouts are timed as their own phase
    first = [True]

    def environment(rng):
        from graphrl.tasks.base import EnvironmentInterface
        if first[0]:
            first[0] = False
            return EnvironmentInterface(counted_world(rng))
        return EnvironmentInterface(make_world(rng))

    object.__setattr__(task, "environment", environment)
    t0 = time.perf_counter()
    # the optimum only labels the metrics rows: none is computed
    train(task, agent, budget(cfg), int(cfg.seed), run_rng, -1.0, "graph")
    total = time.perf_counter() - t0
    # incorporate's own replan (line 23) is planning, not incorporation
    incorporation = spent.pop("incorporation (+ planning)") - spent["planning, line 23"]
    spent["planning"] += spent.pop("planning, line 23")
    rows = [{"phase": k, "total_s": v} for k, v in sorted(spent.items())]
    rows.append({"phase": "incorporation", "total_s": incorporation})
    rows.append({"phase": "other (evaluation, bookkeeping)",
                 "total_s": total - sum(r["total_s"] for r in rows)})
    df = pd.DataFrame(rows)
    df["per_step_ms"] = 1000 * df.total_s / max(steps[0], 1)
    df["share"] = df.total_s / total
    df.attrs["steps"], df.attrs["nodes"] = steps[0], agent.graph.n_nodes
    return df


# scaling -------------------------------------------------------------------------------------
def bench_scaling(max_nodes: int, seed: int = 0) -> pd.DataFrame:
    """Grow a graph like the agent does and time its incremental replans against Dijkstra."""
    from graphrl.agents.common.shortest_paths import cost_to_terminal, edge_cost, reverse_csr
    from graphrl.agents.common.state_graph import StateGraph
    from graphrl.agents.graph.planners import GraphPlanners

    rng = np.random.default_rng(seed)
    radius = 0.05
    # a candidate this near a node is rejected (the agent's var_σ > θexp_min test), which
    # caps the density at about one node per spacing², so the graph grows outwards
    spacing = 0.35 * radius
    graph = StateGraph(2, capacity=max_nodes + 16)
    planners = GraphPlanners(graph)
    cells: dict[tuple[int, int], list[int]] = defaultdict(list)  # neighbour search grid

    def add(x: np.ndarray, goal: bool) -> int:
        i = graph.add_node(x, goal)
        planners.add_node(i)
        cells[(int(x[0] // radius), int(x[1] // radius))].append(i)
        return i

    def neighbours(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        cx, cy = int(x[0] // radius), int(x[1] // radius)
        near = np.array([j for dx in (-1, 0, 1) for dy in (-1, 0, 1)
                         for j in cells.get((cx + dx, cy + dy), ())], dtype=np.int64)
        d = np.hypot(*(graph.positions[near] - x).T) if len(near) else np.zeros(0)
        return near[d <= radius], d[d <= radius]

    add(np.zeros(2), True)  # grow from the goal, so every value is finite
    checkpoints = [n for n in (250, 500, 1000, 2000, 5000, 10000, 20000, 50000)
                   if n <= max_nodes]
    window: list[tuple[float, float, float]] = []
    rows = []
    target: list[int | None] = [None]
    while graph.n_nodes < max_nodes:
        # a candidate anywhere in the disk the nodes would fill at this density: the graph
        # grows at its rim, as the agent's does towards unexplored space
        # (2.5 spacing² per node keeps the disk well below random packing's jamming limit)
        rim = spacing * np.sqrt(2.5 * graph.n_nodes / np.pi) + radius
        angle, r = rng.uniform(0, 2 * np.pi), rim * np.sqrt(rng.uniform())
        x = r * np.array([np.cos(angle), np.sin(angle)])
        near, dist = neighbours(x)
        if not len(near) or dist.min() < spacing:
            continue
        near = near.tolist()
        t0 = time.perf_counter()
        i = add(x, False)
        for j in near:
            if j != i and graph.edge_id(i, j) is None:
                cost = float(np.hypot(*(graph.positions[j] - x)))
                for a, b in ((i, j), (j, i)):
                    graph.add_edge(a, b, -cost, visited=False)
                    planners.edge_changed(a, b, visited=False)
        # an observed edge costs more than promised (a puddle): values upstream rise
        e = int(rng.integers(len(graph.src)))
        if graph.alive[e]:
            graph.observe_edge(e, graph.reward[e] * rng.uniform(1.0, 3.0))
            planners.edge_changed(graph.src[e], graph.dst[e], visited=True)
        # V^exp's terminals are the θσ targets, which move as the graph grows: the new node
        # becomes the only target, at an exit cost that makes it about as attractive as
        # the goal, and the previous one stops being one
        planners.V_exp.set_exit(i, float(np.hypot(*x)) * rng.uniform(0.0, 1.0))
        if target[0] is not None:
            planners.V_exp.set_exit(target[0], None)
        target[0] = i
        t1 = time.perf_counter()
        planners.V.replan()
        t2 = time.perf_counter()
        # V^exp's replan (eager, as the agent uses it) and line 13's read at the successors
        # of the node the agent stands on (here the new node)
        planners.V_exp.replan()
        planners.value_exp_at(list(graph.succ[i]))
        t3 = time.perf_counter()
        window.append((t2 - t1, t3 - t0, t3 - t2))
        if graph.n_nodes in checkpoints:
            n = graph.n_nodes
            live = graph.live_edges()
            src = np.asarray(graph.src)[live]
            dst = np.asarray(graph.dst)[live]
            cost = edge_cost(np.asarray(graph.reward)[live])
            goals = np.flatnonzero(graph.in_goal)
            reps, t_full = 0, time.perf_counter()
            while reps < 3 or time.perf_counter() - t_full < 0.2:
                full = cost_to_terminal(reverse_csr(src, dst, cost, n), goals)
                reps += 1
            t_full = (time.perf_counter() - t_full) / reps
            assert np.allclose(full, planners.V.costs(), rtol=1e-9, atol=1e-12)
            recent = np.array(window[-max(50, len(window) // 10):])
            rows.append({"nodes": n, "edges": len(live),
                         "replan_ms": 1000 * float(np.mean(recent[:, 0])),
                         "replan_median_ms": 1000 * float(np.median(recent[:, 0])),
                         "replan_exp_ms": 1000 * float(np.mean(recent[:, 2])),
                         "step_ms": 1000 * float(np.mean(recent[:, 1])),
                         "dijkstra_ms": 1000 * t_full})
    return pd.DataFrame(rows)


def exponent(x: np.ndarray, y: np.ndarray) -> float:
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def scaling_figure(df: pd.DataFrame, path: Path) -> None:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6, 4))
    for col, label in (("replan_ms", "incremental replan, V"),
                       ("replan_exp_ms", "incremental replan, V^exp (moving target)"),
                       ("step_ms", "step (insert + both replans)"),
                       ("dijkstra_ms", "full Dijkstra (scipy)")):
        slope = exponent(df.nodes, df[col])
        ax.loglog(df.nodes, df[col], "o-", label=f"{label}, slope {slope:.2f}")
    ax.set_xlabel("nodes")
    ax.set_ylabel("time (ms)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="upper left", fontsize=8)
    fig.tight_layout()
    tmp = path.with_suffix(".tmp.png")
    fig.savefig(tmp, dpi=120)
    os.replace(tmp, path)
    plt.close(fig)


def write(df: pd.DataFrame, out: Path, name: str) -> None:
    import pyarrow as pa
    import pyarrow.parquet as pq

    out.mkdir(parents=True, exist_ok=True)
    tmp = out / f".{name}.parquet.tmp"
    pq.write_table(pa.Table.from_pandas(df, preserve_index=False), tmp)
    os.replace(tmp, out / f"{name}.parquet")


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0],
                                 epilog=__doc__.split("\n\n", 1)[1],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--only", choices=("runs", "phases", "scaling"), default=None,
                    help="one part only (default: all three)")
    ap.add_argument("--repeat", type=int, default=3,
                    help="runs: runs of the first task (default 3)")
    ap.add_argument("--sweep", action="store_true", help="runs: also time the Fig. 3(a) sweep")
    ap.add_argument("--tasks", default="puddle,arm3",
                    help="runs: the tasks, comma-separated (default puddle,arm3)")
    ap.add_argument("--training-time", type=float, default=900.0, metavar="T",
                    help="runs and phases: seconds of training per run (default 900)")
    ap.add_argument("--override", action="append", default=[], metavar="KEY=VALUE",
                    help="runs and phases: a `graphrl train` override for every run "
                         "(repeatable)")
    ap.add_argument("--max-nodes", type=int, default=20000,
                    help="scaling: the largest graph (default 20000)")
    ap.add_argument("--out", type=Path, default=RESULTS,
                    help="where the tables and the figure go (default benchmarks/results)")
    return ap


def main(argv: list[str] | None = None) -> None:
    args = parser().parse_args(argv)
    pd.set_option("display.width", 120)
    if args.only in (None, "scaling"):
        df = bench_scaling(args.max_nodes)
        write(df, args.out, "scaling")
        scaling_figure(df, args.out / "scaling.png")
        print("\n## scaling (mean over the last steps before each size)\n")
        print(df.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
        cols = ("replan_ms", "replan_exp_ms", "step_ms", "dijkstra_ms")
        fits = {c: exponent(df.nodes, df[c]) for c in cols}
        print("\nexponents (time ~ nodes^k): " + ", ".join(f"{c} {k:.2f}"
                                                         for c, k in fits.items()))
    if args.only in (None, "phases"):
        df = bench_phases(args.training_time, args.override)
        write(df, args.out, "phases")
        print(f"\n## phases of the default puddle run ({df.attrs['steps']} steps, "
              f"{df.attrs['nodes']} nodes)\n")
        print(df.to_string(index=False, float_format=lambda v: f"{v:.3f}"))
    if args.only in (None, "runs"):
        df = bench_runs(args.repeat, args.sweep, args.tasks.split(","), args.training_time,
                        args.override)
        write(df, args.out, "runs")
        print("\n## whole runs (the first also pays any one-off compilation)\n")
        print(df.to_string(index=False, float_format=lambda v: f"{v:.2f}"))
        first = df[df.run == df.run.iloc[0]].wall_s
        if len(first) > 1:
            print(f"\n{df.run.iloc[0]}: first {first.iloc[0]:.2f} s, median of the rest "
                  f"{first.iloc[1:].median():.2f} s")


if __name__ == "__main__":
    main(sys.argv[1:])
