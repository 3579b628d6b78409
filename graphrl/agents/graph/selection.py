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
    options: list[tuple[float, Action]] = []
    v_exp = planners.value_exp()
    for j, e in g.succ[x].items():
        options.append((g.reward[e] + v_exp[j], Action(g.positions[j], node=j)))
    for i in q.by_parent.get(x, ()):
        if q.active[i] and q.in_targets[i]:
            if q.kind[i] == NODE:
                options.append((q.exit_value[i], Action(q.pos[i].copy(), item=i)))
            else:
                j = g.dst[int(q.edge[i])]
                options.append((q.exit_value[i], Action(g.positions[j], node=j, item=i)))
    delta = prior.controller.delta

    def moves(o: tuple[float, Action]) -> bool:
        # a target within δ of the actual state is "reached" without moving: a
        # zero-time transition that would let the agent cycle without the clock running
        return np.isfinite(o[0]) and float(prior.distance(o[1].target, state)) > delta

    finite = [o for o in options if moves(o)]
    if not finite:
        # no exploration target is reachable: follow the task policy instead
        v = planners.value(slice(None))
        finite = [o for o in ((g.reward[e] + v[j], Action(g.positions[j], node=j))
                              for j, e in g.succ[x].items()) if moves(o)]
    if not finite:
        # nothing known leads anywhere: step to a random neighbour state
        cand = sample_new_node(x)
        target = cand[0] if len(cand) else prior.start
        return Action(np.asarray(target, dtype=float))
    if rng.uniform() < epsilon:
        return finite[int(rng.integers(len(finite)))][1]
    best = int(np.argmax([o[0] for o in finite]))
    return finite[best][1]
