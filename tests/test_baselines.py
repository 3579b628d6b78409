"""The paper's comparison baselines: prioritized sweeping, uniform greedy search, Sarsa(λ)."""

from __future__ import annotations

import ast
import heapq
import subprocess
import sys
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pyarrow.parquet as pq
import pytest
from worlds import HiddenWallWorld

from graphrl.agents import make_agent, make_policy
from graphrl.agents.baselines.ps import PrioritizedSweepingAgent, PSParams
from graphrl.agents.baselines.td import TDParams
from graphrl.agents.baselines.tiles import TileCoder
from graphrl.agents.baselines.uniform import UniformGraphAgent, UniformParams
from graphrl.agents.common.grid import UniformGrid, headings, neighbour_offsets
from graphrl.analysis.results import METRICS_SCHEMA
from graphrl.app.config import agent_params
from graphrl.app.main import build_run_task, check_config
from graphrl.params import ConfigError
from graphrl.tasks.base import (
    EnvironmentInterface,
    HiddenEnvironment,
    Prior,
    StraightLineController,
)
from graphrl.tasks.goals import Box, HalfPlane
from graphrl.tasks.registry import Task
from graphrl.training import Budget, rollout, train

GRAPHRL = str(Path(sys.executable).parent / "graphrl")


# library-level parameters, built without Hydra (the presets' values where not varied)
def ps_params(**kw) -> PSParams:
    return PSParams(**{"name": "ps", "cells_per_axis": 4, "k_backups": 50, "theta": 1e-5,
                       "epsilon": 0.0, **kw})


def uniform_params(**kw) -> UniformParams:
    return UniformParams(**{"name": "uniform", "n_nodes": 100, "radius": 0.15, **kw})


def td_params(**kw) -> TDParams:
    return TDParams(**{"name": "td", "n_tilings": 4, "tiles_per_axis": 5, "alpha": 0.5,
                       "lam": 0.9, "epsilon": 0.0, "dt": 0.05, **kw})
# puddle with no puddles and the goal x >= 0.5: 0.25 s straight ahead of the start
EASY = ["task.puddles=[]", "task.goal.a=[1.0,0.0]", "task.goal.b=0.5"]
EASY_OPTIMUM = -0.25


def build(compose_cfg, *overrides: str, seed: int = 0):
    cfg = compose_cfg(*overrides)
    task = build_run_task(cfg)
    agent = make_agent(agent_params(cfg), task.prior,
                       np.random.default_rng(seed))
    return cfg, task, agent


@pytest.mark.slow
@pytest.mark.parametrize("preset, budget, bound", [
    ("ps_coarse", 30.0, 1.25), ("uniform_500", 30.0, 1.25), ("td", 100.0, 2.0)])
def test_baseline_reaches_goal_on_easy_task(compose_cfg, preset, budget, bound):
    for seed in range(3):  # the bound holds on every seed, not on one lucky one
        _, task, agent = build(compose_cfg, f"agent={preset}", *EASY, seed=seed)
        result = train(task, agent, Budget(budget, 100000, 5, 1, None), seed,
                       np.random.default_rng(seed + 1), EASY_OPTIMUM, preset)
        last = result.rows[-1]
        assert last["eval_reached_goal"], (seed, result.rows[-3:])
        assert last["eval_return"] >= bound * EASY_OPTIMUM, seed
        assert agent.training_time >= budget and agent.episode == last["episode"]


# --- prioritized sweeping ------------------------------------------------------------------

@dataclass
class Line(HiddenEnvironment):
    """A 1-D world on [0, 1] with cost rate 1 (the tests feed the model by hand anyway)."""

    def cost_rate(self, points):
        return np.ones(len(points))

    def advance(self, x, u, taus):
        return np.clip(x + taus[:, None] * u, 0.0, 1.0)


def line_prior(goal_lo: float = 0.75) -> Prior:
    goal = Box(lo=np.array([goal_lo]), hi=np.array([1.0]))
    return Prior(lo=np.zeros(1), hi=np.ones(1), start=np.array([0.125]), goal=goal,
                 v_max=1.0, controller=StraightLineController(v_max=1.0),
                 optimistic_value=lambda x: -goal.distance(x))


