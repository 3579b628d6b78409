"""OMPL's RRT* and BIT* on a task's hidden world: a known-map planner, NOT a learner.

The planner is given what the oracle is given (the hidden world: its cost rate, its
obstacles, `Task.blocked`; the box, the start and the goal test) and optimises the task's
own return. The cost of a straight motion a -> b is ∫ c(x) dt at full speed v_max, and it
is valid when the world lets it through: both come from the hidden world's own `hold`
(its sub-steps of 0.001, its trapezoid rule, its stop at the first colliding
configuration), as the oracle's refined path is executed. So a path's cost is minus the
return of its replay (up to the controller's interval splitting), and a path the planner
accepts is one the world lets through. The motion cost heuristic (BIT*) is |b - a| / v_max,
admissible because c >= 1. A state is valid when `Task.blocked` is false there.

Seeding: `ompl.util.RNG.setSeed` seeds the generator of every OMPL random generator made
after it (the planner's samplers), and the goal sampler draws from a numpy generator of
the run's seed. A planner's sample sequence is therefore fixed by the seed; what is not
fixed is how many of those samples fit into a wall-time budget (machine, load), so the
path returned after 1 s differs from run to run as the iteration count does.
"""

from __future__ import annotations

import gc
import math
import time
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from graphrl.oracle import REPLAY_ATOL
from graphrl.planners_known_map import OMPLPlannerParams
from graphrl.tasks.registry import Task

# goal states drawn once per run (for RRT*'s goal bias and BIT*'s goal samples)
GOAL_SAMPLES = 64
# motions remembered (cost, validity) before the memo starts afresh
MEMO_SIZE = 200_000
# OMPL's goal test is distanceGoal < threshold: 0 inside the goal region, and never below
# this outside it
GOAL_THRESHOLD = 1e-10


@dataclass
class PlannedPath:
    """The best path after `planning_time` seconds (cumulative wall time of `solve`)."""

    planning_time: float
    planning_cpu_time: float     # the process's CPU seconds over the same solves
    waypoints: np.ndarray        # (n, d); empty when no path to the goal was found yet
    planner_cost: float          # the planner's own estimate of -return (inf: no path)
    n_vertices: int
    n_edges: int


def _ompl():
    from ompl import base as ob
    from ompl import geometric as og
    from ompl import util as ou
    return ob, og, ou


def _goal_pool(task: Task, rng: np.random.Generator, n: int = GOAL_SAMPLES) -> np.ndarray:
    """States inside the goal region (and free): the nearest goal state, δ inside the
    region, to uniform samples of the box."""
    p = task.prior
    out = np.zeros((0, p.dim))
    for _ in range(50):
        x = rng.uniform(p.lo, p.hi, size=(4 * n, p.dim))
        g = np.clip(p.goal.nearest_point(x, margin=p.controller.delta), p.lo, p.hi)
        ok = np.asarray(p.in_goal(g), dtype=bool)
        if task.blocked is not None:
            ok &= ~np.asarray(task.blocked(g), dtype=bool)
        out = np.vstack([out, g[ok]])
        if len(out) >= n:
            return out[:n]
    if not len(out):
        raise ValueError("no free state in the goal region was found")
    return out


