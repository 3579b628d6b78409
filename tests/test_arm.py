"""The 3-link arm: kinematics, centre of mass, cost, collisions, contact, and V̂ by IK."""

from __future__ import annotations

import numpy as np
import pytest

from graphrl.app.main import build_run_task
from graphrl.oracle.fmm import grid_shape_for_resolution, interpolate, solve_time_to_goal
from graphrl.params import ConfigError
from graphrl.tasks.arm import (
    ArmBody,
    TipDisk,
    centre_of_mass,
    collides,
    joint_positions,
    segments_meet_rectangles,
    stability_cost_rate,
)

BODY = ArmBody((0.5, 0.5, 0.2), (0.2, 0.1, 0.05), 1.0)  # the paper's arm
HALF_PI = np.pi / 2


@pytest.fixture
def arm(compose_cfg):
    return build_run_task(compose_cfg("task=arm3"), label="arm3")


@pytest.mark.parametrize("q, expected", [
    ((0.0, 0.0, 0.0), [(0, 0), (0.5, 0), (1.0, 0), (1.2, 0)]),
    ((HALF_PI, -HALF_PI, 0.0), [(0, 0), (0, 0.5), (0.5, 0.5), (0.7, 0.5)]),
    ((0.0, HALF_PI, HALF_PI), [(0, 0), (0.5, 0), (0.5, 0.5), (0.3, 0.5)]),
    ((np.pi, 0.0, -HALF_PI), [(0, 0), (-0.5, 0), (-1.0, 0), (-1.0, 0.2)]),
])
def test_forward_kinematics(q, expected):
    np.testing.assert_allclose(joint_positions(np.array(q), BODY), expected, atol=1e-12)


def test_centre_of_mass_by_hand():
    # stretched along +x: link midpoints at 0.25, 0.75, 1.1; total mass 1.35
    np.testing.assert_allclose(centre_of_mass(np.zeros(3), BODY),
                               [(0.2 * 0.25 + 0.1 * 0.75 + 0.05 * 1.1) / 1.35, 0.0], atol=1e-12)
    # upper arm up, fore arm and hand to the right: midpoints (0, .25), (.25, .5), (.6, .5)
    m = centre_of_mass(np.array([HALF_PI, -HALF_PI, 0.0]), BODY)
    np.testing.assert_allclose(m, [(0.1 * 0.25 + 0.05 * 0.6) / 1.35,
                                   (0.2 * 0.25 + 0.1 * 0.5 + 0.05 * 0.5) / 1.35], atol=1e-12)


def test_stability_cost_rate():
    neutral, support = np.array([0.2, 0.1]), np.array([0.3, 0.15])
    # horizontal: |m_x| = 0.133 < 0.2, inside the neutral zone, cost 1
    assert stability_cost_rate(np.zeros(3), BODY, neutral, support, 10.0)[0] == pytest.approx(1.0)
    # vertical: m_y = 0.18 / 1.35 = 0.1333 > 0.1: 1 + 10 ((0.1333 - 0.1) / 0.05)^2
    up = stability_cost_rate(np.array([HALF_PI, 0, 0]), BODY, neutral, support, 10.0)[0]
    assert up == pytest.approx(1 + 10 * ((0.18 / 1.35 - 0.1) / 0.05) ** 2)


def test_segments_touch_cross_and_miss_each_obstacle(arm):
    cfg_obstacles = arm.make_world(np.random.default_rng(0)).obstacles
    for lo, hi in zip(cfg_obstacles.lo, cfg_obstacles.hi, strict=True):
        r_lo, r_hi = lo[None], hi[None]
        mid = (lo + hi) / 2
        below = np.array([mid[0], lo[1] - 0.1])
        cases = {
            "touches the bottom edge": (below, np.array([mid[0], lo[1]]), True),
            "touches a corner": (lo - 0.1, lo, True),
            "crosses": (below, np.array([mid[0], hi[1] + 0.1]), True),
            "lies inside": (mid - 0.001, mid + 0.001, True),
            "misses below": (below, np.array([hi[0] + 0.2, lo[1] - 0.01]), False),
            "misses beside, parallel": (np.array([hi[0] + 1e-6, lo[1]]),
                                        np.array([hi[0] + 1e-6, hi[1]]), False),
        }
        for name, (a, b, hit) in cases.items():
            got = segments_meet_rectangles(a, b, r_lo, r_hi)
            assert bool(got[0]) is hit, f"{name} at {lo.tolist()}-{hi.tolist()}"


def test_configurations_collide_by_any_link(arm):
    world = arm.make_world(np.random.default_rng(0))
    lo, hi = world.obstacles.lo, world.obstacles.hi
    assert not collides(arm.prior.start, BODY, lo, hi)
    for r_lo, r_hi in zip(lo, hi, strict=True):
        centre = (r_lo + r_hi) / 2
        aim = np.arctan2(centre[1], centre[0])
        if np.linalg.norm(centre) < BODY.reach:       # the stretched arm pierces it
            assert collides(np.array([aim, 0.0, 0.0]), BODY, lo, hi)
    # the tip just touching the top-right obstacle's lower edge counts as contact
    q1 = np.arcsin(0.63 / 1.2)
    assert collides(np.array([q1, 0.0, 0.0]), BODY, lo, hi)
    assert not collides(np.array([q1 - 1e-6, 0.0, 0.0]), BODY, lo, hi)


