"""The lazy V^exp sweep against an eager shadow (README, Speed).

The agent runs with its lazy V^exp and an eager copy fed the same changes; at the first
line-13 read where their values differ it prints both and the nodes that still differ
after a full sweep of each, and exits 3. By default seed 7 of Fig. 5 for 600 s (coarse
oracle grids), where the two parted before the planner's rounding fix; any overrides
given are appended (the last wins):

    python benchmarks/lazy_vexp_shadow.py
    python benchmarks/lazy_vexp_shadow.py seed=2 train.max_training_time=3000
"""
import sys

import numpy as np

from graphrl.agents.graph import planners as P
from graphrl.agents.graph.planning import PrioritizedSweeping
from graphrl.agents.graph.queue import NODE
from graphrl.app.cli import app

orig_init = P.GraphPlanners.__init__
step = [0]

def init(self, graph, goal_ends_exploration=True):
    orig_init(self, graph, goal_ends_exploration)
    arrays = graph.arrays
    assert self.V_exp.lazy
    self.V_exp2 = PrioritizedSweeping(arrays, no_goal_out=goal_ends_exploration)

def add_node(self, node):
    for pl in (self.V, self.V_exp, self.V_exp2, self.C):
        pl.add_node()
    if self.graph.in_goal[node]:
        self.V.set_exit(node, 0.0)

def edge_changed(self, u, v, visited):
    self.V.edge_changed(u, v)
    self.V_exp.edge_changed(u, v)
    self.V_exp2.edge_changed(u, v)
    if visited:
        self.C.edge_changed(v, u)

def set_exits(self, queue):
    is_node = queue.kind == NODE
    for p in queue.take_changed():
        goal = 0.0 if self.graph.in_goal[p] else None
        best_node, best_exp = queue.best_exits(p, (is_node, queue.in_targets))
        self.V.set_exit(p, goal if goal is not None else P._cost(best_node))
        self.V_exp.set_exit(p, P._cost(best_exp))
        self.V_exp2.set_exit(p, P._cost(best_exp))

orig_replan = P.GraphPlanners.replan
def replan(self, *a, **k):
    orig_replan(self, *a, **k)
    self.V_exp2.replan()

def value_exp_at(self, nodes):
    step[0] += 1
    nodes = np.asarray(nodes, dtype=np.int64)
    a = self.V_exp.costs_at(nodes).copy()
    b = self.V_exp2.costs_at(nodes).copy()
    if not np.array_equal(a, b):
        print(f"DIFF at read {step[0]}: nodes {nodes.tolist()}\nlazy  {a.tolist()}\n"
              f"eager {b.tolist()}", file=sys.stderr)
        full_a, full_b = self.V_exp.costs().copy(), self.V_exp2.costs().copy()
        d = np.flatnonzero(full_a != full_b)
        print(f"after a full sweep of each, {len(d)} nodes differ: {d[:20].tolist()}; lazy "
              f"{full_a[d[:5]].tolist()}, eager {full_b[d[:5]].tolist()}", file=sys.stderr)
        raise SystemExit(3)
    return -a

P.GraphPlanners.__init__ = init
P.GraphPlanners.add_node = add_node
P.GraphPlanners.edge_changed = edge_changed
P.GraphPlanners.set_exits = set_exits
P.GraphPlanners.replan = replan
P.GraphPlanners.value_exp_at = value_exp_at

sys.argv = ["graphrl", "train", "experiment=fig5", "agent=graph_arm", "seed=7", "progress=false",
            "train.max_training_time=600", "oracle.resolutions=[21,31]", "task.oracle_corridor=[]",
            "hydra.run.dir=outputs/lazy_vexp_shadow", *sys.argv[1:]]
try:
    app()
except SystemExit as done:
    if done.code not in (0, None):
        raise
print("no difference at any line-13 read", file=sys.stderr)
