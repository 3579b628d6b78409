"""Where the nodes are (Fig. 2's claims): route distance, shares, graph history."""

import json

import numpy as np
import pytest

from graphrl.analysis import placement as pl
from graphrl.analysis.results import metrics_table
from graphrl.files import write_table


def test_distance_to_polyline():
    line = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0]])
    pts = np.array([[0.5, 0.2], [2.0, 0.5], [-1.0, 0.0], [0.9, 0.5]])
    np.testing.assert_allclose(pl.distance_to_polyline(pts, line), [0.2, 1.0, 1.0, 0.1])


def test_shares_count_route_puddles_and_upper_left():
    line = np.array([[0.0, 0.0], [1.0, 0.0]])
    pts = np.array([[0.5, 0.05], [0.5, 0.5], [0.1, 0.95], [0.9, 0.95]])
    s = pl.shares(pts, line, lambda p: np.where(p[:, 0] > 0.8, 5.0, 1.0))
    assert s == {"near_route": 0.25, "in_puddle": 0.25, "upper_left": 0.25}


def test_optimal_route_runs_from_the_start_into_the_goal(puddle_task):
    p = puddle_task.prior
    route = pl.optimal_route(puddle_task.cost_rate, p.goal.signed_distance, p.lo, p.hi,
                             p.start, puddle_task.blocked, grid=101)
    np.testing.assert_allclose(route[0], p.start)
    assert p.in_goal(route[-1:])[0]
    # it avoids the puddles: almost no cost beyond the time along it
    assert np.mean(puddle_task.cost_rate(pl.optimal_route(
        puddle_task.cost_rate, p.goal.signed_distance, p.lo, p.hi, p.start, None,
        grid=101)) > 1.0) < 0.1


def test_run_graphs_rebuilds_the_history_from_the_node_order(tmp_path):
    import pyarrow as pa
    pos = np.column_stack([np.linspace(0, 1, 30), np.zeros(30)])
    pa_nodes = pa.table({"node": np.arange(30), "x0": pos[:, 0], "x1": pos[:, 1]})
    write_table(pa_nodes, tmp_path / "graph_nodes.parquet")
    rows = [{"task": "puddle", "agent": "graph", "seed": 0, "episode": 5 * i,
             "training_time": t, "eval_return": -2.0, "eval_reached_goal": i >= 2,
             "optimal_return": -1.0, "n_nodes": n, "n_edges": 0, "wall_time": 1.0}
            for i, (t, n) in enumerate([(0.0, 1), (90.0, 5), (150.0, 12), (300.5, 30)])]
    write_table(metrics_table(rows), tmp_path / "metrics.parquet")
    (tmp_path / "run.json").write_text(json.dumps({"training_time": 300.5}))
    got = [(label, t, len(p)) for label, t, p in pl.run_graphs(tmp_path)]
    # 100 s lies before the first goal (150 s): its graph would be the one of 90 s, or of
    # 0 s where evaluations lie far apart, so the "first goal" row stands for it
    assert got == [("first goal", 150.0, 12), ("200", 200.0, 12),
                   ("end", pytest.approx(300.0), 30)]