def test_ps_backups_match_hand_computed_values():
    # 4 cells of width 0.25 on [0, 1]; cell 3 (centre 0.875) is in the goal; actions 0 = left,
    # 1 = right (neighbour_offsets(1) = [[-1], [1]])
    agent = PrioritizedSweepingAgent(line_prior(), ps_params(cells_per_axis=4, k_backups=1000,
                                                             theta=0.0),
                                     np.random.default_rng(0))
    m, T = agent.model, agent.model.terminal
    np.testing.assert_allclose(agent.V, [-0.625, -0.375, -0.125, 0.0, 0.0])  # V̂ at centres
    assert agent.goal_cell.tolist() == [False, False, False, True]
    np.testing.assert_allclose(agent.q_values(1), [-0.25 - 0.625, -0.25 - 0.125])

    # one observation: stepping right from cell 2 reaches the goal but costs 1 (a puddle)
    m.observe(2, 1, T, -1.0, 0.25)
    agent.sweep(2)
    # fixed point of the model with the untried actions still optimistic:
    # V2 = max(-1, -0.25 + V1), V1 = -0.25 + max(V0, V2), V0 = -0.25 + V1
    np.testing.assert_allclose(agent.V[:4], [-1.5, -1.25, -1.0, 0.0])

    # fill the whole model; the only way out stays 2 -> goal, observed twice more: the
    # model keeps the mean of the three rewards of that outcome, (-1 - 2 - 3) / 3 = -2
    for c, a, nxt in [(0, 1, 1), (1, 0, 0), (1, 1, 2), (2, 0, 1)]:
        m.observe(c, a, nxt, -0.3, 0.25)
        agent.sweep(c)
    m.observe(2, 1, T, -2.0, 0.25)
    m.observe(2, 1, T, -3.0, 0.25)
    agent.sweep(2)
    assert m.reward[2, 1] == pytest.approx(-2.0) and m.n[2, 1] == 3
    np.testing.assert_allclose(agent.V[:4], [-2.6, -2.3, -2.0, 0.0])
    # a changed outcome restarts the mean
    m.observe(2, 1, 2, -0.4, 0.4)
    assert m.next[2, 1] == 2 and m.n[2, 1] == 1 and m.reward[2, 1] == -0.4
    assert 2 in m.predecessors(2).tolist() and 1 in m.predecessors(2).tolist()


def test_ps_backups_limited_to_k_per_step():
    agent = PrioritizedSweepingAgent(line_prior(), ps_params(cells_per_axis=4, k_backups=1,
                                                             theta=0.0),
                                     np.random.default_rng(0))
    agent.model.observe(2, 1, agent.model.terminal, -1.0, 0.25)
    agent.sweep(2)
    assert agent.n_backups == 1
    np.testing.assert_allclose(agent.V[:4], [-0.625, -0.375, -0.625, 0.0])
    assert len(agent.queue) == 1  # cell 1 (the predecessor of 2) waits for the next step
    agent.sweep(2)  # the experienced cell goes first, then the queue continues next time
    agent.sweep(2)
    assert agent.n_backups == 3


