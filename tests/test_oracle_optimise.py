"""The oracle's second method: continuous path optimisation, against known answers, and the
reference it gives is achievable (its replay reaches the goal in the true world)."""

from __future__ import annotations

import numpy as np
import pytest

import graphrl.oracle as oracle
from graphrl.app.main import build_run_task
from graphrl.oracle.optimise import optimise_path
from graphrl.oracle.path import segment_costs

LO, HI = np.zeros(2), np.ones(2)
START = np.array([0.1, 0.5])
GOAL, RADIUS = np.array([0.9, 0.5]), 0.05
WALL_LO, WALL_HI = np.array([0.45, 0.0]), np.array([0.55, 0.7])


def ones(p):
    return np.ones(len(np.atleast_2d(p)))


def goal_sd(p):
    return np.linalg.norm(np.atleast_2d(p) - GOAL, axis=1) - RADIUS


def wall_clearance(p):  # signed distance to the wall [0.45, 0.55] x [0, 0.7]
    p = np.atleast_2d(p)
    outside = np.linalg.norm(np.maximum(np.maximum(WALL_LO - p, p - WALL_HI), 0.0), axis=1)
    depth = np.min(np.minimum(p - WALL_LO, WALL_HI - p), axis=1)
    return np.where(depth > 0, -depth, outside)


def test_free_space_gives_the_straight_line_to_the_goal():
    # no obstacle, cost rate 1: the optimum is the straight line to the disk, |S-G| - r
    bent = np.array([START, [0.3, 0.9], [0.7, 0.1], GOAL])
    opt = optimise_path(bent, ones, None, goal_sd, LO, HI, 1.0, first_waypoints=8, rounds=1)
    assert opt.feasible
    assert opt.cost == pytest.approx(np.linalg.norm(GOAL - START) - RADIUS, abs=1e-6)
    # the waypoints lie on the segment from the start to the goal's centre
    assert np.max(np.abs(opt.waypoints[:, 1] - 0.5)) < 1e-4


@pytest.mark.slow
def test_around_a_wall_gives_the_taut_string():
    # shortest path: to the wall's top corners, across, then straight to the goal disk
    corner_a, corner_b = np.array([0.45, 0.7]), np.array([0.55, 0.7])
    exact = (np.linalg.norm(corner_a - START) + 0.1
             + np.linalg.norm(GOAL - corner_b) - RADIUS)
    over = np.array([START, [0.45, 0.8], [0.55, 0.8], GOAL])  # a feasible detour above
    opt = optimise_path(over, ones, wall_clearance, goal_sd, LO, HI, 1.0, margin=1e-3,
                        check_spacing=0.002, first_waypoints=12, rounds=2)
    # feasible at the world's resolution, the end in the goal, within the margin's detour
    blocked = lambda p: wall_clearance(p) <= 0  # noqa: E731
    w = opt.waypoints
    assert np.all(np.isfinite(segment_costs(w[:-1], w[1:], ones, blocked, 1.0, 1e-4)))
    assert goal_sd(w[-1:])[0] <= 0
    assert exact - 1e-9 <= opt.cost <= exact + 3e-3


