"""Additions to how the graph is linked and planned around the goal (§4.4, §4.6).

* LinkCameFrom (§4.6 links "all nodes in a certain neighborhood"): a new node also links
  to and from the node it was reached from, however far. A controller that drove x -> x'
  can be asked to drive back; without that edge a node reached by a long step can have no
  way back into the graph.
* GoalEndsExploration: an episode ends at a goal node, so V^exp has no edge out of one and
  no exploration edge starts at one (without it a run can stall exploring through the goal).
"""

from __future__ import annotations

from graphrl.agents.graph.hooks import Addition


class LinkCameFrom(Addition):
    def neighbours(self, near: set[int], came_from: int) -> set[int]:
        near.add(came_from)
        return near


class GoalEndsExploration(Addition):
    ends_at_goal = True
