"""StateGraph's compiled node queries answer exactly as cKDTree does."""

from __future__ import annotations

import numpy as np
from scipy.spatial import cKDTree

from graphrl.agents.common.state_graph import StateGraph


def test_queries_match_ckdtree() -> None:
    rng = np.random.default_rng(0)
    for trial in range(300):
        d = int(rng.choice([2, 3]))
        n = int(rng.integers(1, 400))
        pos = rng.uniform(0, 1, size=(n, d))
        if trial % 4 == 0:
            pos = np.unique(np.round(pos * 8) / 8, axis=0)  # a grid: exact ties everywhere
        g = StateGraph(d)
        for x in pos:
            g.add_node(x, False)
        tree = cKDTree(g.positions)
        queries = rng.uniform(-0.1, 1.1, size=(int(rng.integers(1, 12)), d))
        if trial % 4 == 0:
            queries = np.round(queries * 16) / 16
        k = min(10, g.n_nodes)
        dd, ii = tree.query(queries, k=k)
        d_fast, i_fast = g.k_nearest(queries, 10)
        assert np.array_equal(i_fast, np.asarray(ii).reshape(len(queries), k))
        assert np.array_equal(d_fast, np.asarray(dd).reshape(len(queries), k))
        for q in queries:
            d1, i1 = tree.query(q)
            assert g.nearest(q) == (int(i1), float(d1))
            r = float(rng.choice([0.125, rng.uniform(0.01, 0.3)]))
            assert g.within(q, r) == sorted(tree.query_ball_point(q, r))


def test_edge_ends_read_as_arrays_are_the_lists() -> None:
    rng = np.random.default_rng(1)
    g = StateGraph(2)
    for _ in range(50):
        g.add_node(rng.uniform(0, 1, 2), False)
    for _ in range(3000):
        i, j = (int(v) for v in rng.integers(0, 50, 2))
        if i != j and g.edge_id(i, j) is None:
            g.add_edge(i, j, -1.0, False)
        elif i != j and rng.uniform() < 0.3:
            g.remove_edge(i, j)
    for ends in (g.src, g.dst):
        ref = np.array(list(ends), dtype=np.int64)
        for arr in (np.asarray(ends), np.asarray(ends, dtype=np.int64), np.array(ends)):
            assert arr.dtype == ref.dtype and np.array_equal(arr, ref)
