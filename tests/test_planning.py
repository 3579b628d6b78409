"""Tests for the incremental shortest-path planner (prioritized sweeping)."""

from __future__ import annotations

import math

import numpy as np
import pytest
import scipy.sparse as sp
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse.csgraph import dijkstra

from graphrl.agents.common.edge_arrays import EdgeArrays
from graphrl.agents.graph.planning import PrioritizedSweeping

EDGE_COST = st.floats(0.01, 5.0, allow_nan=False)
EXIT_COST = st.floats(0.0, 3.0, allow_nan=False)
# Few distinct values: many exact ties and zero-cost edges/cycles, the hard cases.
TIE_COST = st.sampled_from([0.0, 0.0, 0.5, 1.0])


class Graph:
    """Dict-of-dicts directed graph mirrored in `EdgeArrays`, which is all the planner sees."""

    def __init__(self, lazy: bool = False) -> None:
        self.succ: dict[int, dict[int, float]] = {}
        self.pred: dict[int, set[int]] = {}
        self.exits: dict[int, float] = {}
        self.edge_ids: dict[tuple[int, int], int] = {}
        self.arrays = EdgeArrays(node_capacity=4, edge_capacity=4)  # small: growth is tested
        self.planner = PrioritizedSweeping(self.arrays, lazy=lazy)

    @property
    def n(self) -> int:
        return len(self.succ)

    def add_node(self) -> int:
        node = self.planner.add_node()
        assert node == self.n == self.arrays.add_node(goal=False)
        self.succ[node] = {}
        self.pred[node] = set()
        return node

    def set_edge(self, u: int, v: int, cost: float) -> None:
        if (u, v) in self.edge_ids:
            self.arrays.set_cost(self.edge_ids[u, v], cost)
        else:
            self.edge_ids[u, v] = self.arrays.add_edge(u, v, cost, visited=False)
        self.succ[u][v] = cost
        self.pred[v].add(u)
        self.planner.edge_changed(u, v)

    def remove_edge(self, u: int, v: int) -> None:
        del self.succ[u][v]
        self.pred[v].discard(u)
        self.arrays.remove_edge(self.edge_ids.pop((u, v)))
        self.planner.edge_changed(u, v)

    def set_exit(self, node: int, cost: float | None) -> None:
        if cost is None:
            self.exits.pop(node, None)
        else:
            self.exits[node] = cost
        self.planner.set_exit(node, cost)

    def edges(self) -> list[tuple[int, int]]:
        return sorted((u, v) for u in self.succ for v in self.succ[u])

    def reference(self) -> np.ndarray:
        """Dijkstra on the reversed graph from a super-source linked to the terminals."""
        n = self.n
        rows, cols, vals = [], [], []
        for u, v in self.edges():
            rows.append(v)
            cols.append(u)
            vals.append(self.succ[u][v])
        for t, e in self.exits.items():
            rows.append(n)
            cols.append(t)
            vals.append(e)
        # (row, col) pairs are unique, so nothing is summed; scipy keeps explicit zeros
        # of a sparse matrix as edges, so zero costs are represented faithfully.
        m = sp.csr_matrix((vals, (rows, cols)), shape=(n + 1, n + 1))
        return dijkstra(m, directed=True, indices=n)[:n]


def check(graph: Graph) -> None:
    before = graph.planner.n_backups
    pops = graph.planner.replan()
    assert graph.planner.n_backups == before + pops
    # Each node is popped at most twice per batch of changes.
    assert pops <= 2 * graph.n
    costs = graph.planner.costs()
    assert costs.dtype == np.float64 and costs.shape == (graph.n,)
    np.testing.assert_allclose(costs, graph.reference(), rtol=1e-12)
    check_best_successor(graph)
    # Everything is consistent now: a second replan has nothing to do.
    assert graph.planner.replan() == 0


def check_best_successor(graph: Graph) -> None:
    p = graph.planner
    for u in range(graph.n):
        v, value = p.best_successor(u)
        assert value == p.cost(u)
        ex = p.exit_cost(u)
        assert ex == graph.exits.get(u)
        if v is None:
            assert value == (math.inf if ex is None else ex)
        else:
            assert graph.succ[u][v] + p.cost(v) == value
            assert ex is None or ex > value  # the exit wins ties
        for w, c in graph.succ[u].items():
            assert c + p.cost(w) >= value
        # Greedy descent reaches a terminal without looping, even over zero-cost edges.
        if value < math.inf:
            node, steps = u, 0
            while (nxt := p.best_successor(node)[0]) is not None:
                node, steps = nxt, steps + 1
                assert steps <= graph.n
            assert node in graph.exits


