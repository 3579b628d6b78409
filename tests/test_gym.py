"""The Gymnasium environments (graphrl.gym): registration, check_env, the step's contract."""

import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

from gymnasium.utils.env_checker import check_env  # noqa: E402

import graphrl.gym  # noqa: E402  (registers the environments)


@pytest.mark.parametrize("env_id", sorted(graphrl.gym.ENVIRONMENTS))
def test_check_env_passes(env_id):
    env = gym.make(env_id)
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no warning from the checker either
        check_env(env.unwrapped)


def test_step_holds_the_velocity_for_one_interval():
    env = gym.make("graphrl/PuddleWorld-v0", penalty=0.0, puddles=[])
    obs, info = env.reset(seed=0)
    np.testing.assert_array_equal(obs, [0.25, 0.6])
    obs, reward, terminated, truncated, info = env.step(np.array([1.0, 0.0]))
    np.testing.assert_allclose(obs, [0.30, 0.6], atol=1e-12)
    assert info["duration"] == pytest.approx(0.05)
    assert reward == pytest.approx(-0.05)  # cost rate 1 outside puddles
    assert not terminated and not truncated
    # clipped to the norm v_max: (1, 1) moves 0.05 along the diagonal
    obs2, *_ = env.step(np.array([5.0, 5.0]))
    assert np.linalg.norm(obs2 - obs) == pytest.approx(0.05)


def test_terminated_at_the_goal_truncated_at_max_episode_time():
    env = gym.make("graphrl/PuddleWorld-v0", control_interval=0.5)
    env.reset(seed=0)
    total, steps = 0.0, 0
    while True:
        _, reward, terminated, truncated, info = env.step(np.array([0.0, 0.0]))
        total, steps = total + reward, steps + 1
        if terminated or truncated:
            break
    assert truncated and not terminated and steps == 40  # 20 s in 0.5 s steps
    assert info["time"] == pytest.approx(20.0) and total == pytest.approx(-20.0)
    env.reset()
    for _ in range(100):  # straight to the goal x + y >= 1.9, past the puddles' end
        _, _, terminated, truncated, _ = env.step(np.array([0.6, 0.8]))
        if terminated or truncated:
            break
    assert terminated and not truncated


def test_layout_by_keywords_and_bad_keyword():
    env = gym.make("graphrl/PuddleMaze-v0", start=[0.2, 0.1],
                   goal={"kind": "box", "lo": [0.8, 0.8], "hi": [1.0, 1.0]})
    obs, _ = env.reset(seed=0)
    np.testing.assert_array_equal(obs, [0.2, 0.1])
    with pytest.raises(ValueError, match="penalty"):
        gym.make("graphrl/PuddleWorld-v0", penalty=-1.0)
    with pytest.raises(ValueError, match="wall"):
        gym.make("graphrl/PuddleWorld-v0", wall=3)
    # an episode shorter than the straight line to the goal at v_max
    with pytest.raises(ValueError, match=r"max_episode_time=0.1 is below the optimal path"):
        gym.make("graphrl/PuddleWorld-v0", max_episode_time=0.1)


def test_seeding_the_noise():
    def run(seed):
        env = gym.make("graphrl/PuddleWorld-v0", velocity_noise=0.1)
        env.reset(seed=seed)
        return [env.step(np.array([1.0, 0.0]))[0] for _ in range(5)]

    np.testing.assert_array_equal(run(3), run(3))
    assert not np.array_equal(run(3), run(4))


def test_score_against_the_oracle(tmp_path):
    env = gym.make("graphrl/PuddleWorld-v0", puddles=[], penalty=0.0)
    corner = np.array([0.9, 1.0])  # the nearest goal point the box's top wall lets through

    def policy(obs):
        aim = corner + 1e-3 - obs
        return aim / np.linalg.norm(aim)

    row = graphrl.gym.score(env, policy, cache_dir=tmp_path, resolutions=(201, 401))
    assert row["eval_reached_goal"] and row["eval_rollouts"] == 1
    # no puddles: the optimum is the straight line to that corner
    best = -float(np.linalg.norm(corner - [0.25, 0.6]))
    assert row["optimal_return"] == pytest.approx(best, rel=2e-3)
    assert row["eval_return"] == pytest.approx(best, abs=0.06)  # whole 0.05 s steps
    assert row["gap_percent"] == pytest.approx(
        100 * (row["optimal_return"] - row["eval_return"]) / abs(row["optimal_return"]))


@pytest.mark.slow
def test_example_agent_loop_runs_and_is_scored(tmp_path):
    import subprocess
    import sys
    from pathlib import Path

    example = Path(__file__).resolve().parent.parent / "examples" / "gym_puddle.py"
    proc = subprocess.run([sys.executable, str(example), "--iterations", "3", "--population",
                           "6", "--oracle-grids", "101", "201"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr
    last = proc.stdout.strip().splitlines()[-1]
    assert last.startswith("greedy return") and "oracle optimum -1.21" in last, last


# ---- pictures (render_mode); only rgb_array in CI, on the Agg canvas


@pytest.mark.parametrize("env_id", sorted(graphrl.gym.ENVIRONMENTS))
def test_rgb_array_is_a_picture_that_follows_the_agent(env_id):
    env = gym.make(env_id, render_mode="rgb_array")
    assert graphrl.gym.GraphrlEnv.metadata["render_modes"] == ["human", "rgb_array"]
    assert "rgb_array" in env.metadata["render_modes"]  # human only where a display is
    assert env.metadata["render_fps"] == pytest.approx(20.0)  # 1 / the 0.05 s interval
    env.reset(seed=0)
    before = env.render()
    assert before.dtype == np.uint8 and before.ndim == 3 and before.shape[2] == 3
    assert before.shape[:2] == (400, 400) and before.std() > 0  # not a blank image
    env.step(np.full(env.action_space.shape, env.unwrapped.v_max / 2))
    after = env.render()
    assert after.shape == before.shape and np.any(after != before)
    env.reset()  # the trajectory starts again
    np.testing.assert_array_equal(env.render(), before)
    env.close()


def test_check_env_passes_with_rgb_array():
    env = gym.make("graphrl/PuddleMaze-v0", render_mode="rgb_array")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)


def test_render_modes_refused_in_one_line(monkeypatch):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # gymnasium's own warning about the mode first
        with pytest.raises(ValueError, match="render_mode='ansi' is not one of"):
            gym.make("graphrl/PuddleWorld-v0", render_mode="ansi")
    monkeypatch.setattr("sys.platform", "linux")
    monkeypatch.delenv("DISPLAY", raising=False)
    monkeypatch.delenv("WAYLAND_DISPLAY", raising=False)
    with pytest.raises(RuntimeError, match="needs a display.*render_mode='rgb_array'"):
        gym.make("graphrl/PuddleWorld-v0", render_mode="human")
    assert gym.make("graphrl/PuddleWorld-v0").metadata["render_modes"] == ["rgb_array"]


def test_no_render_mode_draws_nothing():
    env = gym.make("graphrl/PuddleWorld-v0")
    env.reset(seed=0)
    assert env.unwrapped.render_mode is None and env.unwrapped._picture is None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        assert env.unwrapped.render() is None
