"""The graph agent: edge replacement, planner consistency, and blindness to the world."""

from __future__ import annotations

import dataclasses
import gc
import types
from dataclasses import dataclass

import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from worlds import HiddenWallWorld

from graphrl.agents import make_agent
from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.graph import sampling
from graphrl.agents.graph.additions.blocked import BlockedCones, DeadEndVariance
from graphrl.agents.graph.additions.goal_bias import GOAL_DOORSTEP_MARGIN, GoalBias
from graphrl.agents.graph.additions.goal_nodes import GoalVariance
from graphrl.agents.graph.additions.params import AdditionsParams
from graphrl.agents.graph.additions.shortcuts import (
    ShortcutCandidates,
    shortcut_points,
    side_points,
    triangle_points,
)
from graphrl.agents.graph.agent import GraphAgent
from graphrl.agents.graph.queue import EDGE
from graphrl.agents.graph.selection import Action
from graphrl.app.config import agent_params
from graphrl.tasks.base import EnvironmentInterface, HiddenEnvironment
from graphrl.tasks.puddle import Puddle
from graphrl.tasks.registry import Task


def cones(agent):
    return agent.additions.get("blocked_cones")


def shortcuts(agent):
    return agent.additions.get("shortcuts")


def new_agent(compose_cfg, task, seed=0):
    cfg = compose_cfg()
    return make_agent(agent_params(cfg), task.prior,
                      np.random.default_rng(seed))


def test_edge_replaced_when_motion_is_clipped_at_a_wall(compose_cfg, puddle_task):
    prior = puddle_task.prior
    agent = new_agent(compose_cfg, puddle_task)
    world = HiddenWallWorld(start=prior.start, rng=np.random.default_rng(0))
    env = EnvironmentInterface(world)
    g = agent.graph
    # put the agent at (0.7, 0.5) and give it an optimistic edge to (0.9, 0.5), behind the wall
    a = agent.insert_new_node(np.array([0.7, 0.5]), came_from=0).node
    world.start = np.array([0.7, 0.5])
    env.reset()
    b = agent.insert_new_node(np.array([0.9, 0.5]), came_from=a).node
    agent.replan()
    assert g.edge_id(a, b) is not None and not g.visited[g.edge_id(a, b)]

    tr = env.execute(prior.controller, g.positions[b])
    here = agent.incorporate(a, Action(g.positions[b].copy(), node=b), tr)

    assert tr.state[0] == pytest.approx(0.8)
    assert tr.duration == pytest.approx(1.5 * 0.2 + 0.05)  # blocked: time runs to the timeout
    assert g.edge_id(a, b) is None                         # line 17: the edge is deleted ...
    assert here not in (a, b)
    np.testing.assert_allclose(g.positions[here], [0.8, 0.5])
    e = g.edge_id(a, here)                                 # ... and (x, x̂') inserted
    assert e is not None and g.visited[e]
    assert g.reward[e] == pytest.approx(tr.reward)
    agent.replan()
    check_planners(agent)


def reference_costs(agent, planner, visited_only, forward, from_goal=True):
    g = agent.graph
    n = g.n_nodes
    live = g.live_edges()
    src, dst = np.asarray(g.src)[live], np.asarray(g.dst)[live]
    cost = -np.asarray(g.reward)[live]
    keep = np.asarray(g.visited)[live] if visited_only else np.ones(len(live), bool)
    if not from_goal:  # V^exp: an episode ends at a goal node, so no edge leaves one
        keep &= ~np.asarray(g.in_goal)[src]
    exits = np.array([planner.exit_cost(i) if planner.exit_cost(i) is not None else np.inf
                      for i in range(n)])
    rows, cols = (src[keep], dst[keep]) if forward else (dst[keep], src[keep])
    term = np.flatnonzero(np.isfinite(exits))
    # a super-source n linked to every terminal by its exit cost (+1 keeps zero exits as edges)
    r = np.concatenate([rows, np.full(len(term), n)])
    c = np.concatenate([cols, term])
    w = np.concatenate([cost[keep], exits[term] + 1.0])
    dist = dijkstra(csr_matrix((w, (r, c)), shape=(n + 1, n + 1)), indices=n)[:n]
    return dist - 1.0


def check_planners(agent):
    # V^exp leaves goal nodes only without the addition `goal_ends_exploration`
    exp_from_goal = agent.p.additions.goal_ends_exploration is None
    for planner, visited_only, forward, from_goal in (
            (agent.planners.V, False, False, True),
            (agent.planners.V_exp, False, False, exp_from_goal),
            (agent.planners.C, True, True, True)):
        ref = reference_costs(agent, planner, visited_only, forward, from_goal)
        got = planner.costs()
        assert np.array_equal(np.isfinite(ref), np.isfinite(got))
        fin = np.isfinite(ref)
        np.testing.assert_allclose(got[fin], ref[fin], rtol=1e-9, atol=1e-9)


def test_incremental_values_match_dijkstra_during_training(compose_cfg, puddle_task):
    agent = new_agent(compose_cfg, puddle_task, seed=3)
    env = puddle_task.environment(np.random.default_rng(0))
    for _ in range(3):
        agent.train_episode(env, puddle_task.max_episode_time, 1e9)
        agent.replan()
        check_planners(agent)
    assert agent.graph.n_nodes > 20


class GuardedWorld:
    """Forwards only reset/execute/wait to the hidden world and records everything asked."""

    def __init__(self, world: HiddenEnvironment) -> None:
        object.__setattr__(self, "_world", world)
        object.__setattr__(self, "asked", set())

    def __getattr__(self, name):
        self.asked.add(name)
        if name not in ("reset", "execute", "wait"):
            raise AssertionError(f"the agent reached for the hidden world's {name!r}")
        return getattr(self._world, name)


def reachable(root, limit=200_000):
    """Every object reachable from root, not walking into modules, classes or globals."""
    seen, stack, out = set(), [root], []
    while stack and len(seen) < limit:
        obj = stack.pop()
        if id(obj) in seen or isinstance(obj, (types.ModuleType, type)):
            continue
        seen.add(id(obj))
        out.append(obj)
        for ref in gc.get_referents(obj):
            if isinstance(ref, dict) and ref.get("__name__") and "__builtins__" in ref:
                continue  # a module's globals
            stack.append(ref)
    return out