class _ReferencePS:
    """The pure-Python sweep the compiled one replaced (heapq of (-p, cell) tuples, the
    extra predecessors as sets), on its own copy of the model, values and queue."""

    def __init__(self, agent: PrioritizedSweepingAgent) -> None:
        m = agent.model
        self.grid, self.fixed, self.k, self.theta = agent.grid, agent.fixed, agent.p.k_backups, \
            agent.p.theta
        self.valid, self.next, self.reward = m.valid, m.next.copy(), m.reward.copy()
        self.n = m.n.copy()
        self.extra: dict[int, set[int]] = {}
        self.V = agent.V.copy()
        self.prio = np.zeros(len(self.V))
        self.heap: list[tuple[float, int]] = []
        self.n_backups = 0

    def observe(self, c, a, nxt, reward):
        old = int(self.next[c, a])
        if old != nxt or self.n[c, a] == 0:
            self.n[c, a], self.reward[c, a] = 0, 0.0
            code = c * self.grid.n_actions + a
            self.extra.get(old, set()).discard(code)
            self.next[c, a] = nxt
            if nxt != self.grid.neighbour[c, a]:
                self.extra.setdefault(nxt, set()).add(code)
        self.n[c, a] += 1
        self.reward[c, a] += (reward - self.reward[c, a]) / self.n[c, a]

    def predecessors(self, s):
        g = self.grid
        cand = g.neighbour[s, g.opposite]
        ok = cand >= 0
        ok[ok] = self.next[cand[ok], np.arange(g.n_actions)[ok]] == s
        preds = cand[ok]
        if self.extra.get(s):
            preds = np.concatenate([preds, np.fromiter(self.extra[s], np.int64)
                                    // g.n_actions])
        return preds

    def push(self, c, p):
        if p > self.prio[c]:
            self.prio[c] = p
            heapq.heappush(self.heap, (-p, c))

    def pop(self):
        while self.heap:
            p, c = heapq.heappop(self.heap)
            if -p == self.prio[c]:
                self.prio[c] = 0.0
                return c
        return None

    def backup(self, s):
        self.n_backups += 1
        q = self.reward[s] + self.V[np.where(self.valid[s], self.next[s], 0)]
        new = float(np.max(np.where(self.valid[s], q, -np.inf)))
        old = float(self.V[s])
        self.V[s] = new
        return 0.0 if new == old else abs(new - old)

    def sweep(self, c):
        if not self.fixed[c]:
            self.push(c, np.inf)
        for _ in range(self.k):
            s = self.pop()
            if s is None:
                break
            change = self.backup(s)
            if change > self.theta:
                for pcell in self.predecessors(s):
                    if not self.fixed[pcell]:
                        self.push(int(pcell), change)


@pytest.mark.parametrize("k_backups, theta, seed", [(3, 0.0, 0), (3, 0.0, 1), (40, 0.05, 2),
                                                    (1, 0.0, 3)])
def test_ps_compiled_sweep_matches_the_python_sweep(k_backups, theta, seed):
    """Random observations on a 6 x 6 grid (blocked steps, jumps, the goal; rewards from a
    few dyadic values, so priorities tie): the same V bit for bit, the same backups, the
    same live queue and stale entries, and the same order of pops afterwards."""
    goal = Box(lo=np.array([0.8, 0.8]), hi=np.ones(2))
    prior = Prior(lo=np.zeros(2), hi=np.ones(2), start=np.array([0.1, 0.1]), goal=goal,
                  v_max=1.0, controller=StraightLineController(v_max=1.0),
                  optimistic_value=lambda x: -goal.distance(x))
    agent = PrioritizedSweepingAgent(prior, ps_params(cells_per_axis=6, k_backups=k_backups,
                                                      theta=theta), np.random.default_rng(0))
    ref = _ReferencePS(agent)
    m, g, rng = agent.model, agent.grid, np.random.default_rng(seed)
    longest = 0
    for _ in range(400):
        c = int(rng.integers(g.n_cells))
        a = int(rng.choice(np.flatnonzero(m.valid[c])))
        nxt = [int(g.neighbour[c, a]), c, int(rng.integers(g.n_cells)), m.terminal][
            rng.choice(4, p=[0.5, 0.2, 0.2, 0.1])]
        reward = -float(rng.choice([0.25, 0.5, 1.0]))
        m.observe(c, a, nxt, reward, 0.25)
        ref.observe(c, a, nxt, reward)
        agent.sweep(c)
        ref.sweep(c)
        np.testing.assert_array_equal(agent.V, ref.V)
        assert agent.n_backups == ref.n_backups
        np.testing.assert_array_equal(agent.queue.prio, ref.prio)
        assert sorted(agent.queue.heap) == sorted(ref.heap)
        longest = max(longest, len(ref.heap))
    assert longest > len(ref.prio)  # the heap arrays had to grow
    np.testing.assert_array_equal(m.next, ref.next)
    assert any(ref.extra.values())
    # the table lists the tried entries in np.nonzero's order, from its own record of them
    cell, act = np.nonzero(ref.n)
    table = m.table()
    assert table["cell"].to_pylist() == cell.tolist()
    assert table["action"].to_pylist() == act.tolist()
    assert table["n"].to_pylist() == ref.n[cell, act].tolist()
    assert m.n_tried == len(cell)
    for s in range(g.n_cells + 1):
        assert set(m.extra_codes(s)) == ref.extra.get(s, set())
        if s < g.n_cells:
            assert sorted(m.predecessors(s).tolist()) == sorted(ref.predecessors(s).tolist())
    popped, expected = [], []
    while (c := agent.queue.pop()) is not None:
        popped.append(c)
    while (c := ref.pop()) is not None:
        expected.append(c)
    assert popped == expected


def test_ps_greedy_policy_uses_tried_actions_only_and_reloads(compose_cfg):
    agent = PrioritizedSweepingAgent(line_prior(), ps_params(cells_per_axis=4),
                                     np.random.default_rng(0))
    policy = agent.greedy_policy()
    policy.reset()
    assert policy.act(np.array([0.125])) is None  # nothing tried: no known way
    m, T = agent.model, agent.model.terminal
    for c in (0, 1):
        m.observe(c, 1, c + 1, -0.25, 0.25)
    m.observe(2, 1, T, -0.25, 0.25)
    m.observe(1, 0, 0, -0.25, 0.25)
    policy = agent.greedy_policy()
    np.testing.assert_allclose(policy.values[:3], [-0.75, -0.5, -0.25])
    policy.reset()
    np.testing.assert_allclose(policy.act(np.array([0.125])), [0.375])
    env = EnvironmentInterface(Line(start=np.array([0.125]), rng=np.random.default_rng(0)))
    out = rollout(policy, env, agent.prior, 5.0)
    assert out.reached_goal and out.ret == pytest.approx(-0.75)
    again = make_policy(ps_params(), agent.tables(), agent.prior)
    np.testing.assert_array_equal(again.values, policy.values)


# --- uniform greedy search -----------------------------------------------------------------

def test_uniform_replaces_blocked_edge_like_the_graph_agent(puddle_task):
    prior = puddle_task.prior
    agent = UniformGraphAgent(prior, uniform_params(n_nodes=200, radius=0.15),
                              np.random.default_rng(3))
    g = agent.graph
    a = agent._insert_node(np.array([0.7, 0.5]), came_from=0)
    b = agent._insert_node(np.array([0.9, 0.5]), came_from=a)
    world = HiddenWallWorld(start=np.array([0.7, 0.5]), rng=np.random.default_rng(0))
    env = EnvironmentInterface(world)
    env.reset()
    tr = env.execute(prior.controller, g.positions[b])
    n_before = g.n_nodes
    here = agent.incorporate(a, b, g.positions[b], tr)
    assert tr.state[0] == pytest.approx(0.8)
    assert g.edge_id(a, b) is None                      # the blocked edge is deleted ...
    assert here == n_before and g.n_nodes == n_before + 1   # ... a node at the reached state
    np.testing.assert_allclose(g.positions[here], tr.state)
    e = g.edge_id(a, here)
    assert g.visited[e] and g.reward[e] == pytest.approx(tr.reward)  # the edge to it
    near = set(g.within(tr.state, 0.15)) - {here}
    assert near and all(g.edge_id(here, j) is not None and g.edge_id(j, here) is not None
                        for j in near)
    # the shortest paths see the new structure
    dist, nxt = agent.paths.solve()
    assert np.isfinite(dist[here]) and nxt[a] != b


def test_uniform_has_goal_nodes_and_edges_within_radius(puddle_task):
    prior = puddle_task.prior
    agent = UniformGraphAgent(prior, uniform_params(n_nodes=300, radius=0.1),
                              np.random.default_rng(0))
    g = agent.graph
    assert np.all(prior.in_box(g.positions))
    np.testing.assert_array_equal(g.positions[0], prior.start)
    goals = np.flatnonzero(g.in_goal)
    assert len(goals) and np.all(prior.in_goal(g.positions[goals]))
    src, dst = np.asarray(g.src), np.asarray(g.dst)
    length = np.linalg.norm(g.positions[src] - g.positions[dst], axis=1)
    # longer edges only join a node with no neighbour in the radius to its nearest node
    degree = np.array([len(s) for s in g.succ])
    long = length > 0.1 + 1e-12
    assert np.all((degree[src[long]] == 1) | (degree[dst[long]] == 1))
    np.testing.assert_allclose(np.asarray(g.reward), -length)  # optimistic: -time
    dist, _ = agent.paths.solve()
    assert np.isfinite(dist[0])  # the start reaches a goal node
    # the same generator draws the same nodes
    again = UniformGraphAgent(prior, uniform_params(n_nodes=300, radius=0.1),
                              np.random.default_rng(0))
    np.testing.assert_array_equal(again.graph.positions, g.positions)


def test_uniform_in_place_reward_updates_match_a_rebuild(compose_cfg):
    _, task, agent = build(compose_cfg, "agent=uniform_500")
    env = task.environment(np.random.default_rng(0))
    for _ in range(3):
        agent.train_episode(env, task.max_episode_time, 1e9)
    assert any(agent.graph.visited)
    dist, nxt = agent.paths.solve()
    agent.paths.structure_changed()  # force a rebuild of the CSR matrix from the graph
    dist2, nxt2 = agent.paths.solve()
    np.testing.assert_array_equal(dist, dist2)
    np.testing.assert_array_equal(nxt, nxt2)


def test_uniform_keeps_its_solution_only_while_no_edge_cost_changes(compose_cfg):
    """The last Dijkstra solution is reused while every reward update leaves its edge's
    cost as it was, and recomputed after one that does not."""
    _, task, agent = build(compose_cfg, "agent=uniform_500")
    env = task.environment(np.random.default_rng(0))
    agent.train_episode(env, task.max_episode_time, 1e9)
    g, paths = agent.graph, agent.paths
    dist, nxt = paths.solve()
    first = int(nxt[0])
    e = g.edge_id(0, first)
    paths.reward_changed(e)  # the same cost: the same solution, not recomputed
    assert paths.solve()[0] is dist
    g.reward[e] -= 5.0  # the start's first edge on its best path now costs 5 s more
    paths.reward_changed(e)
    dist2, nxt2 = paths.solve()
    assert dist2[0] > dist[0]
    paths.structure_changed()
    np.testing.assert_array_equal(dist2, paths.solve()[0])
    np.testing.assert_array_equal(nxt2, paths.solve()[1])


# --- Sarsa(λ) with tile coding -------------------------------------------------------------

def test_tile_coder_activates_one_tile_per_tiling():
    coder = TileCoder(np.zeros(2), np.ones(2), n_tilings=8, tiles_per_axis=10)
    rng = np.random.default_rng(0)
    points = np.vstack([rng.uniform(size=(200, 2)), [[0, 0], [1, 1], [1, 0], [0.5, 1.0]]])
    for x in points:
        t = coder.tiles(x)
        assert len(t) == 8 and len(set(t.tolist())) == 8
        np.testing.assert_array_equal(t // coder.per_tiling, np.arange(8))  # one per tiling
        assert np.all((t >= 0) & (t < coder.n_features))
    x = np.array([0.43, 0.61])
    near = coder.tiles(x + 0.004)        # far below the offset step (0.1 / 8)
    farther = coder.tiles(x + 0.06)      # half a tile
    far = coder.tiles(x + 0.3)           # three tiles away
    shared = lambda t: len(set(t.tolist()) & set(coder.tiles(x).tolist()))  # noqa: E731
    assert shared(near) >= 6 and 0 < shared(farther) < shared(near) and shared(far) == 0
    # 3-D works too
    coder3 = TileCoder(np.zeros(3), np.ones(3), n_tilings=4, tiles_per_axis=5)
    assert len(set(coder3.tiles(np.array([0.2, 0.9, 0.5])).tolist())) == 4


def test_headings_and_offsets_cover_3d_neighbours():
    off = neighbour_offsets(3)
    assert off.shape == (26, 3) and len({tuple(o) for o in off.tolist()}) == 26
    np.testing.assert_allclose(np.linalg.norm(headings(3), axis=1), 1.0)
    grid = UniformGrid(np.zeros(3), np.ones(3), 3)
    centre = grid.cell_of(np.array([0.5, 0.5, 0.5]))
    assert np.all(grid.neighbour[centre] >= 0)       # the middle cell has all 26 neighbours
    assert np.sum(grid.neighbour[0] >= 0) == 7       # a corner cell has 7
    np.testing.assert_array_equal(grid.offsets[grid.opposite], -grid.offsets)


def test_td_greedy_policy_steps_along_best_heading(compose_cfg):
    _, task, agent = build(compose_cfg, "agent=td", *EASY)
    tiles = agent.coder.tiles(task.prior.start)
    agent.w[tiles, 3] = 1.0  # make heading 3 the best at the start
    policy = agent.greedy_policy()
    target = policy.act(task.prior.start)
    step = agent.headings[3] * task.prior.v_max * agent.p.dt
    np.testing.assert_allclose(target, task.prior.start + step)
    again = make_policy(agent_params(compose_cfg("agent=td")), agent.tables(), task.prior)
    np.testing.assert_allclose(again.act(task.prior.start), target)


@dataclass
class FreeCube(HiddenEnvironment):
    """[0, 1]^3 with cost rate 1: a stand-in for a 3-D task such as the arm."""

    def cost_rate(self, points):
        return np.ones(len(points))

    def advance(self, x, u, taus):
        return np.clip(x + taus[:, None] * u, 0.0, 1.0)


CUBE_BOX_GOAL = Box(lo=np.array([0.7, 0.7, 0.7]), hi=np.ones(3))
CUBE_PLANE_GOAL = HalfPlane(a=np.array([1.0, 0.0, 0.0]), b=0.5)


@pytest.mark.slow
@pytest.mark.parametrize("spec, goal, budget", [
    (ps_params(cells_per_axis=6), CUBE_BOX_GOAL, 40.0),
    (uniform_params(n_nodes=300, radius=0.3), CUBE_BOX_GOAL, 40.0),
    # TD explores 26 headings without a model: it needs far more experience (40 s leaves
    # it lost), so it gets the nearer goal and 300 s
    (td_params(tiles_per_axis=4, dt=0.1), CUBE_PLANE_GOAL, 300.0)])
def test_baselines_work_in_3d(spec, goal, budget):
    prior = Prior(lo=np.zeros(3), hi=np.ones(3), start=np.array([0.2, 0.2, 0.2]), goal=goal,
                  v_max=1.0, controller=StraightLineController(v_max=1.0),
                  optimistic_value=lambda x: -goal.distance(x))
    start = prior.start
    task = Task(name="cube", prior=prior, max_episode_time=10.0,
                make_world=lambda rng: FreeCube(start=start, rng=rng),
                cost_rate=lambda pts: np.ones(len(pts)))
    optimum = -float(goal.distance(start))
    for seed in range(3):  # on every seed, not on one lucky one
        agent = make_agent(spec, prior, np.random.default_rng(seed))
        result = train(task, agent, Budget(budget, 100000, 5, 1, None), seed,
                       np.random.default_rng(seed + 1), optimum, spec.kind)
        assert result.final.reached_goal, seed
        assert result.final.ret >= 2.0 * optimum, seed


# --- wiring ---------------------------------------------------------------------------------

@pytest.mark.parametrize("override, needle", [
    ("agent.cells_per_axis=1", "agent.cells_per_axis=1 is out of range: must be >= 2"),
    ("agent.k_backups=0", "agent.k_backups=0"),
    ("agent.epsilon=1.5", "agent.epsilon=1.5"),
])
def test_ps_range_errors_name_the_key(compose_cfg, override, needle):
    with pytest.raises(ConfigError, match=needle.replace("[", r"\[")):
        check_config(compose_cfg("agent=ps_coarse", override))


@pytest.mark.parametrize("preset, override, needle", [
    ("uniform_500", "agent.radius=0", "agent.radius=0"),
    ("uniform_500", "agent.n_nodes=0", "agent.n_nodes=0"),
    ("td", "agent.lam=2", "agent.lam=2"),
    ("td", "agent.dt=0", "agent.dt=0"),
])
def test_baseline_range_errors_name_the_key(compose_cfg, preset, override, needle):
    with pytest.raises(ConfigError, match=needle):
        check_config(compose_cfg(f"agent={preset}", override))


@pytest.mark.parametrize("preset, kind, cells", [
    ("ps_coarse", "ps", 18), ("ps_medium", "ps", 31), ("ps_fine", "ps", 54)])
def test_ps_presets(compose_cfg, preset, kind, cells):
    cfg = compose_cfg(f"agent={preset}")
    assert cfg.agent.name == preset and cfg.agent.kind == kind
    assert cfg.agent.cells_per_axis == cells


def test_baselines_see_only_the_interface(puddle_task):
    """Trained against a world that refuses every attribute but reset/execute/wait, no
    baseline asks for anything else or keeps a handle on the world."""
    world = puddle_task.make_world(np.random.default_rng(0))
    asked: set[str] = set()

    class Guarded:
        def __getattr__(self, name):
            asked.add(name)
            if name not in ("reset", "execute", "wait"):
                raise AssertionError(f"the agent reached for the hidden world's {name!r}")
            return getattr(world, name)

    task = Task(name="guarded", prior=puddle_task.prior, max_episode_time=5.0,
                make_world=lambda rng: Guarded(), cost_rate=puddle_task.cost_rate)
    env = task.environment(np.random.default_rng(0))
    agents = [PrioritizedSweepingAgent(task.prior, ps_params(cells_per_axis=10),
                                       np.random.default_rng(0)),
              UniformGraphAgent(task.prior, uniform_params(n_nodes=100, radius=0.15),
                                np.random.default_rng(0)),
              make_agent(td_params(), task.prior, np.random.default_rng(0))]
    for agent in agents:
        agent.train_episode(env, 5.0, 1e9)
        assert not any(isinstance(v, (HiddenEnvironment, Guarded, EnvironmentInterface))
                       for v in vars(agent).values())
    assert asked <= {"reset", "execute", "wait"}


def _cli(*args: str, cwd: Path) -> subprocess.CompletedProcess:
    return subprocess.run([GRAPHRL, *args], cwd=cwd, capture_output=True, text=True,
                          timeout=600)


@pytest.mark.slow
@pytest.mark.parametrize("preset, table", [
    ("ps_coarse", "ps_model"), ("uniform_500", "graph_edges"), ("td", "td_weights")])
def test_cli_train_and_evaluate_reproduce(tmp_path, preset, table):
    run_dir = tmp_path / "run"
    fast = ["oracle.resolutions=[101,201]", f"oracle.cache_dir={tmp_path / 'cache'}",
            "progress=false"]
    proc = _cli("train", f"agent={preset}", "train.max_training_time=30",
                f"hydra.run.dir={run_dir}", *fast, cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert pq.read_schema(run_dir / "metrics.parquet").equals(METRICS_SCHEMA)
    metrics = pq.read_table(run_dir / "metrics.parquet").to_pandas()
    assert (metrics.agent == preset).all() and metrics.training_time.iloc[-1] >= 30
    assert (run_dir / f"{table}.parquet").exists()
    last = metrics.iloc[-1]
    ev = _cli("evaluate", str(run_dir), cwd=tmp_path)
    assert ev.returncode == 0, ev.stderr
    assert f"return {last.eval_return:.6f}" in ev.stdout


def test_baselines_and_common_import_nothing_of_the_graph_agent():
    """The baselines share only graphrl.agents.common with the graph agent."""
    root = Path(__file__).resolve().parents[1] / "graphrl" / "agents"
    for path in [*(root / "baselines").rglob("*.py"), *(root / "common").rglob("*.py")]:
        for node in ast.walk(ast.parse(path.read_text())):
            names = ([a.name for a in node.names] if isinstance(node, ast.Import) else
                     [node.module or ""] if isinstance(node, ast.ImportFrom) else [])
            bad = [n for n in names if n == "graphrl.agents.graph"
                   or n.startswith("graphrl.agents.graph.")]
            assert not bad, f"{path} imports {bad}"
