"""§4.5 line 13: select the next edge ε-greedily from V^exp.

The options at node x are its real out-edges, valued r(e) + V^exp(x'), and the exploration
edges of the θσ targets rooted at x, valued by their exit reward (§4.3).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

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


def select_action(x: int, state: np.ndarray, prior: Prior, graph: StateGraph,
                  queue: ExplorationQueue, planners: GraphPlanners, epsilon: float,
                  rng: np.random.Generator,
                  sample_new_node: Callable[[int], np.ndarray]) -> Action:
    """ε-greedy on V^exp over real out-edges and the exploration targets rooted at x."""
    g, q = graph, queue
    pos = g.positions
    # the options in arrays, in the order they are enumerated (out-edges in insertion
    # order, then x's items in Q): value, target, node (-1: none), item (-1: none)
    succ = g.succ[x]
    nodes = np.fromiter(succ.keys(), dtype=np.int64, count=len(succ))
    rewards = np.fromiter((g.reward[e] for e in succ.values()), dtype=float, count=len(succ))
    v_exp = planners.value_exp()
    items = np.asarray(q.by_parent.get(x, ()), dtype=np.int64)
    if len(items):
        items = items[q.active[items] & q.in_targets[items]]
    is_node = q.kind[items] == NODE
    item_dst = np.full(len(items), -1, dtype=np.int64)
    if not is_node.all():
        item_dst[~is_node] = [g.dst[e] for e in q.edge[items[~is_node]].tolist()]
    values = np.concatenate([rewards + v_exp[nodes], q.exit_value[items]])
    targets = np.concatenate([pos[nodes], np.where(is_node[:, None], q.pos[items],
                                                    pos[np.maximum(item_dst, 0)])])
    dest = np.concatenate([nodes, item_dst])
    item_of = np.concatenate([np.full(len(nodes), -1, dtype=np.int64), items])
    delta = prior.controller.delta

    def moving(values: np.ndarray, targets: np.ndarray) -> np.ndarray:
        # a target within δ of the actual state is "reached" without moving: a
        # zero-time transition that would let the agent cycle without the clock running
        return np.isfinite(values) & (prior.distance(targets, state) > delta)

    ok = moving(values, targets)
    best = _best_moving(values, ok)
    if best is None:
        # no exploration target is reachable: follow the task policy instead
        v = planners.value(slice(None))
        values = rewards + v[nodes]
        targets, dest = pos[nodes], nodes
        item_of = np.full(len(nodes), -1, dtype=np.int64)
        ok = moving(values, targets)
        best = _best_moving(values, ok)
    if best is None:
        # nothing known leads anywhere: step to a random neighbour state
        cand = sample_new_node(x)
        target = cand[0] if len(cand) else prior.start
        return Action(np.asarray(target, dtype=float))
    if rng.uniform() < epsilon:
        finite = np.flatnonzero(ok)
        best = int(finite[int(rng.integers(len(finite)))])
    node, item = int(dest[best]), int(item_of[best])
    return Action(targets[best], node=node if node >= 0 else None,
                  item=item if item >= 0 else None)


def _best_moving(values: np.ndarray, ok: np.ndarray) -> int | None:
    """The first option of largest value among those that move (None if none does)."""
    idx = np.flatnonzero(ok)
    if not len(idx):
        return None
    # argmax returns the first of equal maxima: the earliest option, as before
    return int(idx[np.argmax(values[idx])])