def test_agent_cannot_see_puddles_or_reward(compose_cfg, puddle_task):
    guarded = GuardedWorld(puddle_task.make_world(np.random.default_rng(0)))
    task = Task(name="guarded", prior=puddle_task.prior, max_episode_time=20.0,
                make_world=lambda rng: guarded, cost_rate=puddle_task.cost_rate)
    agent = new_agent(compose_cfg, task)
    env = task.environment(np.random.default_rng(0))
    for _ in range(3):
        agent.train_episode(env, 20.0, 1e9)
    assert guarded.asked <= {"reset", "execute", "wait"}
    assert agent.graph.n_nodes > 10
    # nothing the agent holds leads to the hidden world, its puddles or its cost function
    for obj in reachable(agent):
        assert not isinstance(obj, (HiddenEnvironment, GuardedWorld, Puddle, Task,
                                    EnvironmentInterface))
        assert obj is not puddle_task.cost_rate


# the import guard (agents load no hidden task module) is in tests/test_layers.py


def test_blind_agent_learns_the_same_from_identical_observations(compose_cfg, puddle_task):
    """Two worlds that answer every controller call identically teach identical graphs,
    even though one has no puddle attributes at all (a black-box cost function)."""
    black_box_cost = puddle_task.cost_rate

    @dataclass
    class BlackBoxWorld(HiddenEnvironment):
        def cost_rate(self, points):
            return black_box_cost(points)

        def advance(self, x, u, taus):
            return np.clip(x + taus[:, None] * u, 0.0, 1.0)

    graphs = []
    for make in (puddle_task.make_world,
                 lambda rng: BlackBoxWorld(start=puddle_task.prior.start, rng=rng)):
        task = Task(name="t", prior=puddle_task.prior, max_episode_time=20.0, make_world=make,
                    cost_rate=black_box_cost)
        agent = new_agent(compose_cfg, task)
        env = task.environment(np.random.default_rng(0))
        for _ in range(2):
            agent.train_episode(env, 20.0, 1e9)
        graphs.append(agent.graph.positions.copy())
    np.testing.assert_array_equal(graphs[0], graphs[1])


def test_policy_steps_into_the_goal_from_a_goal_node_just_outside(puddle_task):
    """Under noise the controller can stop within δ of a goal node but outside the region;
    the greedy policy must then move into the region, not stall at 'already there'."""
    from graphrl.agents.common.policy import GreedyGraphPolicy

    prior = puddle_task.prior
    pos = np.array([[0.85, 0.95], [0.901, 1.0]])           # node 1 is in the goal (x+y >= 1.9)
    policy = GreedyGraphPolicy(pos, prior.in_goal(pos), np.array([0]), np.array([1]),
                               np.array([-0.06]), prior)
    policy.reset()
    state = np.array([0.896, 0.997])                        # 0.006 from node 1, outside the goal
    assert not prior.in_goal(state)
    target = policy.act(state)
    assert np.linalg.norm(target - state) > prior.controller.delta
    world = puddle_task.make_world(np.random.default_rng(0))
    world.start = state
    env = EnvironmentInterface(world)
    env.reset()
    assert prior.in_goal(env.execute(prior.controller, target).state)


def test_a_move_blocked_at_once_rules_out_its_cone(compose_cfg, puddle_task):
    """Pressed against a hidden wall, the agent records the blocked direction: candidates
    and untried edges from nearby nodes into that cone are dropped, others are kept."""
    prior = puddle_task.prior
    agent = new_agent(compose_cfg, puddle_task)
    world = HiddenWallWorld(start=np.array([0.8, 0.5]), rng=np.random.default_rng(0))
    env = EnvironmentInterface(world)
    g = agent.graph
    a = agent.insert_new_node(np.array([0.8, 0.5]), came_from=0).node
    env.reset()
    b = agent.insert_new_node(np.array([0.9, 0.5]), came_from=a).node   # behind the wall
    c = agent.insert_new_node(np.array([0.8, 0.6]), came_from=a).node   # along it
    agent.replan()
    tr = env.execute(prior.controller, g.positions[b])
    assert np.linalg.norm(tr.state - g.positions[a]) <= prior.controller.delta  # stopped dead
    here = agent.incorporate(a, Action(g.positions[b].copy(), node=b), tr)
    assert here == a and len(cones(agent).blocked_from) == 1
    np.testing.assert_allclose(cones(agent).blocked_dir[0], [1.0, 0.0])
    # a neighbour of a (within dead_end_radius) gets an untried edge into the wall, one
    # along it; pruning drops the first only
    n = agent.insert_new_node(np.array([0.8, 0.52]), came_from=a).node
    into = agent.insert_new_node(np.array([0.95, 0.53]), came_from=n).node
    assert g.edge_id(n, into) is not None and g.edge_id(n, c) is not None
    cones(agent).prune(n)
    assert g.edge_id(n, into) is None and g.edge_id(n, c) is not None
    agent.replan()
    check_planners(agent)
    # candidates from n never point into the cone
    for _ in range(20):
        step = agent.sample_new_node(n) - g.positions[n]
        cos = step[:, 0] / np.linalg.norm(step, axis=1)
        assert np.all(cos <= np.cos(np.radians(agent.p.additions.blocked_cones.angle)) + 1e-12)
