"""How good a path a finished run's own nodes allow (issue 15): edges or placement?

Joins every pair of the run's nodes closer than RADIUS by a straight move, costs each in
the hidden world (the time integral of the cost rate at full speed, as the grid optimum
does), and finds the shortest path from the start node to a goal node. The path is then
replayed in the hidden world as a policy. If that return is much better than the run's,
the loss is in the edges the agent never tried; if it is about the same, the nodes
themselves sit off the optimal path, and only new nodes can close the gap.

Analysis only: it reads the hidden world, as the oracle does; no agent sees it.

    python benchmarks/node_set_optimum.py RADIUS RUN_DIR...
"""
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from graphrl.app.main import build_run_task, load_run
from graphrl.oracle import replay
from graphrl.oracle.path import segment_costs

CHUNK = 20_000      # segments costed at once
RESOLUTION = 0.002  # the costing's step along a segment (state units)


def node_set_optimum(run: Path, radius: float) -> tuple[float, float, int]:
    """(planned return, replayed return, waypoints) of the best path through run's nodes."""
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


def main() -> None:
    if len(sys.argv) < 3:
        sys.exit("usage: python benchmarks/node_set_optimum.py RADIUS RUN_DIR...")
    radius = float(sys.argv[1])
    print("| run | nodes' final return | gap % | best path through its nodes | gap % |")
    print("|---|---|---|---|---|")
    for run in map(Path, sys.argv[2:]):
        _, meta = load_run(run)
        opt, final = meta["oracle"]["optimal_return"], meta["final_return"]
        _, replayed, _ = node_set_optimum(run, radius)
        gap, gap_nodes = (100 * (opt - r) / abs(opt) for r in (final, replayed))
        print(f"| {run} | {final:.4f} | {gap:.2f} | {replayed:.4f} | {gap_nodes:.2f} |")


if __name__ == "__main__":
    main()
