"""The graph agent's parameters; their values and the reasons for them are in
`graphrl/conf/agent/graph*.yaml` (this is also the Hydra schema of those files)."""

from __future__ import annotations

from dataclasses import dataclass

from graphrl.agents.graph.additions.goal_bias import REPEATS
from graphrl.agents.graph.additions.shortcuts import GOAL_CHORDS, REGIONS
from graphrl.agents.graph.schedule import ExplorationSchedules
from graphrl.params import at_least, fail, in_range, one_of, positive


@dataclass(frozen=True)
class GraphAgentParams:
    name: str                 # the curve's label (the preset's name), not read by the agent
    beta: float               # GP kernel bandwidth β (state units)
    gp_neighbours: int        # training points of the local GP (kd-tree neighbours)
    gp_noise: float           # GP observation noise: keeps the Gram matrix invertible
    epsilon: float            # ε of the ε-greedy exploration policy (Algorithm 1, line 13)
    neighbour_radius: float   # nodes within this radius get edges to/from a new node (§4.6)
    goal_bias: bool           # addition: propose the nearest goal state when within reach
    goal_bias_repeat: str     # ... from a node at every step, once, or until a try missed
    rescore_targets: bool     # addition: re-score the current θσ targets with the current V
    dead_end_radius: float    # addition: a move blocked at once also blocks it from nodes this near
    dead_end_angle: float     # ... and every direction within this angle (degrees)
    shortcut_candidates: int  # addition: extra candidates per best-path node, on its chord
    shortcut_span: int        # ... the chord skips up to this many nodes (2: the next one)
    shortcut_new_states: bool  # ... and each is farther than δ from every node (a new state)
    shortcut_region: str      # ... drawn on the segment to the chord, or in the triangle
    shortcut_detours: bool    # ... and a detour beside a path edge that cost more than r̂
    shortcut_spacing: float | None  # ... each farther than this from the path's nodes (None: δ)
    shortcut_final_spacing: float | None  # ... and this once the schedules end (None: as above)
    shortcut_goal_chord: str  # ... on a straight final leg, chords to the goal state in the box
    blocked_cones: bool       # addition: prune moves into the cone of a move blocked at once
    blocked_variance: bool    # addition: var_σ is low near the targets of moves blocked at once
    blocked_short: bool       # addition: a move stopped short of its target counts as blocked
    contact_cones: bool       # addition: ... or blocks the cone past where it stopped (needs cones)
    contact_cone_angle: float  # ... that cone's half-angle (degrees)
    goal_variance: bool       # addition: var_σ of a candidate in the goal from goal nodes only
    goal_ends_exploration: bool  # addition: no V^exp edge, no exploration edge out of goal nodes
    link_came_from: bool      # addition: a new node always links to the node it came from
    bound_gp_mean: bool       # addition: GP mean capped at V̂, and 0 inside the goal
    bound_exploration_edges: bool  # addition: an exploration edge must beat the best return
    eligible_sigma_max: bool  # addition: σ_max of θσ over the items that may be targets only
    bound_edge_rewards: bool  # addition: an observed edge reward is capped at r̂ of its ends
    path_refinement: float    # addition: θexp_min times this at the best path's nodes (1: off)
    new_states_only: bool     # addition: line 8 also rejects candidates within δ of a node
    heuristic_weight: float   # addition: the scores see w·V̂, w > 0 (1: the paper's V̂)
    schedule: ExplorationSchedules
    kind: str = "graph"

    def __post_init__(self) -> None:
        positive(self, "beta", "gp_noise", "neighbour_radius")
        at_least(self, "gp_neighbours", 1)
        in_range(self, "epsilon", 0.0, 1.0)
        positive(self, "dead_end_radius", allow_zero=True)
        for key in ("shortcut_spacing", "shortcut_final_spacing"):
            if getattr(self, key) is not None:
                positive(self, key)
        in_range(self, "dead_end_angle", 0.0, 90.0, hi_open=True)
        in_range(self, "contact_cone_angle", 0.0, 90.0, hi_open=True)
        at_least(self, "shortcut_candidates", 0)
        at_least(self, "shortcut_span", 2)
        in_range(self, "path_refinement", 0.0, 1.0, lo_open=True)
        one_of(self, "shortcut_region", REGIONS)
        one_of(self, "shortcut_goal_chord", GOAL_CHORDS)
        one_of(self, "goal_bias_repeat", REPEATS)
        positive(self, "heuristic_weight")
        if self.contact_cones and not self.blocked_cones:
            fail("contact_cones", True, "false while blocked_cones=false "
                 "(the contact cones are cones of that rule)")