@pytest.mark.parametrize("on", [False, True])
def test_a_move_stopped_part_way_blocks_only_the_moves_past_where_it_stopped(
        compose_cfg, puddle_task, on):
    """Contact cones (agent.additions.blocked_cones.contact_angle): a move from (0.7, 0.5)
    towards (0.9, 0.5) stops at the hidden wall (x = 0.8). With them, the moves from there
    into its cone that go past 0.1 along it are ruled out, the shorter ones and the other
    directions are not; without, the stop teaches the cones nothing (only moves blocked at
    once do)."""
    prior = puddle_task.prior
    angle = "45.0" if on else "null"
    params = agent_params(compose_cfg(f"agent.additions.blocked_cones.contact_angle={angle}"))
    agent = GraphAgent(prior, params, np.random.default_rng(0))
    world = HiddenWallWorld(start=np.array([0.7, 0.5]), rng=np.random.default_rng(0))
    env = EnvironmentInterface(world)
    g = agent.graph
    a = agent.insert_new_node(np.array([0.7, 0.5]), came_from=0).node
    b = agent.insert_new_node(np.array([0.9, 0.5]), came_from=a).node  # behind the wall
    agent.replan()
    env.reset()
    tr = env.execute(prior.controller, g.positions[b])
    np.testing.assert_allclose(tr.state, [0.8, 0.5], atol=1e-9)  # stopped part way
    agent.incorporate(a, Action(g.positions[b].copy(), node=b), tr)
    here = g.positions[a]
    targets = here + np.array([[0.05, 0.0], [0.15, 0.0], [0.15, 0.05], [0.0, 0.1],
                               [-0.15, 0.0]])
    ruled_out = cones(agent).in_cone(here, targets)
    if not on:
        assert len(cones(agent).blocked_from) == 0 and not ruled_out.any()
        return
    assert len(cones(agent).blocked_from) == 1
    np.testing.assert_allclose(cones(agent).blocked_reach, [0.1], atol=1e-9)
    assert ruled_out.tolist() == [False, True, True, False, False]
    cones(agent).contact_angle_deg = 15.0  # (0.15, 0.05) is 18.4° off the stopped move
    assert cones(agent).in_cone(here, targets).tolist() == [False, True, False, False, False]
    cones(agent).contact_angle_deg = 45.0
    # a move blocked at once beside it still rules out its whole cone, however short
    cones(agent).blocked(here, here + np.array([0.0, -0.1]))
    assert cones(agent).in_cone(here, here + np.array([[0.0, -0.02], [0.05, 0.0]])).tolist() \
        == [True, False]


def test_a_move_blocked_before_the_first_edge_prunes_only_the_candidates_in_its_cone(
        compose_cfg, puddle_task):
    """A start next to an obstacle: the first move is blocked at once while the graph has no
    edge yet. Pruning then reads only candidates' own positions (it used to index the empty
    edge arrays and crash: seen on the arm from a start in the gap)."""
    agent = new_agent(compose_cfg, puddle_task)
    start = agent.graph.positions[0].copy()
    assert agent.graph.n_edges == 0 and cones(agent) is not None
    cones(agent).blocked(start, start + np.array([0.1, 0.0]))
    ahead, aside = start + np.array([0.05, 0.0]), start + np.array([0.0, 0.05])
    ids = agent.queue.insert_exploration_node(0, np.array([ahead, aside]), np.ones(2),
                                              np.zeros(2))
    cones(agent).prune(0)
    assert agent.queue.active[ids].tolist() == [False, True]


def test_a_node_boxed_in_by_blocked_cones_still_has_a_fallback_move(compose_cfg, puddle_task):
    """Moves blocked at once in 8 directions around the start rule out every candidate
    there; line 13's last resort (nothing known leads anywhere) then still gets a random
    step, not none (which sent the arm pressing into an obstacle for whole episodes)."""
    agent = new_agent(compose_cfg, puddle_task)
    start = agent.graph.positions[0].copy()
    for a in np.radians(np.arange(0, 360, 45)):
        cones(agent).blocked(start, start + 0.1 * np.array([np.cos(a), np.sin(a)]))
    assert len(agent.sample_new_node(0)) == 0
    steps = agent.sample_new_node(0, fallback=True)
    assert len(steps) > 0
    assert np.all(sampling.admissible(puddle_task.prior, start, steps))


def test_goal_bias_proposes_the_nearest_goal_state_within_one_step(puddle_task):
    prior = puddle_task.prior
    bias = GoalBias(prior)
    here = np.array([0.9, 0.9])  # the goal (x + y >= 1.9) within one step
    first = bias.candidates(here, 0.2)
    assert first is not None and bool(prior.in_goal(first[0]))
    np.testing.assert_array_equal(bias.candidates(here, 0.2), first)  # at every step
    assert bias.candidates(np.array([0.2, 0.2]), 0.2) is None  # out of reach


def test_goal_bias_proposes_what_a_fresh_query_gives(puddle_task):
    """The goal bias keeps each state's distance and proposal: they are what the goal
    region answers for that state, asked anew (and a caller's change to one is not kept)."""
    prior = puddle_task.prior
    bias = GoalBias(prior)
    rng = np.random.default_rng(0)
    states = np.vstack([rng.uniform(0.6, 1.0, size=(30, 2)), [[0.949, 0.949]]])
    for here in np.vstack([states, states]):  # each state twice: the second from the memo
        got = bias.candidates(here, 0.2)
        if float(prior.goal.distance(here)) > 0.2 * prior.v_max:
            assert got is None
            continue
        near = prior.goal.nearest_point(here)
        delta = prior.controller.delta
        if float(prior.distance(near, here)) <= delta:
            near = prior.goal.nearest_point(here, margin=GOAL_DOORSTEP_MARGIN * delta)
        assert np.array_equal(got[0], near)
        got[0] += 1.0


def trained_agent(compose_cfg, puddle_task, *overrides, episodes=6, seed=0):
    cfg = compose_cfg(*overrides)
    agent = make_agent(agent_params(cfg), puddle_task.prior,
                       np.random.default_rng(seed))
    env = puddle_task.environment(np.random.default_rng(seed))
    for _ in range(episodes):
        agent.train_episode(env, puddle_task.max_episode_time, 1e9)
    agent.replan()
    return agent


def test_shortcut_points_run_from_the_node_to_the_chord():
    a, m, b = np.array([0.0, 0.0]), np.array([1.0, 1.0]), np.array([2.0, 0.0])
    pts = shortcut_points(a, m, b, np.array([0.0, 0.5, 1.0]))
    np.testing.assert_allclose(pts, [[1.0, 1.0], [1.0, 0.5], [1.0, 0.0]])
    # the foot of the perpendicular is clipped to the chord's ends
    far = shortcut_points(a, np.array([3.0, 1.0]), b, np.array([1.0]))
    np.testing.assert_allclose(far, [[2.0, 0.0]])


