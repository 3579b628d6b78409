"""§4.4 replan: the value functions V, V^exp and the path return c(x^S, ·) on the graph.

* V: the task policy's cost-to-go over every edge (optimistic ones included), with every
  item of Q as a terminal (exit reward = its exit value) and the goal nodes as terminals.
* V^exp: the same edges, with *only* the θσ targets of Q as terminals (§4.3), so the
  exploration policy keeps refining around the best known route.
* C: c(x^S, ·), the return from the start over *visited* edges only (the graph read
  backwards); §4.2 uses it for σ, as optimistic edges would make every σ look alike.

All three are incremental (`PrioritizedSweeping`): the agent reports every edge change
through `edge_changed` and every exit change through `set_exits`.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.graph.hooks import PAPER, Addition
from graphrl.agents.graph.planning import PrioritizedSweeping
from graphrl.agents.graph.queue import ExplorationQueue


class GraphPlanners:
    """V, V^exp and C over one StateGraph, and the replan sequence of line 12."""

    def __init__(self, graph: StateGraph, hooks: Addition = PAPER) -> None:
        self.graph = graph
        self.hooks = hooks  # the additions' say in the exploration-edge targets and V^exp
        arrays = graph.arrays
        self.V = PrioritizedSweeping(arrays)
        # Lazy: line 13 reads V^exp only at x's successors, so it is swept only as far as
        # they need. With `hooks.ends_at_goal` it has no edge out of a goal node.
        self.V_exp = PrioritizedSweeping(arrays, no_goal_out=hooks.ends_at_goal, lazy=True)
        self.C = PrioritizedSweeping(arrays, reverse=True, visited_only=True)
        self._path_cache: tuple[np.ndarray, np.ndarray] = (np.zeros(0, np.int64), np.zeros(0))
        # best_path's last answer and what it depended on: C's g (which only a backup can
        # change) and the node set (a new goal node); asked several times a step
        self._path_last: tuple[tuple[int, int], np.ndarray] | None = None
        # where each node first sits on that path (its last node aside), and the path's
        # node set: both asked at every step
        self._path_places: tuple[np.ndarray, dict[int, int], set[int]] | None = None

    # changes ---------------------------------------------------------------------------
    def add_node(self, node: int) -> None:
        for planner in (self.V, self.V_exp, self.C):
            planner.add_node()
        if self.graph.in_goal[node]:
            self.V.set_exit(node, 0.0)

    def edge_changed(self, u: int, v: int, visited: bool) -> None:
        self.V.edge_changed(u, v)
        self.V_exp.edge_changed(u, v)
        if visited:
            self.C.edge_changed(v, u)

    def edges_changed(self, us: list[int], vs: list[int], visited: bool) -> None:
        """`edge_changed(u, v, visited)` for each pair in turn."""
        self.V.edges_changed(us)
        self.V_exp.edges_changed(us)
        if visited:
            self.C.edges_changed(vs)

    def set_exits(self, queue: ExplorationQueue) -> None:
        """Re-set the exits of V and V^exp at the nodes whose items in Q changed."""
        for p in queue.take_changed():
            goal = 0.0 if self.graph.in_goal[p] else None
            best_node, best_exp = queue.planner_exits(p)
            self.V.set_exit(p, goal if goal is not None else _cost(best_node))
            # §4.4: V^exp has *only* the targets within θσ of σ_max as terminals
            self.V_exp.set_exit(p, _cost(best_exp))

    # values (rewards, not costs) --------------------------------------------------------
    def value(self, nodes) -> np.ndarray:
        """V(x), the task policy's value."""
        return -self.V.costs()[nodes]

    def value_exp(self) -> np.ndarray:
        """V^exp at every node."""
        return -self.V_exp.costs()

    def value_exp_at(self, nodes) -> np.ndarray:
        """V^exp at the given nodes (its lazy planner sweeps only as far as they need)."""
        return -self.V_exp.costs_at(nodes)

    def best_exp_option(self, ends: np.ndarray, ends_cost: np.ndarray,
                        item_value: np.ndarray, moving: np.ndarray) -> int | None:
        """Line 13 on V^exp: see `PrioritizedSweeping.best_option`."""
        return self.V_exp.best_option(ends, ends_cost, item_value, moving)

    def path_value(self, nodes) -> np.ndarray:
        """c(x^S, x): return of the best path from the start over visited edges."""
        return -self.C.costs()[nodes]

    # line 12 ----------------------------------------------------------------------------
    def replan(self, queue: ExplorationQueue, theta_sigma: float,
               stale_edges: Callable[[np.ndarray], np.ndarray]) -> None:
        """[V, V^exp, Q] = replan(G): C, then Q's targets and exits, then V and V^exp.

        C goes first because σ of every item in Q reads c(x^S, ·). The θσ targets depend
        only on C, the graph and Q, not on V, so one selection serves both planners.
        """
        self.C.replan()
        path_value = self.path_value(slice(None))
        queue.select_targets(path_value, theta_sigma, stale_edges,
                             self.hooks.exploration_edge_floor(path_value))
        self.set_exits(queue)
        self.V.replan()
        self.V_exp.replan()

    def best_return(self, path_value: np.ndarray | None = None) -> float:
        """The best return found so far: c(x^S, ·) at a goal node (-inf before the first)."""
        if path_value is None:
            path_value = self.path_value(slice(None))
        goals = self.graph.goal_ids
        return float(path_value[goals].max()) if len(goals) else -np.inf

    def replan_values(self) -> None:
        """C and V only: what the exploration-edge test of §4.6 reads after insert_new_node."""
        self.C.replan()
        self.V.replan()

    # the task policy's path --------------------------------------------------------------
    def best_path(self) -> np.ndarray:
        """Nodes of the best known start-to-goal path over visited edges (the task policy's).

        Read backwards from the goal node with the best c(x^S, ·); cached while the path
        costs along it are unchanged, which is all a backtrack depends on.
        """
        g = self.graph
        key = (self.C.n_backups, g.n_nodes)
        if self._path_last is not None and self._path_last[0] == key:
            return self._path_last[1]
        path = self._best_path()
        self._path_last = (key, path)
        return path

    def best_path_place(self, node: int) -> int | None:
        """The first place of ``node`` on `best_path` before its last node (None if none)."""
        return self._places()[1].get(node)

    def on_best_path(self, node: int) -> bool:
        """Whether ``node`` is one of `best_path`'s nodes."""
        return node in self._places()[2]

    def _places(self) -> tuple[np.ndarray, dict[int, int], set[int]]:
        path = self.best_path()
        if self._path_places is None or self._path_places[0] is not path:
            places: dict[int, int] = {}
            for i, v in enumerate(path[:-1].tolist()):
                places.setdefault(v, i)
            self._path_places = (path, places, set(path.tolist()))
        return self._path_places

    def _best_path(self) -> np.ndarray:
        g = self.graph
        c = self.C.costs()
        goals = g.goal_ids
        goals = goals[np.isfinite(c[goals])]
        if not len(goals):
            return np.zeros(0, dtype=np.int64)
        end = int(goals[np.argmin(c[goals])])
        path, cost = self._path_cache
        if len(path) and path[-1] == end and np.array_equal(c[path], cost):
            return path
        nodes = [end]
        while nodes[-1] != 0 and len(nodes) <= g.n_nodes:
            v = nodes[-1]
            # the predecessor a shortest path came through: ties go to the smaller id
            best = min(((u, -g.reward[e]) for u, e in g.pred[v].items() if g.visited[e]),
                       key=lambda uc: (c[uc[0]] + uc[1], uc[0]), default=None)
            if best is None:
                break
            nodes.append(best[0])
        path = np.asarray(nodes[::-1], dtype=np.int64)
        self._path_cache = (path, c[path].copy())
        return path


def _cost(exit_value: float | None) -> float | None:
    return None if exit_value is None else -exit_value
