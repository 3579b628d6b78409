"""Addition to §4.1: path shortcut candidates.

Random steps from the best path's nodes refine the path only by chance, and late in
training they are short. From p_i = x, the straight chord to p_{i+2} (or to the nearest
goal state once p_{i+1} is a goal node) is the shortcut a smoother path would take. Points
a random fraction of the way from p_{i+1} towards that chord are scored by σ like any
candidate, so the agent visits them only when they promise a better return; where the
chord cuts into an obstacle, the shorter fractions still approach its edge.

With `new_states`, a candidate must also lie farther than δ from every node. Line 20 makes
a state within δ of a node that node, so visiting such a candidate adds nothing: it only
re-walks an edge to a known node. On the maze 95 % of the shortcut visits ended so
(`benchmarks/exploration_time.py`), as the path's neighbourhood fills with nodes. Up to
`NEW_STATE_DRAWS` fractions are drawn per candidate, and the first new states kept.

With `region="triangle"` a candidate is drawn uniformly in the triangle p_i, p_{i+1},
p_{i+2} instead of on the segment from p_{i+1} to its foot on the chord. Every point of that
triangle shortens the path geometrically (it lies inside the ellipse with foci p_i, p_{i+2}
through p_{i+1}), and most of it lies farther than δ from p_{i+1}. Where the path bends
around a puddle, p_{i+1} is within δ of the chord, so the whole segment is within δ of
p_{i+1} and no segment candidate is a new state; the triangle still has some.

With `region="segment_or_triangle_sides"` half of those fallback draws lie on the triangle's
two path sides instead. Such a point leaves the path's length as it is; what it adds is a
node between two on a bend, so that the next shortcuts move the bend by shorter steps. A
bend hugging a puddle's edge is otherwise a local minimum: every single new node inside the
triangle that shortens the path cuts into the puddle.

With `detours`, a path edge whose observed cost exceeded its planned duration also gets a
candidate beside it (`_detour`): the one move outwards, where the shortcuts only move inwards.

With `goal_chord`, where the rest of the best path from p_i is a straight leg to the goal
(at most GOAL_CHORD_SLACK longer than the straight line from p_i to the nearest goal state
in the box), the chord runs from p_i to that goal state instead of to p_{i+2}. Chords
between the path's own nodes straighten a leg only towards the line through its ends, and
its end in the goal is itself a node placed by a step: a leg whose goal node lies beside
the best end (`puddle` seed 8: the corner of the goal line and the box's wall) moves there
only by a slow relaxation, node by node. The goal state in the box is the agent's to
compute: the goal region and the box are both part of what it is given. The agent turns it
on from the start (`always`) or once the schedules end (`final`, `chord_to_goal`).
"""

from __future__ import annotations

from typing import Any

import numpy as np

from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.graph.additions.params import REGIONS, ShortcutParams
from graphrl.agents.graph.hooks import Addition
from graphrl.agents.graph.planners import GraphPlanners
from graphrl.tasks.base import Prior

# fractions drawn per candidate when a candidate must be a new state
NEW_STATE_DRAWS = 8
# goal_chord: the rest of the path counts as a straight leg when it is at most this much
# longer than the straight line to the goal (seed 8's final leg: 0.3 %; around a puddle's
# end a path is several % longer than its chord)
GOAL_CHORD_SLACK = 0.01
# Dykstra's alternating projections onto the goal and the box: the nearest goal state in
# the box, to well under δ for a half-plane or a box goal
GOAL_IN_BOX_ITERATIONS = 50




def triangle_points(a: np.ndarray, m: np.ndarray, b: np.ndarray,
                    u: np.ndarray, v: np.ndarray) -> np.ndarray:
    """Points uniform in the triangle a, m, b from uniform draws u, v (k,) in [0, 1)."""
    flip = u + v > 1.0  # reflect the draws of the square's far half into the triangle
    u, v = np.where(flip, 1.0 - u, u), np.where(flip, 1.0 - v, v)
    return a + u[:, None] * (m - a) + v[:, None] * (b - a)


def side_points(a: np.ndarray, m: np.ndarray, b: np.ndarray, t: np.ndarray) -> np.ndarray:
    """Points uniform by length on the path's own sides a -> m -> b, from draws t (k,) in [0, 1)."""
    la, lb = float(np.sqrt((m - a) @ (m - a))), float(np.sqrt((b - m) @ (b - m)))
    s = t * (la + lb)
    on_a = s < la
    fa = np.where(on_a, s / la if la > 0 else 0.0, 0.0)
    fb = np.where(on_a, 0.0, (s - la) / lb if lb > 0 else 0.0)
    return np.where(on_a[:, None], a + fa[:, None] * (m - a), m + fb[:, None] * (b - m))