def test_best_path_is_the_shortest_visited_path_to_the_goal(compose_cfg, puddle_task):
    agent = trained_agent(compose_cfg, puddle_task, episodes=4)
    g = agent.graph
    path = agent.planners.best_path()
    assert len(path) >= 2 and path[0] == 0 and g.in_goal[path[-1]]
    edges = [g.edge_id(int(u), int(v)) for u, v in zip(path[:-1], path[1:], strict=True)]
    assert all(e is not None and g.visited[e] for e in edges)
    ret = sum(g.reward[e] for e in edges)
    goals = np.flatnonzero(g.in_goal)
    assert ret == pytest.approx(agent.planners.path_value(goals).max(), rel=1e-12)
    assert np.array_equal(agent.planners.best_path(), path)  # cached, and the same
    for node in range(g.n_nodes):  # the cached places and node set read the same path
        where = np.flatnonzero(path[:-1] == node)
        assert agent.planners.best_path_place(node) == (int(where[0]) if len(where) else None)
        assert agent.planners.on_best_path(node) == bool(np.any(path == node))
    assert np.array_equal(g.goal_ids, np.flatnonzero(g.in_goal))


def test_the_greedy_policy_from_the_graph_is_the_one_from_its_tables(compose_cfg,
                                                                    puddle_task):
    from graphrl.agents.common.policy import GreedyGraphPolicy

    agent = trained_agent(compose_cfg, puddle_task, episodes=4)
    a = agent.greedy_policy()
    b = GreedyGraphPolicy.from_tables(agent.tables(), agent.prior)
    np.testing.assert_array_equal(a.positions, b.positions)
    np.testing.assert_array_equal(a.values, b.values)
    np.testing.assert_array_equal(a.next_node, b.next_node)


@pytest.mark.slow
def test_shortcut_candidates_lie_between_a_path_node_and_its_chord(compose_cfg, puddle_task):
    agent = trained_agent(compose_cfg, puddle_task, "agent.additions.shortcuts.candidates=2",
                          "agent.additions.shortcuts.new_states=false",
                          "agent.additions.shortcuts.detours=false",
                          "agent.additions.shortcuts.region=segment",
                          episodes=4)
    path, pos = agent.planners.best_path(), agent.graph.positions
    found = 0
    for i, x in enumerate(path[:-2]):
        pts = shortcuts(agent).candidates(int(x))
        assert len(pts) <= 2
        # the chord's end: p_{i+2}, or on a straight final leg the goal state (goal_chord)
        a, m, b = pos[path[i]], pos[path[i + 1]], shortcuts(agent)._chord_end(path, i)
        # on the segment from p_{i+1} to its foot on the chord p_i -> b
        foot = shortcut_points(a, m, b, np.ones(1))[0]
        for p in pts:
            assert np.linalg.norm(p - m) + np.linalg.norm(foot - p) == pytest.approx(
                np.linalg.norm(foot - m))
        found += len(pts)
    assert found  # a path after 4 episodes is not straight everywhere
    check_planners(agent)
    off_path = np.setdiff1d(np.arange(agent.graph.n_nodes), path)
    assert len(shortcuts(agent).candidates(int(off_path[0]))) == 0


def test_triangle_points_are_uniform_in_the_triangle_and_shorten_the_path():
    a, m, b = np.array([0.0, 0.0]), np.array([0.5, 0.4]), np.array([1.0, 0.0])
    uv = np.random.default_rng(0).uniform(size=(2, 20000))
    pts = triangle_points(a, m, b, uv[0], uv[1])
    # inside: the barycentric weights are all in [0, 1]
    w = np.linalg.solve(np.array([[m[0] - a[0], b[0] - a[0]], [m[1] - a[1], b[1] - a[1]]]),
                        (pts - a).T)
    assert (w >= -1e-12).all() and (w.sum(axis=0) <= 1 + 1e-12).all()
    # uniform: the centroid of the draws is the triangle's
    assert pts.mean(axis=0) == pytest.approx((a + m + b) / 3, abs=0.01)
    # every point shortens a -> m -> b
    via = np.linalg.norm(pts - a, axis=1) + np.linalg.norm(b - pts, axis=1)
    assert (via <= np.linalg.norm(m - a) + np.linalg.norm(b - m) + 1e-12).all()


def test_side_points_lie_on_the_two_path_sides_uniformly_by_length():
    a, m, b = np.array([0.0, 0.0]), np.array([0.3, 0.4]), np.array([1.3, 0.4])  # 0.5 and 1
    pts = side_points(a, m, b, np.random.default_rng(0).uniform(size=30000))
    on_a = np.isclose(np.linalg.norm(pts - a, axis=1) + np.linalg.norm(m - pts, axis=1), 0.5)
    on_b = np.isclose(np.linalg.norm(pts - m, axis=1) + np.linalg.norm(b - pts, axis=1), 1.0)
    assert (on_a | on_b).all()
    assert on_a.mean() == pytest.approx(1 / 3, abs=0.01)  # a third of the length is a -> m
    np.testing.assert_allclose(side_points(a, m, b, np.array([0.0, 0.5, 0.999999])),
                               [a, [0.55, 0.4], b], atol=1e-5)


class _FixedPath:
    def __init__(self, path: np.ndarray) -> None:
        self.path = path

    def best_path(self) -> np.ndarray:
        return self.path

    def best_path_place(self, node: int) -> int | None:
        where = np.flatnonzero(self.path[:-1] == node)
        return int(where[0]) if len(where) else None


def test_detours_lie_beside_only_the_path_edges_that_cost_more_than_planned(puddle_task):
    prior = puddle_task.prior
    g = StateGraph(2)
    for x in ([0.2, 0.2], [0.5, 0.2], [0.8, 0.2], [0.9, 0.5]):
        g.add_node(np.array(x), in_goal=False)
    g.add_edge(0, 1, -0.3, visited=True)          # the planned duration: nothing crossed
    g.add_edge(1, 2, -0.3 * 1.01, visited=True)   # 1 % dearer: a puddle was crossed
    g.add_edge(2, 3, -0.3 * 1.0005, visited=True)  # within the reward's 0.1 % accuracy
    sc = ShortcutCandidates(prior, np.random.default_rng(0), g, _FixedPath(np.arange(4)),
                            n=1, span=2, new_states=True, region="segment", detours=True)
    pos, delta = g.positions, prior.controller.delta
    assert len(sc._detour(0, 1, pos[0], pos[1], 8)) == 0
    assert len(sc._detour(2, 3, pos[2], pos[3], 8)) == 0
    found = np.vstack([sc._detour(1, 2, pos[1], pos[2], 8) for _ in range(200)])
    assert len(found) > 150
    # a way along the edge 1 -> 2 (x from 0.5 to 0.8), up to half its length beside it
    assert ((found[:, 0] >= 0.5 - 1e-12) & (found[:, 0] <= 0.8 + 1e-12)).all()
    assert (np.abs(found[:, 1] - 0.2) <= 0.15 + 1e-12).all()
    assert (found[:, 1] > 0.2).any() and (found[:, 1] < 0.2).any()  # either side
    nearest, _ = g.k_nearest(found, 1)
    assert (nearest[:, 0] > delta).all()
    # and they come with the shortcut candidates of the node whose edge it is
    assert len(sc.candidates(1)) >= 1
    # where no edge was dear, the same candidates and draws as without detours
    plain = ShortcutCandidates(prior, np.random.default_rng(1), g, _FixedPath(np.arange(4)),
                               n=1, span=2, new_states=True, region="segment")
    sc.rng = np.random.default_rng(1)
    np.testing.assert_array_equal(sc.candidates(0), plain.candidates(0))
    assert sc.rng.bit_generator.state == plain.rng.bit_generator.state


