"""graphrl's tasks as Gymnasium environments (`pip install graphrl[gym]`).

    import gymnasium as gym
    import graphrl.gym  # registers the environments below

    env = gym.make("graphrl/PuddleWorld-v0")                      # the classic puddle world
    env = gym.make("graphrl/PuddleWorld-v0", penalty=200.0,        # any layout by keywords:
                   goal={"kind": "disk", "center": [0.9, 0.9], "radius": 0.05})
    env = gym.make("graphrl/PuddleMaze-v0")                       # the maze (Figs. 2, 3)
    env = gym.make("graphrl/Arm3-v0", control_interval=0.1)        # the 3-link arm (Figs. 4, 5)

Keyword arguments are the keys of the task's preset (graphrl/conf/task/*.yaml: `start`,
`goal`, `puddles`, `penalty`, ... for the puddle tasks; `obstacles`, `link_lengths`, ... for
the arm); each replaces the preset's value. Besides those: `control_interval` (seconds an
action is held; default the `straight` controller preset's `interval`) and `velocity_noise`
(the noise variant's relative velocity noise; default 0).

- observation: the state (`Box(lo, hi)`, float64): the position, or the arm's joint angles;
- action: the velocity (`Box(-v_max, v_max)`), clipped to the norm `v_max`, held for one
  control interval (the last interval is shortened to end at `max_episode_time`);
- reward: minus the cost integral over the interval (the same reward graphrl's agents get);
- terminated: the state is in the goal; truncated: `max_episode_time` has elapsed;
- info["duration"]: the seconds the step took; info["time"]: since the reset;
- render_mode="rgb_array": `render()` returns a 400x400x3 uint8 picture of the world (the
  puddles by depth, or the arm's obstacles), the goal, the trajectory since the reset and
  the agent (the arm: its links); "human": the same in a matplotlib window (where there is
  a display; else the constructor says so in one line).

The environment drives the hidden world only through graphrl's `EnvironmentInterface`
(reset, execute, wait), like graphrl's own agents; a Gymnasium agent sees observations and
rewards only. `optimal_return` (graphrl's oracle, the only code that reads the hidden world)
and `evaluate` score a Gymnasium policy the way graphrl scores its agents.
Seeding follows Gymnasium: `reset(seed=...)` seeds the velocity noise (the start is fixed).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import gymnasium
import numpy as np
import yaml
from gymnasium import spaces

from graphrl.params import ConfigError, build
from graphrl.reachable import check_episode_time
from graphrl.tasks.base import (
    ControllerParams,
    EnvironmentInterface,
    StraightLineController,
    VariantParams,
    vector_norm,
)
from graphrl.tasks.registry import TASKS, Task, build_task

CONF_DIR = Path(__file__).resolve().parent / "conf"  # the presets (package data)

# Gymnasium id -> the task preset it starts from (graphrl/conf/task/<preset>.yaml)
ENVIRONMENTS = {
    "graphrl/PuddleWorld-v0": "puddle",
    "graphrl/PuddleMaze-v0": "puddle_maze",
    "graphrl/Arm3-v0": "arm3",
}
# keywords that are not task keys
_OWN_KEYS = ("control_interval", "velocity_noise", "render_mode")


def _preset(group: str, name: str) -> dict[str, Any]:
    """A preset's values (its YAML without Hydra's `defaults` list)."""
    values = yaml.safe_load((CONF_DIR / group / f"{name}.yaml").read_text())
    values.pop("defaults", None)
    return values


def task_config(preset: str, **kwargs: Any) -> dict[str, Any]:
    """The task keys of `preset` with the keyword arguments' values in place."""
    values = _preset("task", preset)
    values.update({k: v for k, v in kwargs.items() if k not in _OWN_KEYS})
    return values


def make_task(preset: str, **kwargs: Any) -> Task:
    """The graphrl task a Gymnasium environment runs (hidden world included: for the
    oracle). Raises `graphrl.params.ConfigError` (a ValueError) naming a bad keyword."""
    values = task_config(preset, **kwargs)
    kind = values.get("kind", "arm3" if "obstacles" in values else "puddle")
    if kind not in TASKS:
        raise ConfigError("kind", f"={kind!r} is not one of: {', '.join(TASKS)}")
    params = build(TASKS[kind].params, values, "")
    controller = _preset("controller", "straight")
    controller["delta"] = params.controller_delta  # the preset interpolates the task's
    if kwargs.get("control_interval") is not None:
        controller["interval"] = kwargs["control_interval"]
    controller = build(ControllerParams, controller, "control_interval")
    variant = VariantParams(name="none", velocity_noise=float(kwargs.get("velocity_noise", 0.0)),
                            known_goal=True)
    task = build_task(params, controller, variant, preset)
    # an episode too short for any path to the goal would score nothing: refused, as in
    # `graphrl train`
    check_episode_time(task, variant.velocity_noise)
    return task


