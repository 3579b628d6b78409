"""Exact incremental shortest-path re-planning ("prioritized sweeping").

Neumann et al. (2007) re-plan on the adaptive state graph after every change with
prioritized sweeping (their ``replan``).  We implement that as the DynamicSWSF-FP scheme
of Ramalingam & Reps (1996), which is LPA* without a heuristic: it keeps the exact
shortest cost-to-terminal of every node while only backing up nodes that a change
actually affects.
"""

from __future__ import annotations

import math

import numpy as np

from graphrl.agents.common.edge_arrays import IN_START, OUT_START, SRC_GOAL, VISITED, EdgeArrays
from graphrl.agents.graph import sweep_kernels as k

# A distance is (cost, hops).  Ties in cost are broken by the number of edges on the path.
# Why: the ordering argument below needs every edge to *strictly* increase the distance.
# With zero-cost edges (or costs that vanish in float rounding, e.g. 1e17 + 1 == 1e17) a
# pure cost key lets an overconsistent node be "confirmed" by a stale neighbour at the
# same key, e.g. two nodes on a zero-cost cycle that keep each other's old value alive.
# Counting hops makes (c, 1) > (0, 0) for every edge, restores the strict order, and
# leaves the cost component equal to the true shortest cost (it is a lexicographic min).
Dist = tuple[float, int]

_INITIAL_CAPACITY = 64  # nodes; the state arrays double when full


