"""The training/evaluation loop every agent shares."""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

import numpy as np
import pyarrow as pa

from graphrl import arrow
from graphrl.agents.common.idle import MAX_IDLE_STEPS, count_idle
from graphrl.params import at_least, positive
from graphrl.tasks.base import EnvironmentInterface, Prior
from graphrl.tasks.registry import Task

# episode time left below which a rollout stops: the durations summed so far carry
# rounding error, and a remainder this small would only buy a zero-length step
TIME_EPS = 1e-12


class Policy(Protocol):
    def reset(self) -> None: ...
    def act(self, state: np.ndarray) -> np.ndarray | None: ...


class Agent(Protocol):
    name: str
    training_time: float
    episode: int

    def train_episode(self, env: EnvironmentInterface, max_episode_time: float,
                      time_left: float) -> Any: ...
    def greedy_policy(self) -> Policy: ...
    def size(self) -> tuple[int, int]: ...
    def tables(self) -> dict[str, pa.Table]: ...


@dataclass(frozen=True)
class Budget:
    """A run's budget and evaluation (values and reasons: graphrl/conf/train.yaml, `train`)."""

    max_training_time: float  # seconds of agent movement during training
    max_episodes: int
    eval_every: int  # episodes between evaluations of the greedy policy
    # rollouts per evaluation: under noise a return is a random variable, so it is averaged
    eval_rollouts: int
    # also evaluate after each episode that takes training time past the next multiple of
    # this many seconds (None: episodes only). Agents whose episodes last 2 s and 30 s are
    # then evaluated at the same training times, so "first goal" means the same for both.
    eval_every_time: float | None

    def __post_init__(self) -> None:
        positive(self, "max_training_time")
        for key in ("max_episodes", "eval_every", "eval_rollouts"):
            at_least(self, key, 1)
        if self.eval_every_time is not None:
            positive(self, "eval_every_time")

    def evaluate_now(self, episode: int, training_time: float, last_eval_time: float) -> bool:
        """Whether the episode just ended is followed by an evaluation (besides the last)."""
        if episode % self.eval_every == 0:
            return True
        step = self.eval_every_time
        return step is not None and training_time // step > last_eval_time // step


@dataclass
class Rollout:
    ret: float
    reached_goal: bool
    duration: float
    states: list[np.ndarray] = field(default_factory=list)
    rewards: list[float] = field(default_factory=list)
    times: list[float] = field(default_factory=list)

    def table(self) -> pa.Table:
        states = np.asarray(self.states)
        cols = {"step": np.arange(len(states), dtype=np.int64)}
        for k in range(states.shape[1]):
            cols[f"x{k}"] = states[:, k]
        cols["reward"] = np.asarray([0.0, *self.rewards])
        cols["time"] = np.asarray([0.0, *self.times])
        return arrow.table(cols)


def rollout(policy: Policy, env: EnvironmentInterface, prior: Prior,
            max_episode_time: float) -> Rollout:
    """Run a policy from the start without learning; a policy with no path waits it out."""
    state = env.reset()
    policy.reset()
    out = Rollout(0.0, False, 0.0, states=[state])
    idle = 0  # consecutive steps that did not move (already within δ of the target)
    while not bool(prior.in_goal(state)) and out.duration < max_episode_time - TIME_EPS:
        remaining = max_episode_time - out.duration
        target = policy.act(state)
        tr = env.wait(remaining) if target is None else env.execute(
            prior.controller, target, time_limit=remaining)
        idle = count_idle(idle, tr.duration)
        if idle > MAX_IDLE_STEPS:  # the policy keeps choosing where it already is: stuck
            tr = env.wait(remaining)
        out.ret += tr.reward
        out.duration += tr.duration
        state = tr.state
        out.states.append(state)
        out.rewards.append(tr.reward)
        out.times.append(out.duration)
    out.reached_goal = bool(prior.in_goal(state))
    return out


@dataclass
class RunResult:
    rows: list[dict]
    final: Rollout
    agent: Agent


def train(task: Task, agent: Agent, budget: Budget, seed: int, rng: np.random.Generator,
          optimal_return: float, agent_label: str,
          on_eval: Callable[[dict], None] | None = None,
          on_episode: Callable[[], None] | None = None,
          snapshot_times: Sequence[float] = (),
          on_snapshot: Callable[[str, Rollout], None] | None = None) -> RunResult:
    """Train until the budget is spent, evaluating the greedy policy every few episodes.

    `on_snapshot(label, best_path)` is called once training time passes each of
    `snapshot_times` ("t<seconds>") and at the first evaluation that reaches the goal
    ("first_goal").
    """
    env_rng, eval_rng = rng.spawn(2)
    env = task.environment(env_rng)
    eval_env = task.environment(eval_rng)
    # snapshots roll out on their own generator, so taking them changes no other draw
    snap_env = task.environment(rng.spawn(1)[0])
    pending = sorted(float(t) for t in snapshot_times)
    first_goal_seen = False
    wall0 = time.perf_counter()
    rows: list[dict] = []

    def snapshot(label: str, path: Rollout | None = None) -> None:
        if on_snapshot is not None:
            if path is None:
                path = rollout(agent.greedy_policy(), snap_env, task.prior, task.max_episode_time)
            on_snapshot(label, path)

    def evaluate() -> Rollout:
        policy = agent.greedy_policy()
        results = [rollout(policy, eval_env, task.prior, task.max_episode_time)
                   for _ in range(budget.eval_rollouts)]
        n_nodes, n_edges = agent.size()
        reached = [r.reached_goal for r in results]
        row = {"task": task.name, "agent": agent_label, "seed": seed,
               "episode": agent.episode, "training_time": agent.training_time,
               "eval_return": float(np.mean([r.ret for r in results])),
               "eval_reached_goal": all(reached), "optimal_return": optimal_return,
               "n_nodes": n_nodes, "n_edges": n_edges,
               "wall_time": time.perf_counter() - wall0,
               "eval_rollouts": len(results), "eval_goal_fraction": float(np.mean(reached))}
        result = results[0]
        rows.append(row)
        if on_eval is not None:
            on_eval(row)
        nonlocal first_goal_seen
        if row["eval_reached_goal"] and not first_goal_seen:
            first_goal_seen = True
            snapshot("first_goal", result)
        return result

    final = evaluate()
    while agent.episode < budget.max_episodes and agent.training_time < budget.max_training_time:
        agent.train_episode(env, task.max_episode_time,
                            budget.max_training_time - agent.training_time)
        if on_episode is not None:
            on_episode()
        while pending and agent.training_time >= pending[0]:
            snapshot(f"t{pending.pop(0):g}")
        done = (agent.episode >= budget.max_episodes
                or agent.training_time >= budget.max_training_time)
        last = rows[-1]["training_time"]
        if done or budget.evaluate_now(agent.episode, agent.training_time, last):
            final = evaluate()
    return RunResult(rows, final, agent)