def shortcut_points(a: np.ndarray, m: np.ndarray, b: np.ndarray,
                    fraction: np.ndarray) -> np.ndarray:
    """Points from m towards its projection on the segment a-b, `fraction` (k,) of the way.

    a, m, b are consecutive waypoints (d,); fraction 1 is on the chord that skips m.
    """
    ab = b - a
    denom = float(ab @ ab)
    s = 0.0 if denom == 0.0 else float(np.clip((m - a) @ ab / denom, 0.0, 1.0))
    foot = a + s * ab
    return m + fraction[:, None] * (foot - m)


class ShortcutCandidates(Addition):
    def __init__(self, prior: Prior, rng: np.random.Generator, graph: StateGraph,
                 planners: GraphPlanners, n: int, span: int, new_states: bool = False,
                 region: str = "segment", detours: bool = False,
                 spacing: float | None = None, goal_chord: bool = False) -> None:
        if region not in REGIONS:
            raise ValueError(f"shortcut region {region!r}: allowed are {', '.join(REGIONS)}")
        self.prior, self.rng, self.graph, self.planners = prior, rng, graph, planners
        self.region = region
        self.n = n          # candidates per visit of a best-path node
        self.span = span    # the chord p_i -> p_{i+k} skips up to this many nodes
        self.new_states = new_states  # only candidates farther than δ from every node
        self.detours = detours  # also a detour beside x's path edge where it cost more than r̂
        self.goal_chord = goal_chord and prior.goal_known  # chords to the goal on a final leg
        # a candidate this near a or m (or, with new_states, any node) is not a new state;
        # never less than δ, within which an arrival is that node (line 20)
        delta = prior.controller.delta
        self.spacing = delta if spacing is None else max(spacing, delta)
        self.proposed = 0   # candidates proposed so far
        # once the schedules have run their course (the steps and θexp_min at their
        # finest): from then on `final_spacing` and, with goal_chord "final", the goal chord
        self.last_episode: int | None = None
        self.final_spacing: float | None = None
        self.final_goal_chord = False

    @classmethod
    def build(cls, agent: Any, params: ShortcutParams) -> Addition:
        sc = cls(agent.prior, agent.rng, agent.graph, agent.planners, params.candidates,
                 params.span, params.new_states, params.region, params.detours,
                 params.spacing, params.goal_chord == "always")
        sc.last_episode = agent.p.schedule.last_episode
        sc.final_spacing = params.final_spacing
        sc.final_goal_chord = params.goal_chord == "final"
        return sc

    def start_episode(self, episode: int) -> None:
        if self.last_episode is None or episode < self.last_episode:
            return
        if self.final_spacing is not None:
            self.refine(self.final_spacing)
        if self.final_goal_chord:
            self.chord_to_goal()

    def path_candidates(self, x: int) -> np.ndarray:
        return self.candidates(x)

    def chord_to_goal(self) -> None:
        """From now on chords on a straight final leg run to the goal state in the box."""
        self.goal_chord = self.prior.goal_known

    def refine(self, spacing: float) -> None:
        """From now on a candidate need only lie `spacing` (never less than δ) from the
        path's nodes (and, with new_states, from every node)."""
        self.spacing = max(spacing, self.prior.controller.delta)

    def candidates(self, x: int) -> np.ndarray:
        """Candidates between x's successor on the best path and the chord that skips it.

        A shortcut lies next to the node it would replace, so its variance is low by
        construction: the caller exempts these from the var_σ test of line 8.
        """
        none = np.zeros((0, self.prior.dim))
        path = self.planners.best_path()
        i = self.planners.best_path_place(x)
        if i is None:
            return none
        pos = self.graph.positions
        a, m = pos[path[i]], pos[path[i + 1]]
        b = self._chord_end(path, i)
        if b is None:
            return none
        draws = self.n * (NEW_STATE_DRAWS if self.new_states else 1)
        if self.region == "triangle":
            pts = self._kept(a, m, self._triangle(a, m, b, draws))
        else:
            pts = self._kept(a, m, shortcut_points(a, m, b, self.rng.uniform(size=draws)))
            if self.region == "segment_or_triangle" and not len(pts):
                pts = self._kept(a, m, self._triangle(a, m, b, draws))
            elif self.region == "segment_or_triangle_sides" and not len(pts):
                pts = self._kept(a, m, self._triangle_or_sides(a, m, b, draws))
        pts = pts[: self.n]
        if self.detours:
            pts = np.vstack([pts, self._detour(x, int(path[i + 1]), a, m, draws)])
        self.proposed += len(pts)
        return pts

    def _chord_end(self, path: np.ndarray, i: int) -> np.ndarray | None:
        """Where the chord from p_i ends: the goal state (goal_chord, on a straight final
        leg), else p_{i+k}, else past the path's last node the nearest goal state."""
        pos = self.graph.positions
        if self.goal_chord:
            end = self._goal_chord_end(pos[path[i:]])
            if end is not None:
                return end
        if i + 2 < len(path):
            # span 2 draws nothing, so its candidates are the same as before the switch
            k = 2 if self.span == 2 else int(self.rng.integers(2, self.span + 1))
            return pos[path[min(i + k, len(path) - 1)]]
        if self.prior.goal_known:
            return self.prior.goal.nearest_point(pos[path[i]])
        return None

    def _goal_chord_end(self, rest: np.ndarray) -> np.ndarray | None:
        """The nearest goal state in the box to rest[0], if the path `rest` (from p_i to its
        end) is a straight leg to it; else None."""
        a = rest[0]
        g = self._goal_in_box(a)
        chord = float(self.prior.distance(a, g))
        length = float(np.sum(self.prior.distance(rest[:-1], rest[1:])))
        return g if chord > 0.0 and length <= (1.0 + GOAL_CHORD_SLACK) * chord else None

    def _goal_in_box(self, a: np.ndarray) -> np.ndarray:
        goal, lo, hi = self.prior.goal, self.prior.lo, self.prior.hi
        x = goal.nearest_point(a)
        if bool(self.prior.in_box(x)):
            return x
        # Dykstra: alternate the box's and the goal's projections with their corrections
        x, p, q = np.asarray(a, dtype=float), 0.0, 0.0
        for _ in range(GOAL_IN_BOX_ITERATIONS):
            y = np.clip(x + p, lo, hi)
            p = x + p - y
            x = goal.nearest_point(y + q)
            q = y + q - x
        return np.clip(x, lo, hi)

    def _detour(self, x: int, y: int, a: np.ndarray, m: np.ndarray, k: int) -> np.ndarray:
        """A state beside the path edge x -> y where its observed reward fell short of r̂.

        The shortcuts only ever move the path inwards, to shorter polylines; where an edge
        cuts into a puddle the better path lies outwards, a detour that otherwise only a
        random step could find. The observed reward is all this reads: an edge whose cost
        exceeds its planned duration by more than the reward's integration accuracy (0.1 %)
        crossed something costly. The point lies a random way along the edge, offset
        perpendicular to it by up to half its length, to either side (which side is cheaper
        the agent cannot know; σ judges). A 1-D state space has no side to go round by.
        """
        none = np.zeros((0, self.prior.dim))
        e = self.graph.edge_id(x, y)
        if self.prior.dim < 2 or e is None:
            return none
        planned = float(self.prior.controller.planned_duration(a[None], m[None])[0])
        if -self.graph.reward[e] <= planned * (1.0 + 1e-3):
            return none
        along = m - a
        length = float(np.sqrt(along @ along))
        normal = self.rng.normal(size=(k, self.prior.dim))
        normal -= np.outer(normal @ along / (length * length), along)
        normal /= np.sqrt(np.sum(normal * normal, axis=1))[:, None]
        u = self.rng.uniform(size=(2, k))
        pts = a + u[0][:, None] * along + (0.5 * length * u[1])[:, None] * normal
        return self._kept(a, m, pts)[:1]

    def _triangle(self, a: np.ndarray, m: np.ndarray, b: np.ndarray, k: int) -> np.ndarray:
        uv = self.rng.uniform(size=(2, k))
        return triangle_points(a, m, b, uv[0], uv[1])

    def _triangle_or_sides(self, a: np.ndarray, m: np.ndarray, b: np.ndarray,
                           k: int) -> np.ndarray:
        """Half the draws in the triangle, half on its two path sides (a fair coin each)."""
        uvc = self.rng.uniform(size=(3, k))
        inside = triangle_points(a, m, b, uvc[0], uvc[1])
        sides = side_points(a, m, b, uvc[0])
        return np.where((uvc[2] < 0.5)[:, None], inside, sides)

    def _kept(self, a: np.ndarray, m: np.ndarray, pts: np.ndarray) -> np.ndarray:
        """The points that are states the path (with new_states: the graph) lacks."""
        spacing = self.spacing
        # within δ of a or of m a point is a state the path already has
        keep = (self.prior.in_box(pts) & (self.prior.distance(pts, a) > spacing)
                & (self.prior.distance(pts, m) > spacing))
        if self.new_states:
            # ... and within δ of any node, a state the graph already has (line 20)
            nearest, _ = self.graph.k_nearest(pts, 1)
            keep &= nearest[:, 0] > spacing
        return pts[keep]
