"""How much the blocked cones rule out late in a graph-agent run, and how much of it only
the contact cones do (issue 11, `agent.contact_cones`).

Re-runs a finished run from its stored config (same seed: the same run, bit for bit) and,
from training time T0 on, counts the candidates, Q items and untried edges the cones are
asked about, those they rule out, and those that the moves blocked at once alone would
have left open. Analysis only: it reads the agent's own records, nothing of the world.

    python benchmarks/cone_counts.py RUN_DIR T0
    python benchmarks/cone_counts.py outputs/experiments/fig5/graph_arm_s1 3000
"""
import sys
import tempfile
from pathlib import Path

from graphrl.agents.graph.additions.blocked import BlockedCones
from graphrl.agents.graph.agent import GraphAgent
from graphrl.app.main import load_run, run_train


def main(run_dir: str, t0: float) -> None:
    cfg, _ = load_run(Path(run_dir))
    cfg.progress = False
    counts = dict(asked=0, ruled_out=0, by_contact_cones_only=0)
    agents: list[GraphAgent] = []
    in_cone, init = BlockedCones.in_cone, GraphAgent.__init__

    def counted(self, origin, targets):
        out = in_cone(self, origin, targets)
        if agents and agents[0].training_time >= t0 and len(targets):
            counts["asked"] += len(targets)
            counts["ruled_out"] += int(out.sum())
            dead = self.blocked_reach == 0  # the moves blocked at once, alone
            full = self.blocked_from, self.blocked_dir, self.blocked_reach
            self.blocked_from, self.blocked_dir, self.blocked_reach = (a[dead] for a in full)
            self._tree = None
            by_dead = in_cone(self, origin, targets)
            self.blocked_from, self.blocked_dir, self.blocked_reach = full
            self._tree = None
            counts["by_contact_cones_only"] += int((out & ~by_dead).sum())
        return out

    def remembered(self, *args, **kwargs):
        init(self, *args, **kwargs)
        agents.append(self)

    BlockedCones.in_cone, GraphAgent.__init__ = counted, remembered
    with tempfile.TemporaryDirectory() as tmp:
        run_train(cfg, Path(tmp) / "run")
    cones = agents[0].cones
    print(counts, f"records {len(cones.blocked_reach)} "
          f"(stopped part way: {int((cones.blocked_reach > 0).sum())})")


if __name__ == "__main__":
    main(sys.argv[1], float(sys.argv[2]))
