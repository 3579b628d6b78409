"""The puddle_maze layout meets the spec's conditions (checked with the oracle)."""

from __future__ import annotations

import numpy as np

from graphrl import oracle
from graphrl.app.main import build_run_task
from graphrl.tasks.puddle import segment_distance


def test_maze_layout_conditions(compose_cfg):
    cfg = compose_cfg("task=puddle_maze")
    task = build_run_task(cfg, label="puddle_maze")
    spec = cfg.task
    assert len(spec.puddles) >= 5
    start, goal = task.prior.start, task.prior.goal
    assert np.all(start < 0.2)                                 # near the lower-left corner
    assert np.all(np.asarray(goal.center) > 0.8) and goal.radius <= 0.1  # small, upper right
    # the straight start-goal segment crosses at least two puddles
    seg = np.linspace(start, goal.center, 2000)
    crossed = sum(bool(np.any(segment_distance(seg, np.asarray(p.a), np.asarray(p.b)) < p.radius))
                  for p in spec.puddles)
    assert crossed >= 2
    # the optimal route costs at least 1.5 x the straight-line time ...
    result = oracle.compute(task, resolutions=(201, 401))
    straight = float(goal.distance(start)) / task.prior.v_max
    assert -result["optimal_return"] >= 1.5 * straight
    # ... and winds between the puddles: far cheaper than crossing them
    crossing = float(np.mean(task.cost_rate(seg))) * float(np.linalg.norm(goal.center - start))
    assert -result["optimal_return"] < 0.8 * crossing
