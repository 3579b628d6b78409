"""Exact incremental shortest-path re-planning ("prioritized sweeping").

Neumann et al. (2007) re-plan on the adaptive state graph after every change with
prioritized sweeping (their ``replan``).  We implement that as the DynamicSWSF-FP scheme
of Ramalingam & Reps (1996), which is LPA* without a heuristic: it keeps the exact
shortest cost-to-terminal of every node while only backing up nodes that a change
actually affects.
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable, Iterable

import numpy as np

# A distance is (cost, hops).  Ties in cost are broken by the number of edges on the path.
# Why: the ordering argument below needs every edge to *strictly* increase the distance.
# With zero-cost edges (or costs that vanish in float rounding, e.g. 1e17 + 1 == 1e17) a
# pure cost key lets an overconsistent node be "confirmed" by a stale neighbour at the
# same key, e.g. two nodes on a zero-cost cycle that keep each other's old value alive.
# Counting hops makes (c, 1) > (0, 0) for every edge, restores the strict order, and
# leaves the cost component equal to the true shortest cost (it is a lexicographic min).
Dist = tuple[float, int]
_INF: Dist = (math.inf, 0)


class PrioritizedSweeping:
    """Exact incremental shortest cost-to-terminal on a directed graph with costs >= 0.

    Computes, for every node ``u``, ``g(u) = min(exit(u), min_{u->v} c(u, v) + g(v))``,
    i.e. the cheapest cost of walking along edges and then stopping at a terminal that
    charges its exit cost (``inf`` when no terminal is reachable).  With costs ``c = -r``
    the corresponding values are ``V = -g``.

    Every node carries ``g`` (current estimate) and ``rhs`` (one-step lookahead from the
    successors' ``g``).  A change only re-evaluates ``rhs`` of the node whose outgoing edge
    or exit changed; nodes with ``g != rhs`` (inconsistent) wait in a priority queue keyed
    by ``min(g, rhs)``.  ``replan`` pops the smallest key first:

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
    """

    def __init__(
        self,
        successors: Callable[[int], Iterable[tuple[int, float]]],
        predecessors: Callable[[int], Iterable[tuple[int, float]]],
    ) -> None:
        # The caller owns the graph and passes filtered views (e.g. visited edges only),
        # so the planner never copies edges and always sees the caller's current graph.
        self._successors = successors
        self._predecessors = predecessors
        self._g: list[Dist] = []
        self._rhs: list[Dist] = []
        self._exit: list[float | None] = []
        # Key under which a node currently sits in the heap (None: not queued).  Heap
        # entries whose key differs are stale and skipped (lazy deletion), which also
        # keeps at most one live entry per node.
        self._queued: list[Dist | None] = []
        self._heap: list[tuple[Dist, int]] = []
        self._cost = np.empty(64)  # float mirror of g for vectorised reads by the agent
        self.n_backups: int = 0

    @property
    def n_nodes(self) -> int:
        return len(self._g)

    def add_node(self) -> int:
        """Add an isolated, non-terminal node; returns its id (= previous node count)."""
        self._g.append(_INF)
        self._rhs.append(_INF)  # g == rhs == inf: consistent, nothing to do
        n = len(self._g)
        if n > len(self._cost):
            self._cost = np.concatenate([self._cost, np.empty_like(self._cost)])
        self._cost[n - 1] = math.inf
        self._exit.append(None)
        self._queued.append(None)
        return len(self._g) - 1

    def set_exit(self, node: int, cost: float | None) -> None:
        """Let ``node`` terminate paying ``cost`` (>= 0); ``None`` makes it non-terminal."""
        if cost is not None and not cost >= 0:  # also rejects NaN
            raise ValueError(f"exit cost must be >= 0, got {cost}")
        self._exit[node] = None if cost is None else float(cost)
        self._update(node)

    def exit_cost(self, node: int) -> float | None:
        return self._exit[node]

    def edge_changed(self, u: int, v: int) -> None:
        """Notify that edge ``u -> v`` was added, removed or re-costed in the caller's graph.

        Only ``rhs(u)`` depends on the edge, so that is all that is re-evaluated; the
        effect on other nodes is propagated by ``replan``.
        """
        del v  # part of the interface for clarity; u's successor scan sees the change
        self._update(u)

    def replan(self) -> int:
        """Process all inconsistent nodes; returns the number of backups (pops) done."""
        pops = 0
        heap, g, rhs, queued, cost = self._heap, self._g, self._rhs, self._queued, self._cost
        while heap:
            key, u = heapq.heappop(heap)
            if queued[u] != key:
                continue  # stale entry: node was re-keyed or became consistent
            queued[u] = None
            pops += 1
            # Invariant: a node is queued under key k iff it is inconsistent and
            # k == min(g, rhs), so here g[u] != rhs[u].
            old_gc, old_gh = g[u]
            if g[u] > rhs[u]:
                g[u] = rhs[u]
                cost[u] = g[u][0]
                gc, gh = g[u]
                # g(u) fell: a predecessor's rhs can only fall to c + g(u), no rescan needed
                for p, c in self._predecessors(u):
                    s = c + gc
                    rc, rh = rhs[p]
                    if s < rc or (s == rc and gh + 1 < rh):  # (s, gh + 1) < rhs[p]
                        rhs[p] = (s, gh + 1)
                        self._requeue(p)
            else:
                g[u] = _INF
                cost[u] = math.inf
                self._update(u)
                # g(u) rose: only predecessors whose rhs rested on u need a full rescan
                for p, c in self._predecessors(u):
                    if rhs[p] == (c + old_gc, old_gh + 1):
                        self._update(p)
        self.n_backups += pops
        return pops

    def _requeue(self, u: int) -> None:
        g, r = self._g[u], self._rhs[u]
        if g == r:
            self._queued[u] = None
            return
        key = g if g < r else r
        if self._queued[u] != key:
            self._queued[u] = key
            heapq.heappush(self._heap, (key, u))

    def cost(self, node: int) -> float:
        """Shortest cost-to-terminal of ``node`` (valid after ``replan``); inf if none."""
        return self._g[node][0]

    def costs(self) -> np.ndarray:
        """``g`` of all nodes as a float64 array (valid after ``replan``)."""
        return self._cost[: len(self._g)]

    def best_successor(self, node: int) -> tuple[int | None, float]:
        """Greedy choice at ``node``: ``(v, c + g(v))`` or ``(None, exit)`` if stopping is best.

        Returns ``(None, inf)`` when nothing is reachable.  Uses the planner's (cost, hops)
        order, so the exit wins cost ties and, after ``replan``, following best
        successors always reaches a terminal (hops strictly decrease), even through
        zero-cost edges.  Among equal successors the first one enumerated wins.
        """
        v, best = self._lookahead(node)
        return v, best[0]

    def _lookahead(self, u: int) -> tuple[int | None, Dist]:
        # rhs(u) and its argmin (None: the exit).  Scans only u's successors, which keeps
        # each backup cheap.  (inf, k) never beats _INF = (inf, 0), so unreachable
        # successors are skipped and "no path" is always represented by _INF exactly.
        ex = self._exit[u]
        best_v: int | None = None
        bc, bh = _INF if ex is None else (ex, 0)
        g = self._g
        for v, c in self._successors(u):
            gc, gh = g[v]
            s = c + gc
            # (s, gh + 1) < (bc, bh), spelled out: this loop is the agent's hot spot, and
            # building a tuple per edge costs more than the comparison
            if s < bc or (s == bc and gh + 1 < bh):
                best_v, bc, bh = v, s, gh + 1
        return best_v, (bc, bh)

    def _update(self, u: int) -> None:
        # Re-evaluate rhs(u) and (re)queue u iff it is inconsistent.  Exact equality is
        # the consistency test: an epsilon could hide real changes and break exactness.
        self._rhs[u] = self._lookahead(u)[1]
        self._requeue(u)  # any stale heap entry for u is skipped on pop
