"""§4.6 insert_new_node, update_edge, and exploration edges.

A node x' visited for the first time joins the graph with optimistic edges to and from its
neighbours (reward: minus the controller's planned duration), and invalidates exploration
nodes nearby whose var_σ falls below θexp_min. A new edge that would raise c(x^S, ·) at
its end goes on Q as an exploration edge with σ(e) = c(x^S, x') + r̂(e) + V(x'').
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
from numba import njit

from graphrl.agents.common.edge_arrays import EDGE_OUT_SLOT, FLAGS, VISITED
from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.graph.exploration import ExplorationScorer
from graphrl.agents.graph.hooks import PAPER, Addition
from graphrl.agents.graph.planners import GraphPlanners
from graphrl.agents.graph.queue import ExplorationQueue
from graphrl.tasks.base import Prior

# Exploration nodes farther than this many kernel bandwidths β from x' keep their var_σ:
# the kernel of the one new training point is exp(-9/2) ≈ 0.011 there, too small to push
# a variance across θexp_min, so they are not re-scored.
INVALIDATION_RADIUS = 3.0


class InsertedNode(NamedTuple):
    node: int         # id of x'
    edges: list[int]  # the optimistic edges created to and from it (candidate exploration edges)


class GraphInsertion:
    """Grows the graph: nodes, edges and the exploration edges they create."""

    def __init__(self, prior: Prior, graph: StateGraph, planners: GraphPlanners,
                 queue: ExplorationQueue, scorer: ExplorationScorer, neighbour_radius: float,
                 beta: float, hooks: Addition = PAPER) -> None:
        self.prior, self.graph, self.planners = prior, graph, planners
        self.queue, self.scorer = queue, scorer
        self.controller = prior.controller
        self.neighbour_radius, self.beta = neighbour_radius, beta
        self.hooks = hooks  # the additions' say in a new node's links and edge rewards

    def add_node(self, x: np.ndarray) -> int:
        i = self.graph.add_node(x, bool(self.prior.in_goal(x)))
        self.scorer.add_node(x)
        self.planners.add_node(i)
        return i

    def insert_new_node(self, x_new: np.ndarray, came_from: int,
                        theta_exp_min: float) -> InsertedNode:
        """Line 21: add x' with optimistic edges to and from every node within the radius."""
        g = self.graph
        i = self.add_node(x_new)
        near = self.hooks.neighbours(set(g.within(x_new, self.neighbour_radius)), came_from)
        near.discard(i)
        js = sorted(near)
        # r̂ of i -> j, also that of j -> i; (i, j) then (j, i) for each j in turn
        r_hat = -self.controller.planned_duration(g.positions[i], g.positions[js])
        edges = g.add_edge_pairs(i, js, r_hat, visited=False)
        self.planners.edges_changed([g.src[e] for e in edges], [g.dst[e] for e in edges],
                                    visited=False)
        self._invalidate_exploration_nodes(x_new, theta_exp_min)
        return InsertedNode(i, edges)

    def _invalidate_exploration_nodes(self, x_new: np.ndarray, theta_exp_min: float) -> None:
        """Drop exploration nodes whose GP variance has now fallen below θexp_min."""
        q = self.queue
        near = q.node_items_near(x_new, INVALIDATION_RADIUS * self.beta)
        if not len(near):
            return
        var = self.scorer.gp_variance(q.pos[near])
        q.deactivate(near[var <= theta_exp_min])

    def update_edge(self, x: int, y: int, reward: float) -> None:
        """Lines 22/25: the observed reward replaces the optimistic one (a running mean)."""
        g = self.graph
        reward = self.hooks.edge_reward(x, y, reward)
        e = g.edge_id(x, y)
        if e is None:
            e = g.add_edge(x, y, reward, visited=True)
        else:
            g.observe_edge(e, reward)
        self.planners.edge_changed(x, y, visited=True)

    def delete_edge(self, x: int, y: int) -> None:
        """Line 17: the controller cannot complete x -> y."""
        visited = self.graph.visited[self.graph.edge_id(x, y)]
        self.graph.remove_edge(x, y)
        self.planners.edge_changed(x, y, visited)

    def insert_exploration_edges(self, edges: list[int]) -> None:
        """New edges that would shorten the visited path to their end node go on Q.

        Reads c(x^S, ·) and V, so C and V must be re-planned after the insertion first.
        """
        g, a = self.graph, self.graph.arrays
        found, sigma, exit_value = _exploration_edges(
            np.asarray(edges, dtype=np.int64), a.edge_int, a.out_int, a.out_cost, a.goal,
            -self.planners.C.costs(), -self.planners.V.costs(), self.hooks.ends_at_goal)
        self.queue.insert_exploration_edges(found, a.src[found], g.positions[a.dst[found]],
                                            sigma, exit_value)

    def stale_exploration_edges(self, items: np.ndarray) -> np.ndarray:
        """Exploration edges already traversed, deleted, or no longer a shortcut."""
        g, q = self.graph, self.queue
        cost = self.planners.C.costs()  # path value c(x^S, ·) = -cost, read once per call
        items = np.asarray(items, dtype=np.int64)
        if not len(items):
            return items
        a = g.arrays
        return _stale_edges(items, q.edge, a.edge_int, a.out_int, a.out_cost,
                            np.asarray(cost, dtype=float))


@njit(cache=True)
def _exploration_edges(edges, edge_int, out_int, out_cost, goal, c, v, goal_ends):
    """The edges that would shorten the visited path to their end, in order: alive, not
    visited, (with goal_ends, an addition) not out of a goal node, c(a) finite,
    c(a) + r(e) > c(b) and V(b) finite; with σ = c(a) + (r(e) + V(b)) and the exit value
    r(e) + V(b)."""
    found = np.empty(len(edges), dtype=np.int64)
    sigma = np.empty(len(edges))
    exit_value = np.empty(len(edges))
    m = 0
    for t in range(len(edges)):
        e = edges[t]
        slot = edge_int[EDGE_OUT_SLOT, e]
        if slot < 0 or (out_int[FLAGS, slot] & VISITED) != 0:
            continue
        src, dst = edge_int[0, e], edge_int[1, e]
        if goal_ends and goal[src]:
            continue
        reward = -out_cost[slot]
        if np.isfinite(c[src]) and c[src] + reward > c[dst] and np.isfinite(v[dst]):
            found[m] = e
            exit_value[m] = reward + v[dst]
            sigma[m] = c[src] + exit_value[m]
            m += 1
    return found[:m], sigma[:m], exit_value[:m]


@njit(cache=True)
def _stale_edges(items, item_edge, edge_int, out_int, out_cost, cost):
    """The items whose edge is removed (no out-slot), visited, or no longer a shortcut:
    c(x^S, a) + r(e) <= c(x^S, b), with the reward read back as -cost (exact)."""
    out = np.empty(len(items), dtype=np.int64)
    m = 0
    for t in range(len(items)):
        e = item_edge[items[t]]
        slot = edge_int[EDGE_OUT_SLOT, e]
        if (slot < 0 or (out_int[FLAGS, slot] & VISITED) != 0
                or -cost[edge_int[0, e]] + -out_cost[slot] <= -cost[edge_int[1, e]]):
            out[m] = items[t]
            m += 1
    return out[:m]
