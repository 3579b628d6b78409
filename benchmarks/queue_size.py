"""How big Q and the graph get in one run: the work behind Q's θσ scan and V^exp's sweeps.

    python benchmarks/queue_size.py [overrides...]     # e.g. agent.bound_exploration_edges=false

Runs `graphrl train` (seed 0 unless overridden) in this process and wraps Q's compiled
θσ scan (`queue._apply_targets`) to record, at every call, how many items it scans, how many
are active, how many are targets and how many are exploration edges. At the end it
splits Q's active exploration edges into those already traversed, those §4.6's staleness
test would drop and those at or below the edge bound (`bound_exploration_edges`).
Observation only: the run is the same run, bit for bit.
"""

from __future__ import annotations

import sys

import numpy as np
from hydra import compose, initialize_config_dir

import graphrl.agents.graph.queue as queue_module
from graphrl.agents import make_agent
from graphrl.agents.common.edge_arrays import EDGE_OUT_SLOT, FLAGS, VISITED
from graphrl.app.config import CONF_DIR, agent_params, budget
from graphrl.app.main import build_run_task
from graphrl.training import train


def main(overrides: list[str]) -> None:
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        cfg = compose(config_name="train", overrides=["progress=false", *overrides])
    task = build_run_task(cfg)
    agent_rng, run_rng = np.random.default_rng(cfg.seed).spawn(2)
    agent = make_agent(agent_params(cfg), task.prior, agent_rng)
    scan = queue_module._apply_targets
    rows = []

    def counted(active, kind, sigma, in_targets, parent, n, bound, floor, valid):
        out = scan(active, kind, sigma, in_targets, parent, n, bound, floor, valid)
        edge = kind[:n] == queue_module.EDGE
        rows.append((n, int(active[:n].sum()), int(in_targets[:n].sum()),
                     int((active[:n] & edge).sum())))
        return out

    queue_module._apply_targets = counted
    train(task, agent, budget(cfg), cfg.seed, run_rng, -1.0, "graph")
    r = np.array(rows)
    g, q = agent.graph, agent.queue
    print(f"{len(r)} scans; mean per scan: {r[:, 0].mean():.0f} items scanned, "
          f"{r[:, 1].mean():.0f} active, {r[:, 2].mean():.0f} targets, "
          f"{r[:, 3].mean():.0f} active exploration edges")
    print(f"graph: {g.n_nodes} nodes, {g.n_edges} edges ({g.n_edges / g.n_nodes:.0f} a node)")
    ids = q.active_ids()
    edges = ids[q.kind[ids] == queue_module.EDGE]
    a = g.arrays
    slot = a.edge_int[EDGE_OUT_SLOT, q.edge[edges]]
    alive = slot >= 0
    traversed = np.zeros(len(edges), dtype=bool)
    traversed[alive] = (a.out_int[FLAGS, slot[alive]] & VISITED) != 0
    path_value = agent.planners.path_value(slice(None))
    bound = agent.planners.best_return(path_value)
    sigma = path_value[q.parent[edges]] + q.exit_value[edges]
    print(f"at the end: {len(edges)} active exploration edges, {int((~alive).sum())} deleted, "
          f"{int(traversed.sum())} traversed, "
          f"{len(agent.insertion.stale_exploration_edges(edges))} stale, "
          f"{int((sigma <= bound).sum())} at or below the best return {bound:.4f}")


if __name__ == "__main__":
    main(sys.argv[1:])
