"""The graph agent's parameters; their values and the reasons for them are in
`graphrl/conf/agent/graph*.yaml` (this is also the Hydra schema of those files).

At the top, Algorithm 1's own; under `additions`, each addition beyond the paper that is
composed (`agent=graph_paper` composes none)."""

from __future__ import annotations

from dataclasses import dataclass, field

from graphrl.agents.graph.additions.params import AdditionsParams
from graphrl.agents.graph.schedule import ExplorationSchedules
from graphrl.params import at_least, in_range, positive


@dataclass(frozen=True)
class GraphAgentParams:
    name: str                 # the curve's label (the preset's name), not read by the agent
    beta: float               # GP kernel bandwidth β (state units), §4.2
    gp_neighbours: int        # training points of the local GP (kd-tree neighbours)
    gp_noise: float           # GP observation noise: keeps the Gram matrix invertible
    epsilon: float            # ε of the ε-greedy exploration policy (Algorithm 1, line 13)
    neighbour_radius: float   # nodes within this radius get edges to/from a new node (§4.6)
    schedule: ExplorationSchedules  # N_t, t_min, t_max (§4.1), θexp_min (§4.2), θσ (§4.3)
    additions: AdditionsParams = field(default_factory=AdditionsParams)
    kind: str = "graph"

    def __post_init__(self) -> None:
        positive(self, "beta", "gp_noise", "neighbour_radius")
        at_least(self, "gp_neighbours", 1)
        in_range(self, "epsilon", 0.0, 1.0)