@st.composite
def graphs(draw, cost=EDGE_COST, max_nodes: int = 30) -> Graph:
    graph = Graph()
    n = draw(st.integers(1, max_nodes))
    for _ in range(n):
        graph.add_node()
    node = st.integers(0, n - 1)
    for u, v in draw(st.lists(st.tuples(node, node), max_size=4 * n, unique=True)):
        graph.set_edge(u, v, draw(cost))
    for t, e in draw(st.dictionaries(node, EXIT_COST | TIE_COST, max_size=n)).items():
        graph.set_exit(t, e)
    return graph


@settings(max_examples=40, deadline=None)
@given(graphs())
def test_matches_dijkstra(graph: Graph) -> None:
    check(graph)


@settings(max_examples=40, deadline=None)
@given(graphs(cost=TIE_COST))
def test_matches_dijkstra_with_zero_costs_and_ties(graph: Graph) -> None:
    check(graph)


def apply_random_change(data: st.DataObject, graph: Graph, cost: st.SearchStrategy) -> None:
    edges = graph.edges()
    kinds = ["add_edge", "exit", "add_node"]
    if edges:
        kinds += ["increase", "decrease", "remove"]
    kind = data.draw(st.sampled_from(kinds))
    node = st.integers(0, graph.n - 1)
    if kind == "add_node":
        new = graph.add_node()
        if data.draw(st.booleans()):  # connect it so later changes reach it
            graph.set_edge(new, data.draw(node), data.draw(cost))
    elif kind == "add_edge":
        graph.set_edge(data.draw(node), data.draw(node), data.draw(cost))
    elif kind == "exit":
        graph.set_exit(data.draw(node), data.draw(st.none() | EXIT_COST | TIE_COST))
    else:
        u, v = data.draw(st.sampled_from(edges))
        old = graph.succ[u][v]
        if kind == "increase":
            graph.set_edge(u, v, old + data.draw(st.floats(0.0, 5.0)))
        elif kind == "decrease":
            graph.set_edge(u, v, old * data.draw(st.floats(0.0, 1.0)))
        else:
            graph.remove_edge(u, v)


@pytest.mark.parametrize("cost", [EDGE_COST, TIE_COST], ids=["random", "zeros_and_ties"])
@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_incremental_changes_match_fresh_dijkstra(cost: st.SearchStrategy, data) -> None:
    graph = data.draw(graphs(cost=cost, max_nodes=15))
    check(graph)
    for _ in range(data.draw(st.integers(1, 20))):
        # Sometimes batch several changes before one replan.
        for _ in range(data.draw(st.integers(1, 3))):
            apply_random_change(data, graph, cost)
        check(graph)


def chain(n: int = 200) -> Graph:
    """0 <- 1 <- ... <- n-1, unit costs, node 0 is the only terminal: cost(i) = i."""
    graph = Graph()
    for i in range(n):
        graph.add_node()
        if i:
            graph.set_edge(i, i - 1, 1.0)
    graph.set_exit(0, 0.0)
    assert graph.planner.replan() == n  # each node settled exactly once
    np.testing.assert_array_equal(graph.planner.costs(), np.arange(n, dtype=float))
    return graph


