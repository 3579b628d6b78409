"""Which visited edges `agent.bound_edge_rewards` caps, and where (issue 11).

An edge's recorded reward above r̂(x, y), minus the controller's planned duration between
the edge's own ends, is an arrival that line 20 snapped to a node: the move started or
stopped up to δ away. This counts them in a finished run's graph. On the arm it also
splits them by where the node they leave puts the tip (under the top-left obstacle, above
the bar, anywhere), to see whether the cap acts where a run got stuck.

Analysis only: the tip regions use the task's layout, which no agent sees.

    python benchmarks/capped_edges.py RUN_DIR...
"""
import sys
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq

from graphrl.app.main import build_run_task, load_run
from graphrl.tasks.arm import ArmBody, joint_positions


def tip_regions(cfg, x: np.ndarray) -> dict[str, np.ndarray]:
    """Node masks by the tip's place, for the arm's default layout (else: all nodes)."""
    everywhere = {"all nodes": np.ones(len(x), bool)}
    if cfg.task.kind != "arm3" or len(cfg.task.obstacles) < 2:
        return everywhere
    t = cfg.task
    tip = joint_positions(x, ArmBody(tuple(t.link_lengths), tuple(t.link_masses),
                                     float(t.body_mass)))[:, -1]
    left, bar_top = t.obstacles[0], max(o.hi[1] for o in t.obstacles)
    under = ((tip[:, 0] > left.lo[0]) & (tip[:, 0] < left.hi[0])
             & (tip[:, 1] < left.lo[1]) & (tip[:, 1] > left.lo[1] - 0.2))
    return {"tip under the top-left obstacle (0.2 m)": under,
            "tip above the bar": tip[:, 1] > bar_top, **everywhere}


def main(runs: list[str]) -> None:
    print("| run | nodes the edge leaves | visited edges | recorded above r̂ | share |")
    print("|---|---|---|---|---|")
    for run in map(Path, runs):
        cfg, _ = load_run(run, unfinished_ok=True)
        task = build_run_task(cfg)
        nodes = pq.read_table(run / "graph_nodes.parquet").to_pandas()
        edges = pq.read_table(run / "graph_edges.parquet").to_pandas()
        x = nodes[[c for c in nodes.columns if c.startswith("x")]].to_numpy()
        edges = edges[edges.visited]
        src, dst = edges.src.to_numpy(), edges.dst.to_numpy()
        r_hat = -task.prior.controller.planned_duration(x[src], x[dst])
        over = edges.reward.to_numpy() > r_hat + 1e-12
        for name, mask in tip_regions(cfg, x).items():
            out = mask[src]
            n_over = int((over & out).sum())
            print(f"| {run} | {name} | {int(out.sum())} | {n_over} | "
                  f"{100 * n_over / max(int(out.sum()), 1):.1f} % |")


if __name__ == "__main__":
    main(sys.argv[1:])