def test_arm_free_space_gives_the_straight_joint_space_line(compose_cfg):
    # no obstacles and no stability cost (c = 1): the straight joint-space line to the
    # nearest goal configuration, at its length; a bent start path is pulled straight
    task = build_run_task(compose_cfg("task=arm3", "task.obstacles=[]",
                                      "task.stability_weight=0"), label="arm3")
    prior = task.prior
    assert task.clearance is None
    near = prior.goal.nearest_point(prior.start)
    bent = np.array([prior.start, (prior.start + near) / 2 + [0.3, -0.3, 0.3], near])
    opt = optimise_path(bent, task.cost_rate, task.clearance, prior.goal.signed_distance,
                        prior.lo, prior.hi, prior.v_max, first_waypoints=8, rounds=1)
    w = opt.waypoints
    line = (w[-1] - w[0]) / np.linalg.norm(w[-1] - w[0])
    off = (w - w[0]) - np.outer((w - w[0]) @ line, line)
    assert np.max(np.linalg.norm(off, axis=1)) < 1e-4           # a straight line
    assert opt.cost == pytest.approx(np.linalg.norm(w[-1] - w[0]), rel=1e-6)  # its length
    # at the joint-space distance to the goal: between V̂'s bound and the sampled goal
    lower = float(prior.goal.distance(prior.start))
    upper = float(prior.goal.sample_distance(prior.start))
    assert lower - 1e-9 <= opt.cost <= upper + 1e-9
    # and the true world's replay gives that cost
    assert oracle.replay(task, w) == pytest.approx(-opt.cost, rel=1e-5)


@pytest.mark.slow
def test_arm_reference_is_achievable(compose_cfg, monkeypatch):
    # coarse grids, no random-move refinement and one short optimisation round keep this
    # quick; the real oracle uses the task's grids, the refinement and two rounds
    monkeypatch.setattr(oracle, "REFINE_SPACINGS", ())
    monkeypatch.setattr(oracle, "OPTIMISE_FIRST_WAYPOINTS", 10)
    monkeypatch.setattr(oracle, "OPTIMISE_ROUNDS", 1)
    task = build_run_task(compose_cfg("task=arm3", "task.oracle_corridor=[0.04,0.02]"),
                          label="arm3")
    result = oracle.compute(task, resolutions=(61, 81))
    assert np.isfinite(result["optimised_return"])
    assert result["optimal_return"] == max(result["optimised_return"],
                                           result["refined_return"])
    # the path replayed by an agent's evaluation (rollout with the task's controller in a
    # fresh true world) reaches the goal with that return
    path = np.asarray(result["optimised_path"])
    env = task.environment(np.random.default_rng(1))
    out = oracle.rollout(oracle.WaypointPolicy(path), env, task.prior, task.max_episode_time)
    assert out.reached_goal
    assert out.ret == pytest.approx(result["optimised_return"], rel=1e-9)
    # better than fast marching on these coarse grids (the staircased passage)
    assert result["optimised_return"] > max(result["returns"])
    assert [r["spacing"] for r in result["corridor"]] == [0.04, 0.02]
    assert result["fmm_return"] == result["corridor"][-1]["return"]


@pytest.mark.slow
def test_short_arm_runs_from_the_gap_reach_the_goal(compose_cfg, monkeypatch, tmp_path):
    # the wrist in the gap and the tip at the top of the bar, on the optimal route (the
    # optimised path passes here after 0.89 of its 1.33 s): a short run finds the rest.
    # Three seeds, two must get there: one seed's run is chaotic in the last bits of its
    # floats (the BLAS of the machine), and a start 0.22 s earlier on the route reached the
    # goal in 1200 s on 4 of 6 seeds only, with first goals from 145 s to never. From
    # here 6 of 6 did, five in 20-100 s
    from graphrl.app.main import run_train

    monkeypatch.setattr(oracle, "REFINE_SPACINGS", ())  # a quick oracle: its value is
    monkeypatch.setattr(oracle, "OPTIMISE_FIRST_WAYPOINTS", 8)  # not what is tested here
    monkeypatch.setattr(oracle, "OPTIMISE_ROUNDS", 1)
    reached = []
    for seed in range(3):
        cfg = compose_cfg("task=arm3", "task.start=[0.809,1.682,0.473]",
                          "task.oracle_corridor=[]", "oracle.resolutions=[41,61]",
                          "train.max_training_time=1200", f"seed={seed}")
        summary = run_train(cfg, tmp_path / f"run{seed}")
        if summary.reached_goal:
            assert summary.final_return > -1.0  # the rest of the route costs about 0.45
        reached.append(summary.reached_goal)
    assert sum(reached) >= 2, reached
