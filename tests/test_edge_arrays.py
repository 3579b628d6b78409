"""EdgeArrays mirrors insertion-ordered adjacency dicts exactly (order, costs, flags)."""

from __future__ import annotations

from hypothesis import given, settings
from hypothesis import strategies as st

from graphrl.agents.common.edge_arrays import (
    FLAGS,
    IN_START,
    NBR,
    OUT_START,
    SRC_GOAL,
    VISITED,
    EdgeArrays,
)


def block(a: EdgeArrays, node: int, pool: str):
    ints, cost = (a.out_int, a.out_cost) if pool == "out" else (a.in_int, a.in_cost)
    start = OUT_START if pool == "out" else IN_START
    s, d = a.node_int[start, node], a.node_int[start + 1, node]
    return [(int(ints[NBR, k]), float(cost[k]), int(ints[FLAGS, k])) for k in range(s, s + d)]


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_lists_follow_dict_order(data) -> None:
    n = data.draw(st.integers(1, 6))
    a = EdgeArrays(node_capacity=2, edge_capacity=2)  # tiny: every array grows
    goal = [data.draw(st.booleans()) for _ in range(n)]
    for gl in goal:
        a.add_node(gl)
    succ: list[dict[int, int]] = [{} for _ in range(n)]
    pred: list[dict[int, int]] = [{} for _ in range(n)]
    cost: dict[int, float] = {}
    visited: dict[int, bool] = {}
    node = st.integers(0, n - 1)
    for _ in range(data.draw(st.integers(0, 60))):
        u, v = data.draw(node), data.draw(node)
        op = data.draw(st.sampled_from(["add", "remove", "cost", "visit"]))
        if v not in succ[u]:
            if op == "add":
                vis = data.draw(st.booleans())
                e = a.add_edge(u, v, float(u - v), vis)
                succ[u][v] = pred[v][u] = e
                cost[e], visited[e] = float(u - v), vis
            continue
        e = succ[u][v]
        if op == "remove":
            a.remove_edge(e)
            del succ[u][v], pred[v][u]
        elif op == "cost":
            cost[e] = data.draw(st.floats(0.0, 5.0))
            a.set_cost(e, cost[e])
        elif op == "visit":
            visited[e] = True
            a.set_visited(e)

    def flags(e: int, src: int) -> int:
        return (VISITED if visited[e] else 0) | (SRC_GOAL if goal[src] else 0)

    for x in range(n):
        assert block(a, x, "out") == [(v, cost[e], flags(e, x)) for v, e in succ[x].items()]
        assert block(a, x, "in") == [(u, cost[e], flags(e, u)) for u, e in pred[x].items()]
        assert a.edges_of(x, "out").tolist() == list(succ[x].values())


def _same_arrays(a: EdgeArrays, b: EdgeArrays) -> None:
    assert a.n_edge_ids == b.n_edge_ids and a._used == b._used
    n, m = a.n_nodes, a.n_edge_ids
    assert (a.node_int[:, :n] == b.node_int[:, :n]).all()
    assert (a.edge_int[:, :m] == b.edge_int[:, :m]).all()
    for pool in ("out", "in"):
        used = a._used[pool]
        (ai, ac), (bi, bc) = a._pool(pool), b._pool(pool)
        assert (ai[:, :used] == bi[:, :used]).all() and (ac[:used] == bc[:used]).all()


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_a_batch_of_edges_is_the_same_as_adding_them_one_by_one(data) -> None:
    n = data.draw(st.integers(1, 8))
    one, batch = (EdgeArrays(node_capacity=2, edge_capacity=2) for _ in range(2))
    for _ in range(n):
        gl = data.draw(st.booleans())
        one.add_node(gl)
        batch.add_node(gl)
    node = st.integers(0, n - 1)
    for _ in range(data.draw(st.integers(0, 8))):
        edges = data.draw(st.lists(st.tuples(node, node, st.floats(0.0, 5.0)), max_size=30))
        vis = data.draw(st.booleans())
        for u, v, c in edges:
            one.add_edge(u, v, c, vis)
        first = batch.add_edges([u for u, _, _ in edges], [v for _, v, _ in edges],
                                [c for _, _, c in edges], vis)
        assert first == one.n_edge_ids - len(edges)
        _same_arrays(one, batch)
    if one.n_edge_ids:  # removing from blocks that grew in a batch
        e = data.draw(st.integers(0, one.n_edge_ids - 1))
        if one.edge_int[2, e] >= 0:
            one.remove_edge(e)
            batch.remove_edge(e)
        _same_arrays(one, batch)


def test_edge_pairs_are_the_same_as_adding_them_one_by_one() -> None:
    import numpy as np

    from graphrl.agents.common.state_graph import StateGraph

    rng = np.random.default_rng(0)
    one, batch = StateGraph(2, capacity=2), StateGraph(2, capacity=2)
    for i in range(40):
        x = rng.uniform(size=2)
        for g in (one, batch):
            g.add_node(x, bool(i % 7 == 0))
        js = sorted(rng.choice(i, size=min(i, 9), replace=False).tolist()) if i else []
        rewards = -rng.uniform(size=len(js))
        ids = []
        for j, r in zip(js, rewards, strict=True):
            ids += [one.add_edge(i, j, r, visited=False), one.add_edge(j, i, r, visited=False)]
        assert batch.add_edge_pairs(i, js, rewards, visited=False) == ids
    for name in ("src", "dst", "reward", "visited", "n_visits", "alive", "succ", "pred"):
        assert list(getattr(one, name)) == list(getattr(batch, name)), name
    assert [list(d.items()) for d in one.succ] == [list(d.items()) for d in batch.succ]
    assert [list(d.items()) for d in one.pred] == [list(d.items()) for d in batch.pred]
    assert one.n_edges == batch.n_edges
    _same_arrays(one.arrays, batch.arrays)


def test_removing_a_node_s_edges_in_one_batch_is_removing_them_one_by_one() -> None:
    """`StateGraph.remove_edges` (one compiled call) against `remove_edge` per edge, in the
    same order: the same dicts, lists and pool slots, and lists that still follow the dicts."""
    import numpy as np

    from graphrl.agents.common.state_graph import StateGraph

    rng = np.random.default_rng(1)
    one, batch = StateGraph(2, capacity=2), StateGraph(2, capacity=2)
    for i in range(30):
        x = rng.uniform(size=2)
        for g in (one, batch):
            g.add_node(x, False)
            js = list(range(max(0, i - 6), i))
            g.add_edge_pairs(i, js, -np.ones(len(js)), visited=False)
    for _ in range(12):
        i = int(rng.integers(30))
        succ = list(one.succ[i])
        js = [int(j) for j in rng.permutation(succ)[: int(rng.integers(0, len(succ) + 1))]]
        for j in js:
            one.remove_edge(i, j)
        batch.remove_edges(i, js)
        assert [list(d.items()) for d in one.succ] == [list(d.items()) for d in batch.succ]
        assert [list(d.items()) for d in one.pred] == [list(d.items()) for d in batch.pred]
        assert list(one.alive) == list(batch.alive) and one.n_edges == batch.n_edges
        _same_arrays(one.arrays, batch.arrays)
        for u in range(30):
            assert [nbr for nbr, _, _ in block(batch.arrays, u, "out")] == list(batch.succ[u])
            assert [nbr for nbr, _, _ in block(batch.arrays, u, "in")] == list(batch.pred[u])