def test_incremental_work_is_local() -> None:
    graph = chain()
    p = graph.planner

    def backups_for(change) -> int:
        before = p.n_backups
        change()
        p.replan()
        np.testing.assert_allclose(p.costs(), graph.reference(), rtol=1e-12)
        return p.n_backups - before

    # Irrelevant, expensive edges: rhs of the tail does not change, nothing to do.
    assert backups_for(lambda: graph.set_edge(150, 0, 1000.0)) <= 2
    assert backups_for(lambda: graph.set_edge(199, 0, 1000.0)) <= 2
    # Re-costing the far end only touches the last node (raised, then lowered).
    assert backups_for(lambda: graph.set_edge(199, 198, 3.0)) <= 2
    assert backups_for(lambda: graph.set_edge(199, 198, 0.5)) <= 2
    assert backups_for(lambda: graph.remove_edge(199, 0)) <= 2
    # Cheaper edge into the terminal: everything upstream is lowered once ...
    assert backups_for(lambda: graph.set_edge(1, 0, 0.5)) == 199
    # ... dearer: everything upstream is raised to inf and then lowered again.
    assert backups_for(lambda: graph.set_edge(1, 0, 2.0)) == 2 * 199
    # A cheap shortcut near the end improves only the nodes upstream of it.
    assert backups_for(lambda: graph.set_edge(197, 0, 10.0)) == 3  # 197, 198, 199
    # Nothing changed since the last replan: no work.
    assert p.replan() == 0


def test_disconnected_and_exit_updates() -> None:
    graph = Graph()
    a, b, c = graph.add_node(), graph.add_node(), graph.add_node()
    graph.set_edge(a, b, 1.0)
    graph.planner.replan()
    assert graph.planner.costs().tolist() == [math.inf] * 3
    assert graph.planner.best_successor(a) == (None, math.inf)
    graph.set_exit(b, 2.0)
    graph.planner.replan()
    assert graph.planner.costs().tolist() == [3.0, 2.0, math.inf]
    assert graph.planner.best_successor(a) == (b, 3.0)
    assert graph.planner.best_successor(b) == (None, 2.0)
    graph.set_exit(a, 3.0)  # cost tie between exiting and moving: exit wins
    graph.planner.replan()
    assert graph.planner.best_successor(a) == (None, 3.0)
    graph.set_exit(b, None)
    graph.planner.replan()
    assert graph.planner.costs().tolist() == [3.0, math.inf, math.inf]
    assert graph.planner.exit_cost(b) is None and graph.planner.n_nodes == 3
    assert c == 2
    with pytest.raises(ValueError):
        graph.set_exit(a, -1.0)
    with pytest.raises(ValueError):
        graph.planner.set_exit(a, math.nan)


@pytest.mark.parametrize("cost", [EDGE_COST, TIE_COST], ids=["random", "zeros_and_ties"])
@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_lazy_planner_reads_the_same_values(cost: st.SearchStrategy, data) -> None:
    """A lazy planner sweeps only as far as the nodes read need: those values (and, read
    whole, every value) are exactly an eager planner's after the same changes."""
    lazy = Graph(lazy=True)
    n = data.draw(st.integers(1, 12))
    for _ in range(n):
        lazy.add_node()
    for _ in range(data.draw(st.integers(1, 25))):
        for _ in range(data.draw(st.integers(1, 3))):
            apply_random_change(data, lazy, cost)
        lazy.planner.replan()
        if data.draw(st.booleans()):
            nodes = data.draw(st.lists(st.integers(0, lazy.n - 1), max_size=4))
            got = lazy.planner.costs_at(np.array(nodes, dtype=np.int64))
            np.testing.assert_array_equal(got, lazy.reference()[nodes])
            want = _eager_costs(lazy)
            np.testing.assert_array_equal(got, want[nodes])  # bit for bit
    np.testing.assert_array_equal(lazy.planner.costs(), _eager_costs(lazy))
    check_best_successor(lazy)


def _first_best(values: np.ndarray, moving: np.ndarray) -> int | None:
    """The first option of largest finite value among the moving ones."""
    ok = np.flatnonzero(moving & np.isfinite(values))
    return None if not len(ok) else int(ok[np.argmax(values[ok])])