class GraphrlEnv(gymnasium.Env):
    """A graphrl task as a Gymnasium environment (see the module's docstring)."""

    # render_fps: the default control interval's (0.05 s); an instance says its own
    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 20}

    def __init__(self, preset: str = "puddle", render_mode: str | None = None,
                 **kwargs: Any) -> None:
        task = make_task(preset, **kwargs)
        prior = task.prior
        make_world = task.make_world
        # only what an agent may know, and a door to the hidden world: nothing else is kept
        self._environment: Callable[[np.random.Generator], EnvironmentInterface] = (
            lambda rng: EnvironmentInterface(make_world(rng)))
        self._start = np.array(prior.start, dtype=float)
        self._in_goal = prior.in_goal
        self.v_max = float(prior.v_max)
        self.control_interval = float(prior.controller.interval)
        self.max_episode_time = float(task.max_episode_time)
        self.observation_space = spaces.Box(np.asarray(prior.lo, dtype=np.float64),
                                            np.asarray(prior.hi, dtype=np.float64),
                                            dtype=np.float64)
        d = len(self._start)
        self.action_space = spaces.Box(-self.v_max, self.v_max, shape=(d,), dtype=np.float64)
        self._env: EnvironmentInterface | None = None
        self._state = self._start.copy()
        self._time = 0.0
        self._trail = [self._state.copy()]  # the states since the reset, for pictures
        # the modes it can render here: no window without a display (so check_env, which
        # tries every mode, passes on a headless machine)
        from graphrl.gym_render import has_display

        modes = [m for m in self.metadata["render_modes"] if m != "human" or has_display()]
        self.metadata = {"render_modes": modes, "render_fps": 1.0 / self.control_interval}
        self._set_render_mode(render_mode, task)

    def _set_render_mode(self, render_mode: str | None, task: Task) -> None:
        """Pictures draw the hidden task (the puddles, the obstacles): presentation only,
        the world is still stepped through EnvironmentInterface alone."""
        self.render_mode, self._picture, self._window = render_mode, None, None
        if render_mode is None:
            return  # nothing is drawn, matplotlib not even imported
        from graphrl import gym_render

        if render_mode == "human" and not gym_render.has_display():
            raise RuntimeError("render_mode='human' needs a display and there is none "
                               "(DISPLAY and WAYLAND_DISPLAY are unset): use "
                               "render_mode='rgb_array'")
        if render_mode not in type(self).metadata["render_modes"]:
            raise ValueError(f"render_mode={render_mode!r} is not one of: "
                             f"{', '.join(type(self).metadata['render_modes'])} (or None)")
        self._picture = gym_render.WorldPicture(task)
        if render_mode == "human":
            self._window = gym_render.Window(self.metadata["render_fps"])

    def reset(self, *, seed: int | None = None,
              options: Mapping[str, Any] | None = None) -> tuple[np.ndarray, dict]:
        super().reset(seed=seed)
        if self._env is None or seed is not None:
            self._env = self._environment(self.np_random)  # the world's noise: np_random
        self._state = np.asarray(self._env.reset(), dtype=np.float64)
        self._time = 0.0
        self._trail = [self._state.copy()]
        if self.render_mode == "human":
            self.render()
        return self._state.copy(), {}

    def clip(self, action: Any) -> np.ndarray:
        """The velocity an action commands: in the action box, and of norm at most v_max."""
        u = np.asarray(action, dtype=np.float64).reshape(self.action_space.shape)
        if not np.all(np.isfinite(u)):
            raise ValueError(f"action {u.tolist()} is not finite")
        u = np.clip(u, -self.v_max, self.v_max)
        speed = vector_norm(u)
        return u * (self.v_max / speed) if speed > self.v_max else u

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict]:
        if self._env is None:
            raise RuntimeError("call reset() before step()")
        u = self.clip(action)
        dt = min(self.control_interval, self.max_episode_time - self._time)
        speed = vector_norm(u)
        tr = None
        if speed > 0.0 and dt > 0.0:
            # hold u for dt: a straight line at speed |u| to x + u dt, stopped after dt
            controller = StraightLineController(v_max=speed, delta=0.0, feedback=False,
                                                interval=dt, timeout_factor=1.0,
                                                timeout_extra=0.0)
            tr = self._env.execute(controller, self._state + u * dt, time_limit=dt)
        if tr is None or tr.duration == 0.0:  # standing still (or a step below rounding)
            tr = self._env.wait(dt)
        self._state = np.asarray(tr.state, dtype=np.float64)
        self._time += tr.duration
        terminated = bool(self._in_goal(self._state))
        truncated = not terminated and self._time >= self.max_episode_time - 1e-12
        info = {"duration": float(tr.duration), "time": self._time}
        self._trail.append(self._state.copy())
        if self.render_mode == "human":
            self.render()
        return self._state.copy(), float(tr.reward), terminated, truncated, info

    def render(self) -> np.ndarray | None:
        """rgb_array: an HxWx3 uint8 picture of the world, the trajectory since the reset
        and the agent (the arm: its links); human: the same in a window."""
        if self._picture is None:
            gymnasium.logger.warn("render() without a render_mode: make the environment "
                                  "with render_mode='rgb_array' or 'human'")
            return None
        rgb = self._picture.rgb(self._trail)
        if self._window is not None:
            self._window.show(rgb)
            return None
        return rgb

    def close(self) -> None:
        if self._window is not None:
            self._window.close()
        super().close()


