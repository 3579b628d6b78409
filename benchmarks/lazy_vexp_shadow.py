"""The lazy V^exp sweep against an eager shadow (README, Speed).

The agent runs with its lazy V^exp and an eager copy fed the same changes. At every
line-13 read it checks two things, and at the first failure prints what differs and exits 3:

* the choice `best_exp_option` made from a sweep stopped as soon as the choice was decided
  is the choice the eager copy's settled values give (ties to the first option);
* every value the lazy planner reads (`value_exp_at`) is the eager copy's, bit for bit.

By default seed 7 of Fig. 5 for 600 s (coarse oracle grids), where the two parted before
the planner's rounding fix; any overrides given are appended (the last wins), and with a
`task=` among them they replace those defaults:

    python benchmarks/lazy_vexp_shadow.py
    python benchmarks/lazy_vexp_shadow.py seed=2 train.max_training_time=3000
    python benchmarks/lazy_vexp_shadow.py task=puddle        # a task given: its defaults

Observation only: the run makes the same choices as without the shadow.
"""
import sys

import numpy as np

from graphrl.agents.graph import planners as P
from graphrl.agents.graph.planning import PrioritizedSweeping
from graphrl.app.cli import app

orig_init = P.GraphPlanners.__init__
reads = {"choices": 0, "values": 0}


def init(self, graph, goal_ends_exploration=True, *args, **kwargs):
    orig_init(self, graph, goal_ends_exploration, *args, **kwargs)
    assert self.V_exp.lazy
    self.V_exp2 = PrioritizedSweeping(graph.arrays, no_goal_out=goal_ends_exploration)


def add_node(self, node):
    orig_add_node(self, node)
    self.V_exp2.add_node()


def edge_changed(self, u, v, visited):
    orig_edge_changed(self, u, v, visited)
    self.V_exp2.edge_changed(u, v)


def edges_changed(self, us, vs, visited):
    orig_edges_changed(self, us, vs, visited)
    self.V_exp2.edges_changed(us)


def set_exits(self, queue):
    # the parents whose exits move, read before the planners drain them
    parents = sorted(queue.changed)
    orig_set_exits(self, queue)
    for p in parents:
        self.V_exp2.set_exit(p, self.V_exp.exit_cost(p))


def replan(self, *a, **k):
    orig_replan(self, *a, **k)
    self.V_exp2.replan()


def fail(what: str) -> None:
    print(what, file=sys.stderr)
    raise SystemExit(3)


def best_exp_option(self, ends, ends_cost, item_value, moving):
    reads["choices"] += 1
    got = orig_best(self, ends, ends_cost, item_value, moving)
    values = np.concatenate([-np.asarray(ends_cost) + -self.V_exp2.costs()[ends],
                             np.asarray(item_value, dtype=float)])
    ok = np.flatnonzero(np.asarray(moving) & np.isfinite(values))
    want = None if not len(ok) else int(ok[np.argmax(values[ok])])
    if got != want:
        fail(f"DIFF at choice {reads['choices']}: early-decided {got}, settled {want}; "
             f"values {values.tolist()}, moving {np.asarray(moving).tolist()}")
    return got


def value_exp_at(self, nodes):
    reads["values"] += 1
    nodes = np.asarray(nodes, dtype=np.int64)
    a = self.V_exp.costs_at(nodes).copy()
    b = self.V_exp2.costs_at(nodes).copy()
    if not np.array_equal(a, b):
        full_a, full_b = self.V_exp.costs().copy(), self.V_exp2.costs().copy()
        d = np.flatnonzero(full_a != full_b)
        fail(f"DIFF at read {reads['values']}: nodes {nodes.tolist()}\nlazy  {a.tolist()}\n"
             f"eager {b.tolist()}\nafter a full sweep of each, {len(d)} nodes differ: "
             f"{d[:20].tolist()}")
    return -a


orig_add_node, orig_edge_changed = P.GraphPlanners.add_node, P.GraphPlanners.edge_changed
orig_edges_changed, orig_set_exits = P.GraphPlanners.edges_changed, P.GraphPlanners.set_exits
orig_replan, orig_best = P.GraphPlanners.replan, P.GraphPlanners.best_exp_option
P.GraphPlanners.__init__ = init
P.GraphPlanners.add_node = add_node
P.GraphPlanners.edge_changed = edge_changed
P.GraphPlanners.edges_changed = edges_changed
P.GraphPlanners.set_exits = set_exits
P.GraphPlanners.replan = replan
P.GraphPlanners.best_exp_option = best_exp_option
P.GraphPlanners.value_exp_at = value_exp_at

ARM = ["experiment=fig5", "agent=graph_arm", "seed=7", "train.max_training_time=600",
       "oracle.resolutions=[21,31]", "task.oracle_corridor=[]"]
own_task = any(a.startswith("task=") for a in sys.argv[1:])  # then only the overrides given
sys.argv = ["graphrl", "train", *([] if own_task else ARM), "progress=false",
            "hydra.run.dir=outputs/lazy_vexp_shadow", *sys.argv[1:]]
try:
    app()
except SystemExit as done:
    if done.code not in (0, None):
        raise
print(f"no difference: {reads['choices']} line-13 choices and {reads['values']} value reads "
      "equal the eager shadow's", file=sys.stderr)
