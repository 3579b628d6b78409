"""§4.5 line 13: select the next edge ε-greedily from V^exp.

The options at node x are its real out-edges, valued r(e) + V^exp(x'), and the exploration
edges of the θσ targets rooted at x, valued by their exit reward (§4.3).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.graph.planners import GraphPlanners
from graphrl.agents.graph.queue import ExplorationQueue
from graphrl.tasks.base import Prior


@dataclass(frozen=True)
class Action:
    """What the exploration policy chose at the current node."""

    target: np.ndarray
    node: int | None = None   # destination node of a real edge (or of an exploration edge)
    item: int | None = None   # exploration-queue item consumed by this action


# a candidate action: (value, node, item); its target is built only for the one chosen
Option = tuple[float, int | None, int | None]


def select_action(x: int, state: np.ndarray, prior: Prior, graph: StateGraph,
                  queue: ExplorationQueue, planners: GraphPlanners, epsilon: float,
                  rng: np.random.Generator,
                  sample_new_node: Callable[[int], np.ndarray]) -> Action:
    """ε-greedy on V^exp over real out-edges and the exploration targets rooted at x."""
    g, q = graph, queue
    pos = g.positions
    reward = g.reward
    # values as Python floats: the same sums as with numpy scalars, at a fraction of the
    # cost (most options are discarded, so the loop's per-option cost is what counts)
    succ = list(g.succ[x].items())
    # V^exp is read only here, at x's successors: its planner sweeps only as far as they need
    v_exp = planners.value_exp_at([j for j, _ in succ]).tolist()
    options: list[Option] = [(reward[e] + v, j, None)
                             for (j, e), v in zip(succ, v_exp, strict=True)]
    items = q.live_items(x)
    items = items[q.in_targets[items]]
    if len(items):
        # an exploration node's option has no destination node; an edge's, the edge's end
        ends = q.item_ends(items, g.arrays.dst)
        for v, j, i in zip(q.exit_value[items].tolist(), ends.tolist(), items.tolist(),
                           strict=True):
            options.append((v, None if j < 0 else j, i))
    delta = prior.controller.delta

    def target(o: Option) -> np.ndarray:
        # an exploration node's own position, else the position of the destination node
        return q.pos[o[2]].copy() if o[1] is None else pos[o[1]]

    def moves(o: Option) -> bool:
        # a target within δ of the actual state is "reached" without moving: a
        # zero-time transition that would let the agent cycle without the clock running
        return math.isfinite(o[0]) and float(prior.distance(target(o), state)) > delta

    best = _best_moving(options, moves)
    if best is None:
        # no exploration target is reachable: follow the task policy instead
        v = planners.value(slice(None)).tolist()
        options = [(reward[e] + v[j], j, None) for j, e in g.succ[x].items()]
        best = _best_moving(options, moves)
    if best is None:
        # nothing known leads anywhere: step to a random neighbour state
        cand = sample_new_node(x)
        t = cand[0] if len(cand) else prior.start
        return Action(np.asarray(t, dtype=float))
    if rng.uniform() < epsilon:
        finite = [o for o in options if moves(o)]
        best = finite[int(rng.integers(len(finite)))]
    return Action(target(best), node=best[1], item=best[2])


def _best_moving(options: list[Option], moves: Callable[[Option], bool]) -> Option | None:
    """The first option of largest value among those that move (None if none does).

    The same as argmax over ``[o for o in options if moves(o)]``, but the distance test in
    ``moves`` runs only on the options tried best-first until one moves, not on all.
    """
    order = sorted((i for i, o in enumerate(options) if math.isfinite(o[0])),
                   key=lambda i: (-options[i][0], i))
    for i in order:
        if moves(options[i]):
            return options[i]
    return None
