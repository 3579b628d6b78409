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


@settings(max_examples=100, deadline=None)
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
