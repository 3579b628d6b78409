"""The exploration queue Q: compaction drops consumed items without changing anything read."""

import numpy as np

from graphrl.agents.graph import queue as queue_mod
from graphrl.agents.graph.queue import EDGE, NODE, ExplorationQueue


def _filled(rng: np.random.Generator, n_items: int, n_parents: int) -> ExplorationQueue:
    q = ExplorationQueue(dim=2, capacity=16)
    for _ in range(n_items // 4):
        parent = int(rng.integers(n_parents))
        sigma = rng.normal(size=4)
        q.insert_exploration_node(parent, rng.uniform(size=(4, 2)), sigma, sigma - 1.0)
    q.insert_exploration_edge(7, 1, np.array([0.5, 0.5]), 3.0, 2.0)
    return q


def _state(q: ExplorationQueue) -> dict:
    ids = q.active_ids()
    by_parent = {p: [int(q.pos[i, 0] * 1e9) for i in items if q.active[i]]
                 for p, items in q.by_parent.items()}
    return {"kind": q.kind[ids].tolist(), "parent": q.parent[ids].tolist(),
            "edge": q.edge[ids].tolist(), "pos": q.pos[ids].tolist(),
            "sigma": q.sigma[ids].tolist(), "exit": q.exit_value[ids].tolist(),
            "targets": q.in_targets[ids].tolist(),
            "by_parent": {p: v for p, v in by_parent.items() if v}}


def test_compaction_keeps_every_live_item_in_order(monkeypatch):
    monkeypatch.setattr(queue_mod, "COMPACT_MIN", 8)
    rng = np.random.default_rng(0)
    a, b = _filled(np.random.default_rng(1), 400, 9), _filled(np.random.default_rng(1), 400, 9)
    dead = rng.choice(a.n - 1, size=300, replace=False)
    a.deactivate(dead)
    b.deactivate(dead)
    path_value = rng.normal(size=9)
    before = _state(b)
    b.compact()
    assert b.n == a.n - len(dead)          # the consumed items are gone ...
    a.deactivate(dead[:5])                 # twice: nothing more is dropped
    a.deactivate(np.concatenate([dead[5:7], dead[5:7]]))
    for q in (a, b):                       # the kept count of active items is exact
        assert q.n_active == np.count_nonzero(q.active[: q.n])
    assert not b.active[b.n:].any()
    assert _state(b) == before             # ... and nothing live moved out of order
    # the same targets and changed parents as a queue that never compacted
    a.changed.clear()
    b.changed.clear()
    a.select_targets(path_value, 0.5, lambda edges: np.zeros(0, dtype=np.int64))
    b.select_targets(path_value, 0.5, lambda edges: np.zeros(0, dtype=np.int64))
    assert _state(a) == _state(b)
    assert a.take_changed() == b.take_changed()
    assert [a.best_exit(p) for p in range(9)] == [b.best_exit(p) for p in range(9)]
    kinds = set(b.kind[b.active_ids()].tolist())
    assert kinds == {NODE, EDGE}


def test_no_compaction_while_most_items_live(monkeypatch):
    monkeypatch.setattr(queue_mod, "COMPACT_MIN", 8)
    q = _filled(np.random.default_rng(2), 100, 5)
    q.deactivate(np.arange(10))
    n = q.n
    q.compact()
    assert q.n == n


def test_a_batch_of_exploration_edges_is_inserting_them_one_by_one():
    """`insert_exploration_edges` against `insert_exploration_edge` per edge in turn (parents
    repeated and interleaved, the arrays growing on the way): the same items, each parent's
    list in the same order, the dict's keys in the same order, the same changed parents."""
    rng = np.random.default_rng(5)
    one, batch = ExplorationQueue(dim=2, capacity=4), ExplorationQueue(dim=2, capacity=4)
    for step in range(20):
        for q in (one, batch):
            q.insert_exploration_node(step % 3, np.full((2, 2), step / 20), np.ones(2),
                                      np.zeros(2))
        m = int(rng.integers(0, 9))
        edges = np.arange(100 * step, 100 * step + m)
        parents = rng.integers(0, 6, size=m)
        ends, sigma, exit_value = rng.uniform(size=(m, 2)), rng.normal(size=m), rng.normal(size=m)
        ids = [one.insert_exploration_edge(int(e), int(p), end, float(s), float(x))
               for e, p, end, s, x in zip(edges, parents, ends, sigma, exit_value, strict=True)]
        got = batch.insert_exploration_edges(edges, parents, ends, sigma, exit_value)
        assert got.tolist() == [int(i[0]) for i in ids]
        assert _state(one) == _state(batch)
        assert list(one.by_parent) == list(batch.by_parent)
        assert all(one.by_parent[p].tolist() == batch.by_parent[p].tolist() for p in one.by_parent)
        assert one.take_changed() == batch.take_changed()


def test_planner_exits_are_the_best_exits_of_nodes_and_targets():
    rng = np.random.default_rng(5)
    q = _filled(rng, 200, 6)
    q.deactivate(rng.choice(q.n, size=60, replace=False))
    q.select_targets(rng.normal(size=6), 0.8, lambda edges: np.zeros(0, dtype=np.int64))
    is_node = q.kind[: q.n] == NODE
    for p in range(8):  # parents 6 and 7 hold no items
        want = q.best_exits(p, (is_node, q.in_targets))
        assert q.planner_exits(p) == tuple(want)


def test_targets_match_their_definition_with_stale_edges_dropped():
    """σ = c(x^S, parent) + exit value; the targets are the active items within θσ of σ_max
    (an edge also above the floor); a stale edge among them leaves Q and the selection
    repeats, and the changed parents include every parent whose targets flipped."""
    rng = np.random.default_rng(7)
    q = _filled(rng, 120, 5)
    for k in range(30):
        q.insert_exploration_edge(100 + k, int(rng.integers(5)), rng.uniform(size=2),
                                  float(rng.normal()), float(rng.normal() + 1.0))
    q.deactivate(rng.choice(q.n, size=20, replace=False))
    path_value = rng.normal(size=5)
    before = q.in_targets[: q.n].copy()
    stale_once = set()

    def stale(edges):  # every other edge target is stale, once
        out = [e for e in edges.tolist()[::2] if e not in stale_once]
        stale_once.update(out)
        return np.array(out, dtype=np.int64)

    q.changed.clear()
    q.select_targets(path_value, 0.7, stale, edge_floor=0.2)
    ids = q.active_ids()
    sigma = path_value[q.parent[ids]] + q.exit_value[ids]
    np.testing.assert_array_equal(q.sigma[ids], sigma)
    want = (sigma >= sigma.max() - 0.7) & ((q.kind[ids] != EDGE) | (sigma > 0.2))
    np.testing.assert_array_equal(q.in_targets[ids], want)
    assert not q.in_targets[: q.n][~q.active[: q.n]].any()
    assert stale_once and not q.active[list(stale_once)].any()
    flipped = set(q.parent[: q.n][before != q.in_targets[: q.n]].tolist())
    assert flipped <= set(q.take_changed())