@pytest.mark.parametrize("cost", [EDGE_COST, TIE_COST], ids=["random", "zeros_and_ties"])
@settings(max_examples=25, deadline=None)
@given(data=st.data())
def test_best_option_is_the_choice_from_settled_values(cost: st.SearchStrategy,
                                                       data) -> None:
    """`best_option` sweeps only until line 13's choice is decided: the choice is the one
    the fully settled values give (ties to the first option), and every value read later
    is still an eager planner's."""
    lazy = Graph(lazy=True)
    for _ in range(data.draw(st.integers(1, 12))):
        lazy.add_node()
    for _ in range(data.draw(st.integers(1, 25))):
        for _ in range(data.draw(st.integers(1, 3))):
            apply_random_change(data, lazy, cost)
        lazy.planner.replan()
        ends = np.array(data.draw(st.lists(st.integers(0, lazy.n - 1), max_size=6,
                                           unique=True)), dtype=np.int64)
        ends_cost = np.array([data.draw(cost) for _ in ends], dtype=float)
        item_value = np.array(data.draw(st.lists(st.sampled_from(
            [-3.0, -1.0, -0.5, 0.0, -math.inf]), max_size=3)), dtype=float)
        moving = np.array([data.draw(st.booleans()) for _ in range(len(ends) +
                                                                   len(item_value))],
                          dtype=bool)
        got = lazy.planner.best_option(ends, ends_cost, item_value, moving)
        settled = np.concatenate([-ends_cost + -_eager_costs(lazy)[ends], item_value])
        assert got == _first_best(settled, moving)
    np.testing.assert_array_equal(lazy.planner.costs(), _eager_costs(lazy))


def lazy_chain(n: int = 200) -> Graph:
    """`chain`'s graph under a lazy planner: changes queued, nothing swept yet."""
    graph = Graph(lazy=True)
    for i in range(n):
        graph.add_node()
        if i:
            graph.set_edge(i, i - 1, 1.0)
    graph.set_exit(0, 0.0)
    return graph


def test_best_option_stops_before_the_far_ends() -> None:
    p = lazy_chain().planner
    p.replan()
    # options to nodes 2 and 150 (cost 1 each): node 2 wins long before 150 is settled
    best = p.best_option(np.array([150, 2]), np.array([1.0, 1.0]), np.zeros(0),
                         np.ones(2, dtype=bool))
    assert best == 1
    assert p.n_backups <= 5
    np.testing.assert_array_equal(p.costs(), np.arange(200, dtype=float))


def _eager_costs(graph: Graph) -> np.ndarray:
    """An eager planner fed the graph as it is now, in one batch."""
    eager = Graph()
    for _ in range(graph.n):
        eager.add_node()
    for u, v in graph.edges():
        eager.set_edge(u, v, graph.succ[u][v])
    for t, e in graph.exits.items():
        eager.set_exit(t, e)
    eager.planner.replan()
    return eager.planner.costs().copy()


def test_lazy_planner_leaves_what_nobody_reads() -> None:
    p = lazy_chain().planner
    assert p.replan() == 0  # queued, not swept
    assert p.costs_at(np.array([3]))[0] == 3.0
    assert p.n_backups <= 5  # nodes 0..3 settled, and the next one looked at
    np.testing.assert_array_equal(p.costs(), np.arange(200, dtype=float))
    assert p.n_backups == 200


@pytest.mark.parametrize("lazy", [False, True], ids=["eager", "lazy"])
def test_a_lower_cost_with_more_hops_that_rounds_to_the_same_sum(lazy: bool) -> None:
    """g(u) falls from (0.5, 0) to (0.5 - 2⁻⁵⁴, 1), and 1 + g(u) rounds to 1.5 both ways.

    Before the fix the predecessor p kept rhs (1.5, 1), which no longer rested on
    anything, so a later raise of g(u) did not reach it: p stayed at 1.5 where the
    shortest cost is 6.25 (seen on the arm, Fig. 5 seed 7).
    """
    graph = Graph(lazy=lazy)
    p, u, w = graph.add_node(), graph.add_node(), graph.add_node()
    graph.set_edge(p, u, 1.0)
    graph.set_exit(u, 0.5)
    graph.planner.replan()
    assert graph.planner.costs().tolist() == [1.5, 0.5, math.inf]
    tiny = 2.0 ** -54
    graph.set_exit(w, 0.25)
    graph.set_edge(u, w, 0.25 - tiny)  # g(u) = 0.5 - tiny, one hop more
    graph.planner.replan()
    assert 1.0 + (0.5 - tiny) == 1.5 and graph.planner.cost(u) == 0.5 - tiny
    graph.set_exit(u, None)
    graph.set_exit(w, 5.0)              # g(u) rises to 5.25 - tiny
    graph.planner.replan()
    np.testing.assert_array_equal(graph.planner.costs(), graph.reference())
    assert graph.planner.cost(p) == 1.0 + (5.0 + (0.25 - tiny))