def test_goal_chords_run_to_the_goal_state_in_the_box_on_a_straight_final_leg(puddle_task):
    """Shortcut goal chords (agent.additions.shortcuts.goal_chord): where the rest of the
    path is a straight leg to the goal, the chord ends at the nearest goal state in the box
    (here the corner of the goal line x + y = 1.9 and the wall x = 1), not at the node two
    ahead."""
    prior = puddle_task.prior
    g = StateGraph(2)
    # seed 8's kind of final leg: nearly straight, its goal node left of the corner
    leg = [[0.56, 0.374], [0.70, 0.541], [0.85, 0.72], [0.987, 0.913]]
    for x in leg:
        g.add_node(np.array(x), in_goal=bool(prior.in_goal(np.array(x))))
    sc = ShortcutCandidates(prior, np.random.default_rng(0), g, _FixedPath(np.arange(4)),
                            n=1, span=2, region="segment", goal_chord=True)
    pos = g.positions
    # the goal's own nearest state to p_0 lies outside the box (x > 1)
    assert not prior.in_box(prior.goal.nearest_point(pos[0]))
    np.testing.assert_allclose(sc._goal_in_box(pos[0]), [1.0, 0.9], atol=1e-5)
    np.testing.assert_allclose(sc._goal_chord_end(pos), [1.0, 0.9], atol=1e-5)
    # inside the box the goal's nearest state is the goal's own
    np.testing.assert_allclose(sc._goal_in_box(np.array([0.8, 0.8])),
                               prior.goal.nearest_point(np.array([0.8, 0.8])))
    # a path that bends (round a puddle's end) is not a straight leg: p_{i+2} as before
    assert sc._goal_chord_end(np.array([[0.3, 0.5], [0.5, 0.2], [0.987, 0.913]])) is None
    # the candidates from p_0 lie between p_1 and the chord p_0 -> corner
    a, m, corner = pos[0], pos[1], np.array([1.0, 0.9])
    u = (corner - a) / np.linalg.norm(corner - a)
    side = np.cross(u, m - a)
    for _ in range(50):
        for p in sc.candidates(0):
            s = np.cross(u, p - a)
            assert 0.0 <= s / side <= 1.0 + 1e-9
    # off, the same draws give the chord to p_2
    off = ShortcutCandidates(prior, np.random.default_rng(3), g, _FixedPath(np.arange(4)),
                             n=1, span=2, region="segment")
    sc.rng, sc.goal_chord = np.random.default_rng(3), False
    np.testing.assert_array_equal(sc.candidates(0), off.candidates(0))


@pytest.mark.slow
@pytest.mark.parametrize("region", ["triangle", "segment_or_triangle",
                                    "segment_or_triangle_sides"])
def test_triangle_shortcuts_are_new_states_inside_the_path_triangle(compose_cfg, puddle_task,
                                                                    region):
    agent = trained_agent(compose_cfg, puddle_task, "agent.additions.shortcuts.candidates=2",
                          "agent.additions.shortcuts.new_states=true",
                          "agent.additions.shortcuts.detours=false",
                          f"agent.additions.shortcuts.region={region}",
                          episodes=4)
    spacing = shortcuts(agent).spacing
    pos, path, found = agent.graph.positions, agent.planners.best_path(), 0
    for i, x in enumerate(path[:-2]):
        pts = shortcuts(agent).candidates(int(x))
        a, m, b = pos[path[i]], pos[path[i + 1]], shortcuts(agent)._chord_end(path, i)
        for p in pts:
            assert (np.linalg.norm(p - a) + np.linalg.norm(b - p)
                    <= np.linalg.norm(m - a) + np.linalg.norm(b - m) + 1e-12)
        if len(pts):
            nearest, _ = agent.graph.k_nearest(pts, 1)
            assert (nearest[:, 0] > spacing).all()
        found += len(pts)
    assert found


@pytest.mark.slow
@pytest.mark.parametrize("final", ["${controller.delta}", "0.02", "null"])
def test_shortcuts_refine_to_their_final_spacing_once_the_schedules_end(
        compose_cfg, puddle_task, final):
    """agent.additions.shortcuts.final_spacing takes over from the first episode at which
    every schedule is at its end (never below δ; null: the spacing throughout)."""
    ends = [f"agent.schedule.{s}.episodes=2" for s in
            ("theta_exp_min", "n_candidates", "t_min", "t_max")]
    delta = puddle_task.prior.controller.delta
    expect = {"${controller.delta}": delta, "0.02": 0.02, "null": 0.01}[final]
    for episodes, spacing in ((2, 0.01), (3, expect)):
        agent = trained_agent(compose_cfg, puddle_task, *ends,
                              f"agent.additions.shortcuts.final_spacing={final}", episodes=episodes)
        assert agent.p.schedule.last_episode == 2
        assert shortcuts(agent).spacing == spacing


@pytest.mark.slow
@pytest.mark.parametrize("when", ["never", "always", "final"])
def test_goal_chords_start_when_the_switch_says(compose_cfg, puddle_task, when):
    """agent.additions.shortcuts.goal_chord: never, from the first episode, or from the
    first episode at which every schedule is at its end (as final_spacing)."""
    ends = [f"agent.schedule.{s}.episodes=2" for s in
            ("theta_exp_min", "n_candidates", "t_min", "t_max")]
    for episodes in (2, 3):
        agent = trained_agent(compose_cfg, puddle_task, *ends,
                              f"agent.additions.shortcuts.goal_chord={when}", episodes=episodes)
        on = when == "always" or (when == "final" and episodes > 2)
        assert shortcuts(agent).goal_chord is on