def _spec_of(env: gymnasium.Env) -> tuple[str, dict[str, Any]]:
    spec = env.spec if env.spec is not None else env.unwrapped.spec
    if spec is None or spec.id not in ENVIRONMENTS:
        raise ValueError("not an environment made by gymnasium.make('graphrl/...')")
    kwargs = {k: v for k, v in (spec.kwargs or {}).items() if k != "preset"}
    return ENVIRONMENTS[spec.id], kwargs


def optimal_return(env: gymnasium.Env, cache_dir: str | Path = "outputs/.cache/oracle",
                   resolutions: tuple[int, ...] | None = None) -> float:
    """The optimal return of the environment's task by graphrl's oracle (cached; the cache
    is the one `graphrl train` and `graphrl oracle` use, relative to the current directory).
    Only the oracle reads the hidden world; it is rebuilt from the environment's spec."""
    from graphrl import oracle

    preset, kwargs = _spec_of(env)
    task = make_task(preset, **kwargs)
    values = task_config(preset, **kwargs)
    spec = {"task": {k: v for k, v in values.items() if k not in ("kind", "oracle_grids")},
            "velocity_noise": float(kwargs.get("velocity_noise", 0.0))}
    grids = tuple(resolutions or task.oracle_resolutions)
    return float(oracle.cached(task, spec, Path(cache_dir), grids)["optimal_return"])


def evaluate(env: gymnasium.Env, policy: Callable[[np.ndarray], Any], rollouts: int = 1,
             seed: int | None = None) -> dict[str, Any]:
    """graphrl's evaluation of a policy (observation -> action): `rollouts` episodes from
    the start, as the columns of a graphrl run's metrics (`eval_return`: their mean,
    `eval_reached_goal`: all reached it, `eval_goal_fraction`, `eval_rollouts`)."""
    returns, reached = [], []
    for k in range(rollouts):
        obs, _ = env.reset(seed=seed if k == 0 else None)
        total, terminated, truncated = 0.0, False, False
        while not (terminated or truncated):
            obs, reward, terminated, truncated, _ = env.step(policy(obs))
            total += reward
        returns.append(total)
        reached.append(bool(terminated))
    return {"eval_return": float(np.mean(returns)), "eval_reached_goal": all(reached),
            "eval_goal_fraction": float(np.mean(reached)), "eval_rollouts": rollouts}


def score(env: gymnasium.Env, policy: Callable[[np.ndarray], Any], rollouts: int = 1,
          seed: int | None = None, **oracle_kwargs: Any) -> dict[str, Any]:
    """`evaluate` plus the oracle's `optimal_return` and the gap to it in % (graphrl's
    `gap_percent`: how much worse than the optimum, in % of its magnitude); the gap is None
    unless every rollout reached the goal (a return cut off by the time limit is none)."""
    row = evaluate(env, policy, rollouts, seed)
    best = optimal_return(env, **oracle_kwargs)
    gap = (100.0 * (best - row["eval_return"]) / abs(best) if row["eval_reached_goal"]
           else None)
    return row | {"optimal_return": best, "gap_percent": gap}


def register() -> None:
    for env_id, preset in ENVIRONMENTS.items():
        if env_id not in gymnasium.registry:
            gymnasium.register(id=env_id, entry_point="graphrl.gym:GraphrlEnv",
                               kwargs={"preset": preset}, disable_env_checker=False)


register()