def test_arm_stops_at_contact(arm):
    """The true dynamics stops at the last free configuration and stays while time runs."""
    world = arm.make_world(np.random.default_rng(0))
    env_lo, env_hi = world.obstacles.lo, world.obstacles.hi
    start = np.array([0.2, 0.0, 0.0])              # stretched, below the top-right obstacle
    target = np.array([0.9, 0.0, 0.0])             # would sweep the arm through it
    world.start = start
    world.reset()
    tr = world.execute(arm.prior.controller, target)
    line = np.linspace(0.0, 1.0, 100001)[:, None] * (target - start) + start
    first = int(np.argmax(collides(line, BODY, env_lo, env_hi)))
    contact = line[first]
    assert not collides(tr.state, BODY, env_lo, env_hi)
    assert np.linalg.norm(tr.state - contact) <= 0.01
    np.testing.assert_allclose(np.cross(tr.state - start, target - start), 0.0, atol=1e-12)
    # blocked: the controller times out, and the time in contact is paid for
    planned = np.linalg.norm(target - start)
    assert tr.duration == pytest.approx(arm.prior.controller.timeout(planned))
    assert tr.reward <= -tr.duration


@pytest.mark.slow
def test_inverse_kinematics_value_is_optimistic(arm):
    """V̂ never promises less than the true cost to go: -V̂ <= oracle T at sampled states,
    and the IK distance is below the distance to a 4x denser IK sample of the goal."""
    prior = arm.prior
    rng = np.random.default_rng(3)
    shape = grid_shape_for_resolution(prior.lo, prior.hi, 81)
    T, axes = solve_time_to_goal(arm.cost_rate, prior.goal.signed_distance, prior.lo,
                                 prior.hi, shape, arm.blocked)
    states = rng.uniform(prior.lo, prior.hi, (400, 3))
    nearest = [tuple(int(np.argmin(np.abs(a - x))) for a, x in zip(axes, q, strict=True))
               for q in states]
    finite = [(q, interpolate(T, axes, q)) for q, i in zip(states, nearest, strict=True)
              if np.isfinite(T[i])]
    assert len(finite) > 50
    for q, t in finite:
        assert -prior.optimistic_value(q) <= t + 1e-9
    dense = TipDisk(prior.goal.center, prior.goal.radius, BODY, prior.lo, prior.hi,
                    n_circle=720, n_hand=2880)
    states = states[~prior.goal.contains(states)]
    estimate = prior.goal.distance(states)
    finer = dense.sample_distance(states)
    assert np.all(estimate <= finer + 1e-12)
    # ... and it is informative, not trivially 0: within the sample's covering radius
    assert np.median(finer - estimate) < 0.1


def test_goal_membership_and_nearest_goal_configuration(arm):
    goal = arm.prior.goal
    rng = np.random.default_rng(4)
    states = rng.uniform(arm.prior.lo, arm.prior.hi, (200, 3))
    states = states[~goal.contains(states)]
    near = goal.nearest_point(states, margin=0.01)
    assert np.all(goal.contains(near))
    tips = joint_positions(near, BODY)[:, -1]
    assert np.all(np.linalg.norm(tips - goal.center, axis=1) <= goal.radius - 0.01)


@pytest.mark.parametrize("override, fragment", [
    ("task.start=[2.08,0,0]", "inside an obstacle"),
    ("task.start=[0,3,0]", "outside the joint limits"),
    ("task.goal.center=[3,3]", "out of reach"),
    ("task.support=[0.1,0.05]", "must exceed"),
])
def test_bad_arm_config_names_the_value(compose_cfg, override, fragment):
    with pytest.raises(ConfigError, match=fragment):
        build_run_task(compose_cfg("task=arm3", override), label="arm3")


@pytest.mark.slow
def test_arm_run_end_to_end_and_figure_4(compose_cfg, tmp_path):
    from graphrl.analysis.graph_plots import write_graph_figure
    from graphrl.app.main import run_train

    cfg = compose_cfg("task=arm3",  # selects the arm-scaled graph agent and schedules
                      "train.max_training_time=60", "oracle.resolutions=[41,61]",
                      # the oracle is not what this test is about: no corridor grids
                      "task.oracle_corridor=[]")
    summary = run_train(cfg, tmp_path / "run")
    assert (tmp_path / "run" / "metrics.parquet").exists()
    assert summary.n_nodes > 10 and summary.training_time >= 60
    task = build_run_task(cfg, label="arm3")
    written = write_graph_figure(task, tmp_path / "run", tmp_path / "fig", "fig4")
    assert all(p.stat().st_size > 0 for p in written)
