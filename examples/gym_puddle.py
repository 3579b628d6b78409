"""A Gymnasium agent loop on graphrl's puddle world, scored by graphrl's evaluation and oracle.

    pip install 'graphrl[gym]'
    python examples/gym_puddle.py            # about 10 s, plus the oracle once (cached)

The agent knows only what Gymnasium gives it: observations, rewards and the action box. It
is the cross-entropy method over a two-waypoint policy (head at full speed for waypoint 1,
then waypoint 2, then keep going the same way), learned from episode returns. Its final
policy is then scored as graphrl scores its own agents: the greedy return, whether it
reaches the goal, and the gap to the oracle's optimal return.
"""

from __future__ import annotations

import argparse

import gymnasium as gym
import numpy as np

import graphrl.gym  # registers graphrl/PuddleWorld-v0, graphrl/PuddleMaze-v0, graphrl/Arm3-v0


def waypoint_policy(theta: np.ndarray, v_max: float):
    """obs -> velocity: full speed towards waypoint 1, then 2, then onwards."""
    points = theta.reshape(-1, 2)
    state = {"k": 0, "last": np.zeros(2)}

    def act(obs: np.ndarray) -> np.ndarray:
        while state["k"] < len(points) and np.linalg.norm(points[state["k"]] - obs) < 0.03:
            state["k"] += 1
        if state["k"] < len(points):
            aim = points[state["k"]] - obs
            state["last"] = aim / max(np.linalg.norm(aim), 1e-12)
        return v_max * state["last"]

    return act


def episode_return(env: gym.Env, policy, seed: int | None = None) -> float:
    obs, _ = env.reset(seed=seed)
    total, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(policy(obs))
        total += reward
        done = terminated or truncated
    return total


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--env", default="graphrl/PuddleWorld-v0")
    parser.add_argument("--iterations", type=int, default=15)
    parser.add_argument("--population", type=int, default=20)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--oracle-grids", type=int, nargs="+", default=None,
                        help="the oracle's grids (default: the task's own, cached)")
    args = parser.parse_args()

    env = gym.make(args.env)
    v_max = float(env.unwrapped.v_max)
    rng = np.random.default_rng(args.seed)
    mean, std = np.full(4, 0.5), np.full(4, 0.3)
    n_elite = max(2, args.population // 5)
    for it in range(args.iterations):  # the Gymnasium agent loop: CEM on episode returns
        thetas = np.clip(rng.normal(mean, std, size=(args.population, 4)), 0.0, 1.0)
        returns = np.array([episode_return(env, waypoint_policy(t, v_max), args.seed)
                            for t in thetas])
        elite = thetas[np.argsort(returns)[-n_elite:]]
        mean, std = elite.mean(axis=0), elite.std(axis=0) + 0.01
        print(f"iteration {it + 1:2d}: best return {returns.max():8.4f}, "
              f"mean {returns.mean():9.4f}")

    row = graphrl.gym.score(env, waypoint_policy(mean, v_max), seed=args.seed,
                            resolutions=tuple(args.oracle_grids or ()) or None)
    gap = "goal not reached" if row["gap_percent"] is None else \
        f"goal reached; gap {row['gap_percent']:.2f} %"
    print(f"greedy return {row['eval_return']:.4f}; oracle optimum "
          f"{row['optimal_return']:.4f}; {gap}")


if __name__ == "__main__":
    main()
