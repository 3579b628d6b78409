"""Check the planners' invariants after every replan of a real run (README, Speed).

After `PrioritizedSweeping.replan` every node must be consistent: g(u) equals its one-step
lookahead min(exit(u), min c + g(v)), cost and hop count. This runs `graphrl train` with
that check after each replan of every eager planner (a lazy one is checked when read
whole) and prints the first mismatch of each kind and their counts. The arguments are
`graphrl train` overrides:

    python benchmarks/planner_invariants.py task=puddle
    python benchmarks/planner_invariants.py experiment=fig5 agent=graph_arm seed=7 \\
        train.max_training_time=600 'oracle.resolutions=[21,31]' 'task.oracle_corridor=[]'
"""
import atexit
import sys

from numba import njit

from graphrl.agents.graph import sweep_kernels as k
from graphrl.agents.graph.planning import PrioritizedSweeping
from graphrl.app.cli import app


@njit
def first_mismatch(n, fs, hs, node_int, s_int, s_cost, s_start, mask, want):
    """(node, 2) at the first cost mismatch, else (node, 1) at the last hops-only one."""
    node, kind = -1, 0
    for u in range(n):
        _, c, h = k.lookahead(u, fs, hs, node_int, s_int, s_cost, s_start, mask, want)
        if c != fs[k.F_G, u]:
            return u, 2
        if h != hs[k.H_G, u]:
            node, kind = u, 1
    return node, kind


counts = {"replans": 0, "hops only": 0, "cost": 0}
plain_replan = PrioritizedSweeping.replan


def checked_replan(self: PrioritizedSweeping) -> int:
    pops = plain_replan(self)
    if self.lazy:
        return pops
    counts["replans"] += 1
    u, kind = first_mismatch(self._n, self._fs, self._hs, self.graph.node_int,
                             *self._succ(), self.mask, self.want)
    if kind:
        name = "cost" if kind == 2 else "hops only"
        if not counts[name]:
            look = k.lookahead(u, self._fs, self._hs, self.graph.node_int, *self._succ(),
                               self.mask, self.want)
            print(f"first {name} mismatch at replan {counts['replans']}, node {u} "
                  f"(reverse={self.reverse}, mask={self.mask}): g = {self._fs[k.F_G, u]}, "
                  f"{self._hs[k.H_G, u]} hops; lookahead {look[1]}, {look[2]} hops",
                  file=sys.stderr)
        counts[name] += 1
    return pops


PrioritizedSweeping.replan = checked_replan
atexit.register(lambda: print(f"planner invariants: {counts}", file=sys.stderr))
sys.argv = ["graphrl", "train", "progress=false", *sys.argv[1:]]
app()
