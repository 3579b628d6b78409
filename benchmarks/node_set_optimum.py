"""How good a path a finished graph run's own nodes allow: is its gap in the edges it never
tried, or in where its nodes are?

Joins every pair of the run's nodes closer than RADIUS by a straight move, costs each in
the hidden world (the time integral of the cost rate at full speed, as the grid optimum
does), and finds the shortest path from the start node to a goal node. The path is then
replayed in the hidden world as a policy. If that return is much better than the run's,
the loss is in the edges the agent never tried; if it is about the same, the nodes
themselves sit off the optimal path, and only new nodes can close the gap. Analysis only:
it reads the hidden world, as the oracle does; no agent sees it.

    python benchmarks/node_set_optimum.py 0.12 outputs/experiments/fig3a/graph_s8
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np

CHUNK = 20_000      # segments costed at once
RESOLUTION = 0.002  # the costing's step along a segment (state units)


def node_set_optimum(run: Path, radius: float) -> tuple[float, float, int]:
    """(planned return, replayed return, waypoints) of the best path through run's nodes."""
    import pyarrow.parquet as pq
    import scipy.sparse as sp
    from scipy.sparse.csgraph import dijkstra

    from graphrl.app.main import build_run_task, load_run
    from graphrl.oracle import replay
    from graphrl.oracle.path import segment_costs

    cfg, _ = load_run(run)
    task = build_run_task(cfg)
    prior = task.prior
    nodes = pq.read_table(run / "graph_nodes.parquet").to_pandas()
    x = nodes[[c for c in nodes.columns if c.startswith("x")]].to_numpy()
    n = len(x)
    d = np.linalg.norm(x[:, None] - x[None], axis=-1)
    src, dst = np.nonzero((d <= radius) & (d > 0))
    cost = np.concatenate([segment_costs(x[src[i:i + CHUNK]], x[dst[i:i + CHUNK]],
                                         task.cost_rate, task.blocked, prior.v_max,
                                         RESOLUTION)
                           for i in range(0, len(src), CHUNK)])
    goal = np.asarray(prior.in_goal(x), dtype=bool)
    ok = np.isfinite(cost) & ~goal[src]  # an episode ends at a goal node
    goals = np.flatnonzero(goal)
    terminal = n
    m = sp.csr_matrix((np.r_[cost[ok], np.zeros(len(goals))],
                       (np.r_[src[ok], goals], np.r_[dst[ok], np.full(len(goals), terminal)])),
                      shape=(n + 1, n + 1))
    start = int(np.argmin(np.linalg.norm(x - prior.start, axis=1)))
    dist, pred = dijkstra(m, indices=start, return_predecessors=True)
    if not np.isfinite(dist[terminal]):
        return float("-inf"), float("-inf"), 0
    path = [int(pred[terminal])]
    while path[-1] != start:
        path.append(int(pred[path[-1]]))
    w = x[path[::-1]]
    return -float(dist[terminal]), replay(task, w), len(w)


def parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        description=__doc__.split("\n\n")[0].replace("\n", " "),
        epilog=__doc__.split("\n\n", 1)[1], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("radius", type=float,
                    help="join every pair of nodes closer than this (state units)")
    ap.add_argument("runs", nargs="+", type=Path, metavar="RUN_DIR",
                    help="finished runs of a graph agent (graph_nodes.parquet)")
    return ap


def row(run: Path, radius: float) -> str:
    """The table's row of one run."""
    from graphrl.analysis.results import gap_percent_of
    from graphrl.app.main import load_run

    _, meta = load_run(run)
    if not (run / "graph_nodes.parquet").is_file():
        raise SystemExit(f"node_set_optimum.py: {run} holds no graph_nodes.parquet "
                         "(not a graph agent's run)")
    opt, final = meta["oracle"]["optimal_return"], meta["final_return"]
    _, replayed, _ = node_set_optimum(run, radius)
    return (f"| {run} | {meta['n_nodes']} | {final:.4f} | {gap_percent_of(final, opt):.2f} | "
            f"{replayed:.4f} | {gap_percent_of(replayed, opt):.2f} |")


def main(argv: list[str] | None = None) -> None:
    args = parser().parse_args(argv)

    from graphrl.params import ConfigError

    print("| run | nodes | run's final return | gap % | best path through its nodes | gap % |")
    print("|---|---|---|---|---|---|")
    for run in args.runs:
        try:
            print(row(run, args.radius), flush=True)
        except ConfigError as err:  # not a finished run, or a broken file of one
            raise SystemExit(f"error: {err}") from None


if __name__ == "__main__":
    main(sys.argv[1:])
