"""The additions' parameters: each addition is one optional field of `AdditionsParams`,
None when it is not composed (as in `agent=graph_paper`). Values and reasons live in
`graphrl/conf/agent/additions/*.yaml`; what each measured is in docs/additions.md."""

from __future__ import annotations

from dataclasses import dataclass, fields

from graphrl.params import fail, in_range, one_of, positive

# shortcuts.region: where a candidate is drawn (see shortcuts.py)
REGIONS = ("segment", "triangle", "segment_or_triangle", "segment_or_triangle_sides")
# shortcuts.goal_chord: never, from the first episode, or once the schedules end
GOAL_CHORDS = ("never", "always", "final")


@dataclass(frozen=True)
class Switch:
    """An addition with no keys of its own: composed or not."""


@dataclass(frozen=True)
class ShortcutParams:
    candidates: int            # extra candidates per visit of a best-path node, on its chord
    span: int                  # the chord skips up to this many nodes (2: the next one)
    new_states: bool           # each farther than δ from every node (a new state)
    region: str                # drawn on the segment to the chord, or in the triangle
    detours: bool              # and one beside a path edge that cost more than r̂
    spacing: float | None      # each farther than this from the path's nodes (None: δ)
    final_spacing: float | None  # ... and this once the schedules end (None: as spacing)
    goal_chord: str            # on a straight final leg, chords to the goal state

    def __post_init__(self) -> None:
        if self.candidates < 1:
            fail("candidates", self.candidates, ">= 1 (remove the addition to switch it off)")
        if self.span < 2:
            fail("span", self.span, ">= 2")
        for key in ("spacing", "final_spacing"):
            if getattr(self, key) is not None:
                positive(self, key)
        one_of(self, "region", REGIONS)
        one_of(self, "goal_chord", GOAL_CHORDS)


@dataclass(frozen=True)
class BlockedConeParams:
    radius: float                # a move blocked at once also blocks it from nodes this near
    angle: float                 # ... and every direction within this angle (degrees)
    contact_angle: float | None  # a move stopped part way blocks this cone past the stop

    def __post_init__(self) -> None:
        positive(self, "radius", allow_zero=True)
        in_range(self, "angle", 0.0, 90.0, hi_open=True)
        if self.contact_angle is not None:
            in_range(self, "contact_angle", 0.0, 90.0, hi_open=True)


@dataclass(frozen=True)
class PathRefinementParams:
    factor: float  # θexp_min times this at the best path's nodes

    def __post_init__(self) -> None:
        in_range(self, "factor", 0.0, 1.0, lo_open=True, hi_open=True)


@dataclass(frozen=True)
class AdditionsParams:
    """The additions beyond Algorithm 1, in the order their hooks apply."""

    goal_bias: Switch | None = None              # §4.1: also the nearest goal state
    shortcuts: ShortcutParams | None = None      # §4.1: candidates on a best-path chord
    goal_variance: Switch | None = None          # §4.2: var_σ in the goal from goal nodes
    blocked_variance: Switch | None = None       # §4.2: low var_σ where a move was blocked
    blocked_cones: BlockedConeParams | None = None  # §4.1/§4.3: no blocked move repeated
    goal_ends_exploration: Switch | None = None  # §4.4/§4.6: nothing explores out of the goal
    link_came_from: Switch | None = None         # §4.6: a new node links to where it came from
    bound_gp_mean: Switch | None = None          # §4.2: GP mean capped at V̂, 0 in the goal
    bound_exploration_edges: Switch | None = None  # §4.6: an edge must beat the best return
    bound_edge_rewards: Switch | None = None     # §4.6: observed reward capped at r̂
    path_refinement: PathRefinementParams | None = None  # §4.2: lower θexp_min on the path

    def composed(self) -> list[str]:
        """The names of the additions composed, in hook order."""
        return [f.name for f in fields(self) if getattr(self, f.name) is not None]
