"""Each addition's name (its key under `agent.additions`) and its component class."""

from __future__ import annotations

from graphrl.agents.graph.additions.blocked import BlockedCones, DeadEndVariance
from graphrl.agents.graph.additions.bounds import (
    BoundEdgeRewards,
    BoundExplorationEdges,
    BoundGPMean,
)
from graphrl.agents.graph.additions.goal_bias import GoalBias
from graphrl.agents.graph.additions.goal_nodes import GoalVariance
from graphrl.agents.graph.additions.graph_links import GoalEndsExploration, LinkCameFrom
from graphrl.agents.graph.additions.params import AdditionsParams
from graphrl.agents.graph.additions.path_refinement import PathRefinement
from graphrl.agents.graph.additions.shortcuts import ShortcutCandidates
from graphrl.agents.graph.hooks import Addition, Additions

ADDITIONS: dict[str, type[Addition]] = {
    "goal_bias": GoalBias,
    "shortcuts": ShortcutCandidates,
    "goal_variance": GoalVariance,
    "blocked_variance": DeadEndVariance,
    "blocked_cones": BlockedCones,
    "goal_ends_exploration": GoalEndsExploration,
    "link_came_from": LinkCameFrom,
    "bound_gp_mean": BoundGPMean,
    "bound_exploration_edges": BoundExplorationEdges,
    "bound_edge_rewards": BoundEdgeRewards,
    "path_refinement": PathRefinement,
}


def additions(params: AdditionsParams) -> Additions:
    """The composed additions, in hook order (unbound: `Additions.bind` builds them)."""
    return Additions([(name, ADDITIONS[name], getattr(params, name))
                      for name in params.composed()])