def test_a_goal_chord_that_is_not_one_of_its_values_is_refused(compose_cfg):
    """`true` is refused in one line; a stored run's boolean switch is upgraded: true is
    `always`, false `never`."""
    from graphrl.app.upgrade import upgraded_config
    from graphrl.params import ConfigError

    with pytest.raises(ConfigError, match="shortcuts.goal_chord.*never, always, final"):
        agent_params(compose_cfg("agent.additions.shortcuts.goal_chord=true"))
    for old, new in ((True, "always"), (False, "never")):
        stored = {"agent": {"kind": "graph", "shortcut_candidates": 1,
                            "shortcut_goal_chord": old},
                  "controller": {}, "train": {}, "task": {}}
        got = upgraded_config(stored)["agent"]["additions"]["shortcuts"]["goal_chord"]
        assert got == new


@pytest.mark.slow
def test_shortcut_new_states_are_farther_than_delta_from_every_node(compose_cfg, puddle_task):
    agent = trained_agent(compose_cfg, puddle_task, "agent.additions.shortcuts.candidates=2",
                          "agent.additions.shortcuts.new_states=true",
                          "agent.additions.shortcuts.detours=false",
                          "agent.additions.shortcuts.region=segment",
                          episodes=3)
    # the shortcuts' spacing (0.01), above the puddle worlds' δ = 0.005
    spacing = shortcuts(agent).spacing
    assert spacing == 0.01 > puddle_task.prior.controller.delta
    path, found = agent.planners.best_path(), 0
    for x in path[:-1]:
        pts = shortcuts(agent).candidates(int(x))
        assert len(pts) <= 2
        if len(pts):
            nearest, _ = agent.graph.k_nearest(pts, 1)
            assert (nearest[:, 0] > spacing).all()
        found += len(pts)
    assert found
    # off, the same draws as before the switch: one fraction per candidate
    plain = trained_agent(compose_cfg, puddle_task, "agent.additions.shortcuts.candidates=2",
                          "agent.additions.shortcuts.new_states=false",
                          "agent.additions.shortcuts.detours=false",
                          "agent.additions.shortcuts.region=segment",
                          episodes=3)
    before = plain.rng.bit_generator.state
    shortcuts(plain).candidates(int(plain.planners.best_path()[0]))
    after = np.random.default_rng()
    after.bit_generator.state = before
    after.uniform(size=2)
    assert plain.rng.bit_generator.state == after.bit_generator.state


def test_an_exploration_edge_below_the_edge_floor_is_no_target():
    from graphrl.agents.graph.queue import ExplorationQueue

    q = ExplorationQueue(2)
    path_value = np.array([-1.0, -1.5])
    # σ = c(x^S, parent) + exit: node -1.2, edges -1.1 and -1.3 (all within θσ = 1 of -1.1)
    q.insert_exploration_node(0, np.zeros((1, 2)), np.zeros(1), np.array([-0.2]))
    for parent, exit_value in ((0, -0.1), (1, 0.2)):
        q.insert_exploration_edge(parent, parent, np.ones(2), 0.0, exit_value)
    stale = lambda ids: np.zeros(0, dtype=np.int64)  # noqa: E731
    q.select_targets(path_value, 1.0, stale)
    assert q.in_targets[:3].tolist() == [True, True, True]
    # the best return so far is -1.25: the edge at -1.3 cannot beat it, the node still counts
    q.select_targets(path_value, 1.0, stale, edge_floor=-1.25)
    assert q.in_targets[:3].tolist() == [True, True, False]


@pytest.mark.parametrize("bound", [True, False])
def test_bound_edge_rewards_caps_a_snapped_arrival(compose_cfg, puddle_task, bound):
    cfg = compose_cfg(*(() if bound else ("agent.additions.bound_edge_rewards=null",)))
    agent = make_agent(agent_params(cfg), puddle_task.prior, np.random.default_rng(0))
    g = agent.graph
    a = agent.insert_new_node(np.array([0.7, 0.5]), came_from=0).node
    b = agent.insert_new_node(np.array([0.72, 0.5]), came_from=a).node
    # a move that stopped 0.005 short of b (within δ: line 20 makes it b) took 0.015 s
    agent.update_edge(a, b, -0.015)
    e = g.edge_id(a, b)
    assert g.visited[e]
    # r̂(a, b) = -0.02: no move from a to b can be quicker than the edge is long
    assert g.reward[e] == pytest.approx(-0.02 if bound else -0.015)
    agent.update_edge(a, b, -0.05)  # a slower observation is kept as it is (running mean)
    assert g.reward[e] == pytest.approx((-0.02 if bound else -0.015) / 2 - 0.025)


@pytest.mark.slow
def test_line_8_exempts_the_shortcut_candidates(compose_cfg, puddle_task):
    agent = trained_agent(compose_cfg, puddle_task,
                          "agent.additions.shortcuts.region=segment_or_triangle", episodes=3)
    x = int(agent.planners.best_path()[0])
    theta = agent.theta_exp_min(x)
    var = np.array([theta / 2, theta * 2, theta / 2, theta * 2])  # 2 random, 2 shortcuts
    assert agent.density_test(var, 2, x).tolist() == [False, True, True, True]


@pytest.mark.slow
@pytest.mark.parametrize("factor", [None, 0.1])
def test_path_refinement_lowers_theta_exp_min_on_the_best_path_only(compose_cfg, puddle_task,
                                                                     factor):
    override = ("agent.additions.path_refinement=null" if factor is None
                else f"agent.additions.path_refinement.factor={factor}")
    agent = trained_agent(compose_cfg, puddle_task, override, episodes=5)
    path = agent.planners.best_path()
    assert len(path) > 2  # a goal was found
    theta = agent._sched(agent.p.schedule.theta_exp_min)
    off_path = np.setdiff1d(np.arange(agent.graph.n_nodes), path)
    assert len(off_path)
    assert agent.theta_exp_min(int(off_path[0])) == theta
    assert agent.theta_exp_min(int(path[1])) == pytest.approx(theta * (factor or 1.0))


