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


def test_the_blocked_additions_find_the_neighbours_the_kdtree_finds() -> None:
    """BlockedCones and DeadEndVariance scan their recorded moves in compiled code; their
    answers are those of the kd-tree queries they replaced, ties and spheres included."""
    from graphrl.agents.graph.additions.blocked import BlockedCones, DeadEndVariance
    from graphrl.agents.graph.exploration import local_gp

    rng = np.random.default_rng(2)
    for trial in range(60):
        d = int(rng.choice([2, 3]))
        n = int(rng.integers(1, 300))
        origins = rng.uniform(0, 1, size=(n, d))
        targets = origins + rng.normal(0, 0.05, size=(n, d))
        if trial % 4 == 0:  # a grid: points on the query sphere and tied distances
            origins = np.round(origins * 8) / 8
            targets = np.round(targets * 8) / 8
        cones = BlockedCones(StateGraph(d), None, None, radius=0.125, angle_deg=45.0)
        dead = DeadEndVariance(d, beta=0.1, gp_neighbours=10, gp_noise=0.001)
        for o, t in zip(origins, targets, strict=True):
            if np.any(o != t):
                cones.blocked(o, t)
            dead.blocked(o, t)
        query = np.round(rng.uniform(0, 1, d) * 8) / 8 if trial % 4 == 0 else rng.uniform(0, 1, d)
        moves = rng.uniform(-0.1, 1.1, size=(int(rng.integers(1, 20)), d))
        if len(cones.blocked_from):
            near = sorted(cKDTree(cones.blocked_from).query_ball_point(query, 0.125))
            assert cones._near(query).tolist() == near
            step = moves - query
            unit = step / np.maximum(np.linalg.norm(step, axis=1, keepdims=True), 1e-12)
            expect = (np.max(unit @ cones.blocked_dir[near].T, axis=1) > np.cos(np.radians(45))
                      if near else np.zeros(len(moves), dtype=bool))
            assert np.array_equal(cones.in_cone(query, moves), expect)
        k = min(10, len(dead.dead_ends))
        _, idx = cKDTree(dead.dead_ends).query(moves, k=k)
        train = dead.dead_ends[np.asarray(idx).reshape(len(moves), k)]
        zeros = np.zeros(train.shape[:2])
        expect = local_gp(moves, train, zeros, np.zeros(len(moves)), zeros, 0.1, 0.001).var
        assert np.array_equal(dead.dead_end_variance(moves), expect)


def test_the_greedy_policy_finds_the_nodes_the_kdtree_finds(puddle_task) -> None:
    """The policy's nearest node and its nearest nodes with a path on (compiled scans, a
    kd-tree only at near-ties) are the kd-tree's, on grids full of exact ties too."""
    from graphrl.agents.common.policy import NEAREST_WITH_PATH, GreedyGraphPolicy

    rng = np.random.default_rng(4)
    prior = puddle_task.prior
    for trial in range(60):
        n = int(rng.integers(2, 300))
        pos = rng.uniform(0, 1, size=(n, 2))
        if trial % 3 == 0:
            pos = np.unique(np.round(pos * 8) / 8, axis=0)
        n = len(pos)
        src = rng.integers(0, n, size=2 * n)
        dst = rng.integers(0, n, size=2 * n)
        keep = src != dst
        policy = GreedyGraphPolicy(pos, rng.uniform(size=n) < 0.05, src[keep], dst[keep],
                                   -rng.uniform(0.1, 1.0, size=int(keep.sum())), prior)
        tree = cKDTree(pos)
        for q in rng.uniform(-0.1, 1.1, size=(10, 2)):
            if trial % 3 == 0:
                q = np.round(q * 16) / 16
            assert policy.node_of(q) == int(tree.query(q)[1])
            k = min(NEAREST_WITH_PATH, n)
            want = next((int(i) for i in np.atleast_1d(tree.query(q, k=k)[1])
                         if np.isfinite(policy.values[i])
                         and prior.distance(q, pos[i]) > prior.controller.delta), -1)
            assert policy._nearest_with_path(q) == want