class PrioritizedSweeping:
    """Exact incremental shortest cost-to-terminal on a directed graph with costs >= 0.

    Computes, for every node ``u``, ``g(u) = min(exit(u), min_{u->v} c(u, v) + g(v))``,
    i.e. the cheapest cost of walking along edges and then stopping at a terminal that
    charges its exit cost (``inf`` when no terminal is reachable).  With costs ``c = -r``
    the corresponding values are ``V = -g``.

    Every node carries ``g`` (current estimate) and ``rhs`` (one-step lookahead from the
    successors' ``g``).  A change only marks the node whose outgoing edge or exit changed
    as pending; ``replan`` first re-evaluates ``rhs`` of every pending node at once (the
    same as re-evaluating it at each change: ``rhs(u)`` depends only on u's exit, u's edges
    and its successors' ``g``, and ``g`` changes only inside ``replan``).  Nodes with
    ``g != rhs`` (inconsistent) wait in a priority queue keyed by ``min(g, rhs)``, and
    ``replan`` pops the smallest key first:

    * overconsistent (``g > rhs``): ``rhs`` is final, as every node that could still lower
      it has a larger key (edges strictly increase distances), so set ``g = rhs`` -- a
      Dijkstra step -- and re-evaluate the predecessors;
    * underconsistent (``g < rhs``): the old ``g`` lost its support, so set ``g = inf``
      and re-evaluate the node itself and its predecessors; it comes back later, at its
      new key, as an overconsistent node.

    Keys popped are nondecreasing, so a node is popped at most twice per batch of changes
    (once raised to ``inf``, once lowered to its final value), and nodes whose value is
    unaffected are never touched.  Comparisons are exact (no epsilon): the values are the
    same float sums a Dijkstra would form, and exactness is what guarantees termination.
    Edge costs must be >= 0 (not checked per edge, to keep backups cheap); keys are
    ``(cost, hops)`` pairs, see ``Dist``, so zero-cost edges and cycles are handled.

    The graph is an `EdgeArrays` owned by the caller, read through a view (``reverse``:
    successors along in-edges; ``visited_only``; ``no_goal_out``: no edge out of a goal
    node; see `sweep_kernels`), so the planner never copies edges and always sees the
    caller's current graph.  The work runs in compiled kernels (`sweep_kernels`); this
    class holds the state arrays and the pending nodes.
    """

    def __init__(self, graph: EdgeArrays, reverse: bool = False, visited_only: bool = False,
                 no_goal_out: bool = False, lazy: bool = False) -> None:
        self.graph = graph
        # lazy: `replan` only queues what changed, and the sweep runs when values are read,
        # only as far as the nodes read need (`costs_at`); what it leaves queued may be
        # superseded by later changes before anyone reads it. The values read are the same:
        # the shortest costs are unique, however the sweeps are split.
        self.lazy = bool(lazy)
        self._size = 0  # nodes queued between sweeps (lazy only; else always 0)
        self.reverse = bool(reverse)
        # slot filter of the view: flags & mask == want
        self.mask = (VISITED if visited_only else 0) | (SRC_GOAL if no_goal_out else 0)
        self.want = VISITED if visited_only else 0
        self._n = 0
        self._fs, self._hs = _fresh_state(_INITIAL_CAPACITY)
        self._heap = np.empty(_INITIAL_CAPACITY, dtype=np.int64)  # the queue, in replan
        # exits as given (None: non-terminal); the kernels read fs[F_EXIT], where a
        # non-terminal's exit is inf: (inf, 0) is exactly "no path"
        self._exit: list[float | None] = []
        # nodes whose rhs may have changed since the last replan (duplicates are harmless:
        # a re-evaluation finds the same rhs and the node already queued under its key)
        self._pending: list[int] = []
        self.n_backups: int = 0

    @property
    def n_nodes(self) -> int:
        return self._n

    def add_node(self) -> int:
        """Add an isolated, non-terminal node; returns its id (= previous node count)."""
        n = self._n
        if n == self._fs.shape[1]:
            fs, hs = _fresh_state(2 * n)
            fs[:, :n], hs[:, :n] = self._fs, self._hs
            self._fs, self._hs = fs, hs
            heap = np.empty(2 * n, dtype=np.int64)
            heap[: self._size] = self._heap[: self._size]
            self._heap = heap
        self._n = n + 1
        self._exit.append(None)  # g == rhs == (inf, 0): consistent, nothing to do
        return n

    def set_exit(self, node: int, cost: float | None) -> None:
        """Let ``node`` terminate paying ``cost`` (>= 0); ``None`` makes it non-terminal."""
        if cost is not None and not cost >= 0:  # also rejects NaN
            raise ValueError(f"exit cost must be >= 0, got {cost}")
        self._exit[node] = None if cost is None else float(cost)
        self._fs[k.F_EXIT, node] = math.inf if cost is None else float(cost)
        self._pending.append(node)

    def exit_cost(self, node: int) -> float | None:
        return self._exit[node]

    def edge_changed(self, u: int, v: int) -> None:
        """Notify that edge ``u -> v`` (in this planner's view) was added, removed or re-costed.

        Only ``rhs(u)`` depends on the edge, so only u becomes pending; the effect on other
        nodes is propagated by ``replan``.
        """
        del v  # part of the interface for clarity; u's successor scan sees the change
        self._pending.append(u)

    def edges_changed(self, us: list[int]) -> None:
        """`edge_changed` for edges out of each u in turn (their ends are not needed)."""
        self._pending.extend(us)

    def replan(self) -> int:
        """Process all inconsistent nodes; returns the number of backups (pops) done.

        A lazy planner only queues them here; reading values sweeps (see `costs_at`)."""
        if self.lazy:
            self._absorb()
            return 0
        if not self._pending:
            return 0  # every node is consistent between replans: nothing can be queued
        pending = np.asarray(self._pending, dtype=np.int64)
        self._pending = []
        pops = k.replan(pending, self._fs, self._hs, self._heap, self.graph.node_int,
                        *self._succ(), *self._pred(), self.mask, self.want)
        self.n_backups += pops
        return pops

    def _absorb(self) -> None:
        if self._pending:
            pending = np.asarray(self._pending, dtype=np.int64)
            self._pending = []
            self._size = k.absorb(pending, self._fs, self._hs, self._heap, self._size,
                                  self.graph.node_int, *self._succ(), self.mask, self.want)

    def _settle(self, nodes: np.ndarray) -> None:
        # lazy: sweep until `nodes` (every node if empty) hold their shortest costs
        self._absorb()
        if self._size:
            pops, self._size = k.sweep(self._fs, self._hs, self._heap, self._size,
                                       self.graph.node_int, *self._succ(), *self._pred(),
                                       self.mask, self.want, nodes)
            self.n_backups += pops

    def cost(self, node: int) -> float:
        """Shortest cost-to-terminal of ``node`` (valid after ``replan``); inf if none."""
        return float(self.costs_at(np.array([node], dtype=np.int64))[0])

    def costs(self) -> np.ndarray:
        """``g`` of all nodes as a float64 array (valid after ``replan``)."""
        if self.lazy:
            self._settle(np.zeros(0, dtype=np.int64))
        return self._fs[k.F_G, : self._n]

    def costs_at(self, nodes: np.ndarray) -> np.ndarray:
        """``g`` of the given nodes (valid after ``replan``); a lazy planner sweeps only as
        far as these need."""
        nodes = np.asarray(nodes, dtype=np.int64)
        if self.lazy and len(nodes):
            self._settle(nodes)
        return self._fs[k.F_G, nodes]

    def best_option(self, ends: np.ndarray, ends_cost: np.ndarray, item_value: np.ndarray,
                    moving: np.ndarray) -> int | None:
        """Line 13's choice from this planner's values: the first option of largest finite
        value among those ``moving``, where option i < len(ends) is an edge to ``ends[i]``
        valued (-cost) + (-g(end)) and the rest are items of known value. A lazy planner
        sweeps only until the answer is decided, which is often well before every end
        holds its final g (`sweep_kernels.sweep_best`); None if no option qualifies."""
        self._absorb()
        best, pops, self._size = k.sweep_best(
            self._fs, self._hs, self._heap, self._size, self.graph.node_int, *self._succ(),
            *self._pred(), self.mask, self.want, np.asarray(ends, dtype=np.int64),
            np.asarray(ends_cost, dtype=float), np.asarray(item_value, dtype=float),
            np.asarray(moving, dtype=np.bool_))
        self.n_backups += pops
        return None if best < 0 else int(best)

    def best_successor(self, node: int) -> tuple[int | None, float]:
        """Greedy choice at ``node``: ``(v, c + g(v))`` or ``(None, exit)`` if stopping is best.

        Returns ``(None, inf)`` when nothing is reachable.  Uses the planner's (cost, hops)
        order, so the exit wins cost ties and, after ``replan``, following best
        successors always reaches a terminal (hops strictly decrease), even through
        zero-cost edges.  Among equal successors the first one enumerated wins.
        """
        if self.lazy:
            self._settle(np.zeros(0, dtype=np.int64))
        v, c, _ = k.lookahead(node, self._fs, self._hs, self.graph.node_int, *self._succ(),
                              self.mask, self.want)
        return (None if v < 0 else int(v)), float(c)

    # the pools the view reads (looked up each time: a pool is replaced when it grows)
    def _succ(self) -> tuple[np.ndarray, np.ndarray, int]:
        g = self.graph
        return (g.in_int, g.in_cost, IN_START) if self.reverse else (
            g.out_int, g.out_cost, OUT_START)

    def _pred(self) -> tuple[np.ndarray, np.ndarray, int]:
        g = self.graph
        return (g.out_int, g.out_cost, OUT_START) if self.reverse else (
            g.in_int, g.in_cost, IN_START)


def _fresh_state(capacity: int) -> tuple[np.ndarray, np.ndarray]:
    """State arrays of ``capacity`` fresh nodes: g = rhs = (inf, 0), no exit, not queued."""
    fs = np.full((4, capacity), math.inf)
    hs = np.zeros((5, capacity), dtype=np.int64)
    hs[k.H_POS] = k.NOT_QUEUED
    return fs, hs