@pytest.mark.slow
@pytest.mark.parametrize("bound", [True, False])
def test_bound_exploration_edges_switch(compose_cfg, puddle_task, bound):
    agent = trained_agent(compose_cfg, puddle_task,
                          *(() if bound else ("agent.additions.bound_exploration_edges=null",)),
                          episodes=5)
    goals = np.flatnonzero(agent.graph.in_goal)
    best = agent.planners.path_value(goals).max()
    assert np.isfinite(best)
    floor = agent.additions.exploration_edge_floor(agent.planners.path_value(slice(None)))
    assert floor == (best if bound else -np.inf)
    q = agent.queue
    ids = np.flatnonzero(q.in_targets[: q.n] & q.active[: q.n])
    assert (q.sigma[ids[q.kind[ids] == EDGE]] > floor).all()
    check_planners(agent)


def test_no_exploration_edge_leaves_a_goal_node(compose_cfg, puddle_task):
    agent = trained_agent(compose_cfg, puddle_task, episodes=4)
    q, g = agent.queue, agent.graph
    edges = np.flatnonzero(q.kind[: q.n] == EDGE)
    assert len(edges)
    assert not any(g.in_goal[p] for p in q.parent[edges])
    check_planners(agent)


@pytest.mark.parametrize("override, needle", [
    ("agent.additions.shortcuts.candidates=0", "agent.additions.shortcuts.candidates=0"),
    ("agent.additions.shortcuts.region=circle", "agent.additions.shortcuts.region='circle'"),
    ("agent.additions.blocked_cones.angle=90", "agent.additions.blocked_cones.angle=90.0"),
    ("agent.additions.path_refinement.factor=1", "agent.additions.path_refinement.factor=1.0"),
])
def test_addition_config_errors_name_the_key(compose_cfg, override, needle):
    from graphrl.app.main import check_config
    from graphrl.tasks.base import ConfigError
    with pytest.raises(ConfigError, match=needle):
        check_config(compose_cfg(override))


# the components of the additions, and the methods through which each one acts
ADDITION_METHODS = [(GoalBias, "candidates"), (ShortcutCandidates, "candidates"),
                    (ShortcutCandidates, "refine"),
                    (BlockedCones, "blocked"), (BlockedCones, "in_cone"),
                    (BlockedCones, "prune"), (BlockedCones, "stopped"),
                    (DeadEndVariance, "blocked"),
                    (DeadEndVariance, "variance"), (GoalVariance, "variance")]


def switched_agent(compose_cfg, task, seed=0, **without):
    """The default graph agent, without the additions named (`name=None`)."""
    params = agent_params(compose_cfg())
    additions = dataclasses.replace(params.additions, **without)
    return GraphAgent(task.prior, dataclasses.replace(params, additions=additions),
                      np.random.default_rng(seed))


NONE = {name: None for name in AdditionsParams.__dataclass_fields__}


def wall_task(puddle_task):
    """Puddle prior, hidden wall at x = 0.8: the agent keeps pressing against it."""
    return Task(name="wall", prior=puddle_task.prior, max_episode_time=10.0,
                make_world=lambda rng: HiddenWallWorld(start=puddle_task.prior.start, rng=rng),
                cost_rate=puddle_task.cost_rate)


def train(agent, task, episodes=4, seed=0):
    env = task.environment(np.random.default_rng(seed))
    for _ in range(episodes):
        agent.train_episode(env, task.max_episode_time, 1e9)
    agent.replan()
    return agent


@pytest.mark.parametrize("world", ["puddle", "wall"])
def test_with_every_addition_off_only_algorithm_1_runs(compose_cfg, puddle_task, world,
                                                       monkeypatch):
    def forbidden(*args, **kwargs):
        raise AssertionError("an addition ran with its switch off")

    for cls, method in ADDITION_METHODS:
        monkeypatch.setattr(cls, method, forbidden)
    task = puddle_task if world == "puddle" else wall_task(puddle_task)
    agent = switched_agent(compose_cfg, task, **NONE)
    assert agent.additions.parts == {} and not agent.additions.ends_at_goal
    train(agent, task)
    assert agent.graph.n_nodes > 20
    check_planners(agent)  # V^exp now runs through goal nodes like V


@pytest.mark.slow
def test_additions_run_when_switched_on(compose_cfg, puddle_task):
    agent = train(switched_agent(compose_cfg, puddle_task), puddle_task)
    get = agent.additions.get
    assert get("goal_bias").proposed and shortcuts(agent).proposed
    assert get("goal_variance").applied
    check_planners(agent)
    # moves blocked at once need an obstacle that stops the controller dead
    wall = wall_task(puddle_task)
    agent = train(switched_agent(compose_cfg, wall), wall)
    dead_ends = agent.additions.get("blocked_variance")
    assert cones(agent).recorded and cones(agent).pruned and dead_ends.lowered
    assert len(dead_ends.dead_ends) == cones(agent).recorded
    check_planners(agent)


def test_graph_paper_is_algorithm_1_with_every_addition_off(compose_cfg, puddle_task,
                                                            monkeypatch):
    params = agent_params(compose_cfg("agent=graph_paper"))
    assert params.additions == AdditionsParams()  # none composed
    assert 0.0 < params.epsilon < 1.0  # line 13: stochastic, ε-greedy
    for cls, method in ADDITION_METHODS:
        monkeypatch.setattr(cls, method, lambda *a, **k: pytest.fail("an addition ran"))
    agent = GraphAgent(puddle_task.prior, params, np.random.default_rng(0))
    assert agent.additions.parts == {}
    # the paper's units hold no addition of their own
    assert agent.scorer.hooks is agent.insertion.hooks is agent.planners.hooks
    train(agent, puddle_task)
    assert agent.graph.n_nodes > 20
    check_planners(agent)


@pytest.mark.parametrize("link", [True, False])
def test_link_came_from_switch(compose_cfg, puddle_task, link):
    agent = switched_agent(compose_cfg, puddle_task,
                           **({} if link else {"link_came_from": None}))
    far = agent.insert_new_node(np.array([0.25, 0.9]), came_from=0).node  # 0.3 from x^S
    assert (agent.graph.edge_id(far, 0) is not None) == link
    assert (agent.graph.edge_id(0, far) is not None) == link


