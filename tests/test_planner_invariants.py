"""The planners' invariants on the graphs of real graph-agent runs (short ones).

`test_planning.py` checks the planners on random graphs; here they run inside the agent,
on the graphs it grows (puddle world and the arm, whose blocked moves delete edges), and
are checked through their public interface only:

* after every replan of an eager planner (V, C) every node is consistent: its value is its
  one-step lookahead, min(exit, min c + g(v)) (`best_successor`), and the values equal
  those of a planner built from scratch on the same graph and exits;
* every value line 13 reads from the lazy V^exp (`value_exp_at`), and every choice it
  makes from a sweep stopped once the choice is decided (`best_exp_option`), is what a
  planner built from scratch, swept to the end, gives.
"""

from __future__ import annotations

import numpy as np
import pytest

from graphrl.agents import make_agent
from graphrl.agents.graph.planners import GraphPlanners
from graphrl.agents.graph.planning import PrioritizedSweeping
from graphrl.app import config
from graphrl.app.main import build_run_task

# (task, training seconds): a few dozen episodes' worth of replans each
RUNS = [("puddle", 30.0), ("arm3", 30.0)]


@pytest.fixture
def recorded_planners(monkeypatch):
    """Every PrioritizedSweeping made from now on remembers its constructor's arguments."""
    plain_init = PrioritizedSweeping.__init__

    def init(self, *args, **kwargs):
        plain_init(self, *args, **kwargs)
        self.made_with = (args, kwargs)

    monkeypatch.setattr(PrioritizedSweeping, "__init__", init)


def from_scratch(planner: PrioritizedSweeping) -> PrioritizedSweeping:
    """An eager planner on the same graph (the same view of it) and exits, swept once."""
    args, kwargs = planner.made_with
    fresh = PrioritizedSweeping(*args, **{**kwargs, "lazy": False})
    fresh.reference = True  # not checked itself
    for node in range(planner.n_nodes):
        fresh.add_node()
        exit_cost = planner.exit_cost(node)
        if exit_cost is not None:
            fresh.set_exit(node, exit_cost)
    fresh.edges_changed(list(range(planner.n_nodes)))
    fresh.replan()
    return fresh


def train_briefly(compose_cfg, task_name: str, seconds: float) -> int:
    """A graph-agent run of `seconds` training time, without evaluations; its node count."""
    cfg = compose_cfg(f"task={task_name}")
    task = build_run_task(cfg, label=task_name)
    agent_rng, env_rng = np.random.default_rng(int(cfg.seed)).spawn(2)
    agent = make_agent(config.agent_params(cfg), task.prior, agent_rng)
    env = task.environment(env_rng)
    while agent.training_time < seconds:
        agent.train_episode(env, task.max_episode_time, seconds - agent.training_time)
    return agent.graph.n_nodes


@pytest.mark.parametrize(("task_name", "seconds"), RUNS)
def test_eager_planners_are_consistent_after_every_replan(recorded_planners, monkeypatch,
                                                          compose_cfg, task_name, seconds):
    checked = {"replans": 0, "nodes": 0}
    plain_replan = PrioritizedSweeping.replan

    def replan(self):
        pops = plain_replan(self)
        if not self.lazy and not getattr(self, "reference", False):
            g = self.costs().copy()
            lookahead = np.array([self.best_successor(u)[1] for u in range(self.n_nodes)])
            bad = np.flatnonzero(lookahead != g)
            assert not len(bad), (f"replan {checked['replans']}: node {bad[0]} has g "
                                  f"{g[bad[0]]}, lookahead {lookahead[bad[0]]}")
            np.testing.assert_array_equal(g, from_scratch(self).costs())
            checked["replans"] += 1
            checked["nodes"] = max(checked["nodes"], self.n_nodes)
        return pops

    monkeypatch.setattr(PrioritizedSweeping, "replan", replan)
    n_nodes = train_briefly(compose_cfg, task_name, seconds)
    assert checked["replans"] > 100 and checked["nodes"] == n_nodes > 20


@pytest.mark.parametrize(("task_name", "seconds"), RUNS)
def test_lazy_v_exp_reads_what_a_full_sweep_gives(recorded_planners, monkeypatch,
                                                  compose_cfg, task_name, seconds):
    reads = {"values": 0, "choices": 0}
    plain_values, plain_best = GraphPlanners.value_exp_at, GraphPlanners.best_exp_option

    def value_exp_at(self, nodes):
        got = plain_values(self, nodes)
        assert self.V_exp.lazy
        want = -from_scratch(self.V_exp).costs()[np.asarray(nodes, dtype=np.int64)]
        np.testing.assert_array_equal(got, want, err_msg=f"read {reads['values']}")
        reads["values"] += 1
        return got

    def best_exp_option(self, ends, ends_cost, item_value, moving):
        got = plain_best(self, ends, ends_cost, item_value, moving)
        settled = from_scratch(self.V_exp).costs()
        values = np.concatenate([-np.asarray(ends_cost, dtype=float)
                                 - settled[np.asarray(ends, dtype=np.int64)],
                                 np.asarray(item_value, dtype=float)])
        ok = np.flatnonzero(np.asarray(moving, dtype=bool) & np.isfinite(values))
        want = int(ok[np.argmax(values[ok])]) if len(ok) else None  # ties: the first
        assert got == want, f"choice {reads['choices']}: {got}, settled values give {want}"
        reads["choices"] += 1
        return got

    monkeypatch.setattr(GraphPlanners, "value_exp_at", value_exp_at)
    monkeypatch.setattr(GraphPlanners, "best_exp_option", best_exp_option)
    train_briefly(compose_cfg, task_name, seconds)
    assert reads["choices"] > 100