class OMPLPlanner:
    """One planning problem; `plan(times)` returns the best path after each budget."""

    def __init__(self, task: Task, params: OMPLPlannerParams, seed: int) -> None:
        ob, og, ou = _ompl()
        ou.setLogLevel(ou.LOG_NONE)  # setSeed complains when seeds were generated before
        ou.RNG.setSeed(int(seed) + 1)  # OMPL refuses 0
        ou.setLogLevel(ou.LOG_ERROR)
        self.task, self.params = task, params
        p = task.prior
        d = p.dim
        self.dim = d
        space = ob.RealVectorStateSpace(d)
        bounds = ob.RealVectorBounds(d)
        for k in range(d):
            bounds.setLow(k, float(p.lo[k]))
            bounds.setHigh(k, float(p.hi[k]))
        space.setBounds(bounds)
        si = ob.SpaceInformation(space)
        # the planner's model of a motion is the hidden world itself (no noise: `hold`
        # integrates the commanded velocity)
        self.world = task.make_world(np.random.default_rng(int(seed)))
        self._memo: dict[tuple[bytes, bytes], tuple[float, bool]] = {}
        blocked = task.blocked
        if blocked is None:
            si.setStateValidityChecker(lambda s: True)
        else:
            si.setStateValidityChecker(lambda s: not bool(blocked(self._vec(s))))
            self._validator = _MotionValidator(ob, si, self)  # kept alive with the planner
            si.setMotionValidator(self._validator)
        si.setup()
        self.si, self.space = si, space
        self.objective = _Objective(ob, si, self)
        rng = np.random.default_rng(int(seed))
        self.goal = _Goal(ob, si, self, _goal_pool(task, rng))
        pdef = ob.ProblemDefinition(si)
        start = space.allocState()
        for k in range(d):
            start[k] = float(p.start[k])
        pdef.addStartState(start)
        pdef.setGoal(self.goal)
        pdef.setOptimizationObjective(self.objective)
        self.pdef = pdef
        planner = og.RRTstar(si) if params.planner == "rrtstar" else og.BITstar(si)
        planner.setProblemDefinition(pdef)
        planner.setup()
        self.planner = planner
        self._keep = (start,)

    def close(self) -> None:
        """Drop the OMPL objects (the Python callbacks refer back to this planner), so
        nanobind finds nothing alive at exit."""
        for key in ("planner", "pdef", "goal", "objective", "_validator", "si", "space",
                    "_keep"):
            self.__dict__.pop(key, None)
        gc.collect()

    # states <-> arrays ---------------------------------------------------------------
    def _vec(self, s) -> np.ndarray:
        return np.array([s[k] for k in range(self.dim)], dtype=float)

    def motion(self, a: np.ndarray, b: np.ndarray) -> tuple[float, bool]:
        """(∫ c dt, whether the world lets it through) for the straight motion a -> b at
        full speed: the hidden world's own `hold` (its sub-steps, its collision stop), the
        very integration the replay will do. Memoised: OMPL asks for the cost and the
        validity of the same motion in turn."""
        key = (a.tobytes(), b.tobytes())
        hit = self._memo.get(key)
        if hit is not None:
            return hit
        length = float(np.linalg.norm(b - a))
        if length == 0.0:
            out = (0.0, True)
        else:
            v = self.task.prior.v_max
            self.world.state = a.copy()
            reward = self.world.hold((b - a) * (v / length), length / v)
            out = (-reward, bool(np.allclose(self.world.state, b, atol=REPLAY_ATOL)))
        if len(self._memo) >= MEMO_SIZE:
            self._memo.clear()
        self._memo[key] = out
        return out

    def segment_cost(self, a: np.ndarray, b: np.ndarray) -> float:
        cost, free = self.motion(a, b)
        return cost if free else math.inf

    # planning ------------------------------------------------------------------------
    def _snapshot(self, planning_time: float, cpu: float) -> PlannedPath:
        ob, _, _ = _ompl()
        data = ob.PlannerData(self.si)
        self.planner.getPlannerData(data)
        n_v, n_e = int(data.numVertices()), int(data.numEdges())
        if not self.pdef.hasExactSolution():
            return PlannedPath(planning_time, cpu, np.zeros((0, self.dim)), math.inf, n_v,
                               n_e)
        path = self.pdef.getSolutionPath()
        w = np.array([self._vec(path.getState(i)) for i in range(path.getStateCount())])
        cost = float(sum(self.segment_cost(a, b) for a, b in zip(w[:-1], w[1:], strict=True)))
        return PlannedPath(planning_time, cpu, w, cost, n_v, n_e)

    def plan(self, times: Sequence[float]) -> list[PlannedPath]:
        """Plan on, one `solve` per budget, taking the best path at each cumulative time."""
        out, spent, cpu = [], 0.0, 0.0
        for t in times:
            t0, c0 = time.perf_counter(), time.process_time()
            self.planner.solve(max(float(t) - spent, 1e-3))
            spent += time.perf_counter() - t0
            cpu += time.process_time() - c0
            out.append(self._snapshot(spent, cpu))
        return out


def _Objective(ob, si, planner: OMPLPlanner):
    class Objective(ob.OptimizationObjective):
        """The task's return: motion cost ∫ c dt at v_max; heuristic |b - a| / v_max."""

        def __init__(self) -> None:
            super().__init__(si)

        def stateCost(self, s):
            return ob.Cost(0.0)

        def motionCost(self, s1, s2):
            return ob.Cost(planner.segment_cost(planner._vec(s1), planner._vec(s2)))

        def motionCostHeuristic(self, s1, s2):
            a, b = planner._vec(s1), planner._vec(s2)
            return ob.Cost(float(np.linalg.norm(b - a)) / planner.task.prior.v_max)

    return Objective()


def _Goal(ob, si, planner: OMPLPlanner, pool: np.ndarray):
    prior = planner.task.prior

    class Goal(ob.GoalSampleableRegion):
        """The task's goal test; samples from a fixed pool of free goal states (a finite
        pool: BIT* adds every goal sample the goal offers)."""

        def __init__(self) -> None:
            super().__init__(si)
            self.setThreshold(GOAL_THRESHOLD)
            self.i = 0

        def distanceGoal(self, s):
            x = planner._vec(s)
            if bool(prior.in_goal(x)):
                return 0.0
            return max(float(prior.goal.distance(x[None])[0]), 2 * GOAL_THRESHOLD)

        def sampleGoal(self, s):
            g = pool[self.i % len(pool)]
            self.i += 1
            for k in range(len(g)):
                s[k] = float(g[k])

        def maxSampleCount(self):
            return len(pool)

        def couldSample(self):
            return True

    return Goal()


def _MotionValidator(ob, si, planner: OMPLPlanner):
    class MotionValidator(ob.MotionValidator):
        def __init__(self) -> None:
            super().__init__(si)

        def checkMotion(self, s1, s2, *rest):
            return planner.motion(planner._vec(s1), planner._vec(s2))[1]

    return MotionValidator()