@pytest.mark.parametrize("bound", [True, False])
def test_bound_gp_mean_switch(compose_cfg, puddle_task, bound, monkeypatch):
    from graphrl.agents.graph.exploration import GPPrediction
    agent = switched_agent(compose_cfg, puddle_task,
                           **({} if bound else {"bound_gp_mean": None}))
    prior = puddle_task.prior
    pts = np.array([[0.5, 0.5], [0.96, 0.96]])  # outside and inside the goal x + y >= 1.9
    v_hat = prior.optimistic_value(pts)
    # a GP whose weights extrapolate 0.5 above the optimistic bound
    monkeypatch.setattr(agent.scorer, "gp_predict",
                        lambda p, v_hat=None: GPPrediction(
                            mean=prior.optimistic_value(p) + 0.5,
                            var=np.ones(len(p))))
    score = agent.scorer.exploration_score(pts, 0)
    r_hat = -prior.controller.planned_duration(agent.graph.positions[[0, 0]], pts)
    # off: the raw mean, only kept <= 0 (the planners need exit costs >= 0)
    expected = [v_hat[0], 0.0] if bound else np.minimum(v_hat + 0.5, 0.0)
    np.testing.assert_allclose(score.exit_value, r_hat + expected)


def test_exploration_edge_tests_compiled_as_read_from_the_graph_s_lists(compose_cfg,
                                                                        puddle_task) -> None:
    """The compiled tests of exploration edges (stale ones; which new edges go on Q)
    against the graph's Python lists (alive, visited, reward), in a short run."""
    agent = new_agent(compose_cfg, puddle_task)
    env = puddle_task.environment(np.random.default_rng(0))
    from graphrl.agents.graph.insertion import _exploration_edges

    g, q = agent.graph, agent.queue
    checked = stale = shortcuts = 0
    for _ in range(6):
        agent.train_episode(env, 30.0, 1e9)
        cost = agent.planners.C.costs()
        items = np.flatnonzero(q.kind[: q.n] == EDGE)
        expect = [i for i in items.tolist()
                  if not g.alive[q.edge[i]] or g.visited[q.edge[i]]
                  or -cost[g.src[q.edge[i]]] + g.reward[q.edge[i]] <= -cost[g.dst[q.edge[i]]]]
        assert agent.insertion.stale_exploration_edges(items).tolist() == expect
        checked += len(items)
        stale += len(expect)
        # and which edges would go on Q as exploration edges (with σ and exit value)
        v = -agent.planners.V.costs()
        c = -cost
        want = []
        for e in range(len(g.src)):
            a, b = g.src[e], g.dst[e]
            if (g.alive[e] and not g.visited[e] and not g.in_goal[a] and np.isfinite(c[a])
                    and c[a] + g.reward[e] > c[b] and np.isfinite(v[b])):
                want.append((e, c[a] + (g.reward[e] + v[b]), g.reward[e] + v[b]))
        arr = g.arrays
        found, sigma, exit_value = _exploration_edges(
            np.arange(len(g.src)), arr.edge_int, arr.out_int, arr.out_cost, arr.goal, c, v,
            True)
        assert list(zip(found.tolist(), sigma.tolist(), exit_value.tolist(),
                        strict=True)) == want
        shortcuts += len(want)
    assert 0 < stale < checked  # both kinds seen
    assert shortcuts > 0


def test_gp_variance_is_the_prediction_s_variance_without_v_hat(compose_cfg, puddle_task,
                                                                 monkeypatch) -> None:
    """The invalidation of exploration nodes (§4.6) reads only var_σ: `gp_variance` gives
    the full prediction's variance bit for bit and never asks the prior for V̂."""
    agent = new_agent(compose_cfg, puddle_task)
    rng = np.random.default_rng(3)
    for x in rng.uniform(0.05, 0.95, size=(40, 2)):
        agent.insert_new_node(x, came_from=0)
    pts = rng.uniform(0, 1, size=(300, 2))
    full = agent.scorer.gp_predict(pts).var
    asked = []
    optimistic = agent.scorer.prior.optimistic_value
    monkeypatch.setattr(agent.scorer, "prior", dataclasses.replace(
        agent.scorer.prior, optimistic_value=lambda p: asked.append(len(p)) or optimistic(p)))
    assert agent.scorer.gp_variance(pts).tobytes() == full.tobytes()
    assert asked == []


def test_the_hooks_default_to_the_paper():
    """With no addition composed every hook is Algorithm 1's own step."""
    from graphrl.agents.graph.hooks import PAPER

    mean = np.array([0.5, -1.0])
    np.testing.assert_array_equal(PAPER.gp_mean(mean, np.array([-2.0, -2.0]),
                                                np.array([True, False])), [0.0, -1.0])
    np.testing.assert_array_equal(PAPER.variance(np.zeros((2, 2)), np.zeros(2, bool), mean),
                                  mean)
    assert PAPER.exploration_edge_floor(np.zeros(3)) == -np.inf
    assert PAPER.theta_exp_min(0, 0.3) == 0.3 and PAPER.edge_reward(0, 1, -0.2) == -0.2
    assert PAPER.neighbours({1, 2}, 7) == {1, 2} and not PAPER.ends_at_goal
    assert PAPER.extra_candidates(0, np.zeros(2), 0.1, np.zeros(2)) is None
    assert PAPER.path_candidates(0) is None
    keep = np.array([True, False])
    assert PAPER.keep_candidates(np.zeros(2), np.zeros((2, 2)), keep, False) is keep


def test_composed_hooks_apply_in_their_order():
    from graphrl.agents.graph.hooks import Addition, Additions

    class Halve(Addition):
        def theta_exp_min(self, x, theta):
            return theta / 2

    class Shift(Addition):
        ends_at_goal = True

        def theta_exp_min(self, x, theta):
            return theta + 1.0

    both = Additions([("halve", Halve, None), ("shift", Shift, None)])
    assert both.ends_at_goal  # known before the parts are built
    both.bind(agent=None)
    assert both.theta_exp_min(0, 4.0) == 3.0 and "halve" in both
    assert Additions([("shift", Shift, None), ("halve", Halve, None)]).theta_exp_min(0, 4.0) \
        == 4.0  # unbound: no part acts yet
