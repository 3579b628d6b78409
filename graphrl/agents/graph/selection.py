"""§4.5 line 13: select the next edge ε-greedily from V^exp.

The options at node x are its real out-edges, valued r(e) + V^exp(x'), and the exploration
edges of the θσ targets rooted at x, valued by their exit reward (§4.3).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numba import njit

from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.graph.planners import GraphPlanners
from graphrl.agents.graph.queue import NODE, ExplorationQueue
from graphrl.tasks.base import Prior


@dataclass(frozen=True)
class Action:
    """What the exploration policy chose at the current node."""

    target: np.ndarray
    node: int | None = None   # destination node of a real edge (or of an exploration edge)
    item: int | None = None   # exploration-queue item consumed by this action


@dataclass(frozen=True)
class Options:
    """The candidate actions at x, as arrays: value, destination node and Q item (-1: none).

    Arrays rather than a list of tuples: late in a run a node can hold over a thousand live
    θσ targets (puddle, θexp_min ending at 0.002: 1,570 options per step on average), and
    building, filtering and sorting them one Python tuple at a time was most of the run.
    """

    value: np.ndarray
    node: np.ndarray
    item: np.ndarray


def _edge_options(x: int, graph: StateGraph,
                  value_at: Callable[[np.ndarray], np.ndarray]) -> Options:
    """x's real out-edges, each valued r(e) + value_at(its end), in the order of x's
    out-list (the arrays' copy of it: cost = -reward exactly, so -cost is the reward)."""
    ends, cost = graph.arrays.out_list(x)
    return Options(-cost + value_at(ends), ends.copy(), np.full(len(ends), -1, dtype=np.int64))


def select_action(x: int, state: np.ndarray, prior: Prior, graph: StateGraph,
                  queue: ExplorationQueue, planners: GraphPlanners, epsilon: float,
                  rng: np.random.Generator,
                  sample_new_node: Callable[[int], np.ndarray]) -> Action:
    """ε-greedy on V^exp over real out-edges and the exploration targets rooted at x."""
    g, q = graph, queue
    ends, cost = g.arrays.out_list(x)
    delta = prior.controller.delta
    state = np.asarray(state, dtype=float)
    # the options: x's out-edges, then x's live θσ targets in the order they were queued
    # (an exploration node's option has no destination node; an edge's, the edge's end),
    # and whether each one's target is farther than δ from the state, in one pass
    queued = q.by_parent.get(x)
    nodes, item_ids, item_value, moving = _options(
        ends, _NO_ITEMS if queued is None else queued, q.active, q.in_targets, q.kind,
        q.edge, g.arrays.dst, q.exit_value, q.pos, g.positions, state, float(delta))

    def exp_options() -> Options:
        # V^exp is read only here, at x's successors: its planner sweeps only as far as
        # they need
        return Options(np.concatenate([-cost + planners.value_exp_at(ends), item_value]),
                       nodes, item_ids)

    def target(o: Options, i: int) -> np.ndarray:
        # an exploration node's own position, else the position of the destination node
        return q.pos[o.item[i]].copy() if o.node[i] < 0 else g.positions[o.node[i]]

    def moves(o: Options, i: int) -> bool:
        # a target within δ of the actual state is "reached" without moving: a
        # zero-time transition that would let the agent cycle without the clock running
        return (math.isfinite(o.value[i])
                and float(prior.distance(target(o, i), state)) > delta)

    compiled = type(prior).distance is Prior.distance  # the plain metric: compiled tests

    def best_moving(o: Options) -> int | None:
        if compiled:
            return _best_moving_compiled(o, q.pos, g.positions, state, delta)
        return _best_moving(o, moves)

    options: Options | None = None
    if compiled:
        # the same choice as best_moving(exp_options()), with V^exp swept only until the
        # choice is decided
        best = planners.best_exp_option(ends, cost, item_value, moving)
    else:
        options = exp_options()
        best = best_moving(options)
    if best is None:
        # no exploration target is reachable: follow the task policy instead
        options = _edge_options(x, g, planners.value)
        best = best_moving(options)
    if best is None:
        # nothing known leads anywhere: step to a random neighbour state
        cand = sample_new_node(x)
        t = cand[0] if len(cand) else prior.start
        return Action(np.asarray(t, dtype=float))
    if rng.uniform() < epsilon:
        options = exp_options() if options is None else options
        finite = [i for i in range(len(options.value)) if moves(options, i)]
        best = finite[int(rng.integers(len(finite)))]
    if options is None:
        options = Options(np.zeros(0), nodes, item_ids)  # only the choice's target is read
    node, item = int(options.node[best]), int(options.item[best])
    return Action(target(options, best), node=None if node < 0 else node,
                  item=None if item < 0 else item)


def _best_moving_compiled(options: Options, item_pos: np.ndarray, positions: np.ndarray,
                          state: np.ndarray, delta: float) -> int | None:
    """`_best_moving` with `select_action`'s test of a move (its target farther than δ
    from the state, by the task's Euclidean metric) in one compiled pass."""
    best = _best_moving_kernel(options.value, options.node, options.item, item_pos,
                               positions, state, float(delta))
    return None if best < 0 else int(best)


@njit(cache=True)
def _moves(i, node, item, item_pos, positions, state, delta) -> bool:
    # option i's target farther than δ from the state, by the Euclidean metric summed
    # coordinate by coordinate, as row_norms sums it
    s = 0.0
    for c in range(len(state)):
        d = (item_pos[item[i], c] if node[i] < 0 else positions[node[i], c]) - state[c]
        s = d * d if c == 0 else s + d * d
    return np.sqrt(s) > delta


_NO_ITEMS = np.zeros(0, dtype=np.int64)


@njit(cache=True)
def _options(ends, queued, active, in_targets, kind, edge, edge_dst, exit_value, item_pos,
             positions, state, delta):
    """Line 13's options at a node: its out-edges' ends, then its items among ``queued``
    that are active θσ targets. Returns each option's destination node (-1: an exploration
    node's own position), item (-1: a real edge), the items' exit values, and whether
    each option's target is farther than δ from the state (`_moves`)."""
    n_edges = len(ends)
    targets = np.empty(len(queued), dtype=np.int64)
    m = 0
    for j in range(len(queued)):
        i = queued[j]
        if active[i] and in_targets[i]:
            targets[m] = i
            m += 1
    node = np.empty(n_edges + m, dtype=np.int64)
    item = np.empty(n_edges + m, dtype=np.int64)
    value = np.empty(m)
    for i in range(n_edges):
        node[i] = ends[i]
        item[i] = -1
    for j in range(m):
        i = targets[j]
        node[n_edges + j] = -1 if kind[i] == NODE else edge_dst[edge[i]]
        item[n_edges + j] = i
        value[j] = exit_value[i]
    moving = np.empty(n_edges + m, dtype=np.bool_)
    for i in range(n_edges + m):
        moving[i] = _moves(i, node, item, item_pos, positions, state, delta)
    return node, item, value, moving


@njit(cache=True)
def _best_moving_kernel(value, node, item, item_pos, positions, state, delta):
    v = np.empty(len(value))
    for i in range(len(value)):
        v[i] = value[i] if np.isfinite(value[i]) else -np.inf
    while len(v):
        i = np.argmax(v)  # the first of equal values, as numpy's
        if v[i] == -np.inf:
            return -1
        if _moves(i, node, item, item_pos, positions, state, delta):
            return i
        v[i] = -np.inf
    return -1


def _best_moving(options: Options, moves: Callable[[Options, int], bool]) -> int | None:
    """The first option of largest value among those that move (None if none does).

    The same as argmax over the options that move, but the distance test in ``moves``
    runs only on the options tried best-first until one moves, not on all.
    """
    # best-first over the finite values, ties to the earlier option: argmax returns the
    # first maximum, and an option tried is set to -inf (usually the first one moves)
    value = np.where(np.isfinite(options.value), options.value, -np.inf)
    while len(value):
        i = int(np.argmax(value))
        if value[i] == -np.inf:
            return None
        if moves(options, i):
            return i
        value[i] = -np.inf
    return None
