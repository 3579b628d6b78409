"""The compiled environment kernels give the numpy reference's floats bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from graphrl.tasks.base import HiddenEnvironment
from graphrl.tasks.kernels import pairwise_sum
from graphrl.tasks.puddle import Puddle, PuddleWorld


def _world(combine: str, puddles: tuple[Puddle, ...]) -> PuddleWorld:
    return PuddleWorld(start=np.array([0.25, 0.6]), rng=np.random.default_rng(0),
                       lo=np.zeros(2), hi=np.ones(2), puddles=puddles, penalty=400.0,
                       combine=combine)


CLASSIC = (Puddle(np.array([0.10, 0.75]), np.array([0.45, 0.75]), 0.1),
           Puddle(np.array([0.45, 0.40]), np.array([0.45, 0.80]), 0.1))
SLANTED = (Puddle(np.array([0.2, 0.3]), np.array([0.7, 0.55]), 0.15),
           Puddle(np.array([0.6, 0.6]), np.array([0.6, 0.6]), 0.2),  # a disk (a = b)
           Puddle(np.array([0.1, 0.9]), np.array([0.8, 0.2]), 0.05))


@pytest.mark.parametrize("combine", ["max", "sum"])
@pytest.mark.parametrize("puddles", [CLASSIC, SLANTED, ()])
def test_puddle_hold_is_bit_identical(combine: str, puddles: tuple[Puddle, ...]) -> None:
    rng = np.random.default_rng(1)
    fast, ref = _world(combine, puddles), _world(combine, puddles)
    for _ in range(500):
        x = rng.uniform(-0.05, 1.05, 2).clip(0, 1)
        u = rng.normal(size=2) * rng.choice([0.0, 0.3, 1.0, 2.5])
        dt = float(rng.choice([0.05, rng.uniform(1e-4, 0.05), rng.uniform(0.05, 0.3)]))
        fast.state, ref.state = x.copy(), x.copy()
        r_fast = fast.hold(u, dt)
        r_ref = HiddenEnvironment.hold(ref, u, dt)
        assert r_fast == r_ref
        assert np.array_equal(fast.state, ref.state)


def test_pairwise_sum_is_numpy_sum() -> None:
    rng = np.random.default_rng(2)
    for _ in range(3000):
        a = rng.uniform(1, 400, int(rng.integers(1, 3000))) * rng.choice([1, 1e-3, 1e5])
        assert pairwise_sum(a, 0, len(a)) == np.sum(a)


def test_norm_helpers_are_numpy_norms() -> None:
    from graphrl.tasks.base import row_norms, vector_norm

    rng = np.random.default_rng(3)
    for d in (2, 3):
        for v in rng.normal(size=(20000, d)) * rng.uniform(0, 5, size=(20000, 1)):
            assert vector_norm(v) == np.linalg.norm(v)
            assert row_norms(v) == np.linalg.norm(v, axis=-1)
        # rows of points (the compiled path in 2-D), strided ones and extreme values too
        pts = rng.normal(size=(5000, d)) * rng.choice([1e-200, 1e-5, 1.0, 1e150, 1e200],
                                                      size=(5000, 1))
        pts[::97] = np.inf
        pts[::89, 0] = np.nan
        with np.errstate(over="ignore"):
            for v in (pts, pts[:, ::-1], pts[::3]):
                np.testing.assert_array_equal(row_norms(v), np.linalg.norm(v, axis=-1))


def test_arm_hold_is_bit_identical(compose_cfg) -> None:
    from graphrl.app.main import build_run_task

    task = build_run_task(compose_cfg("task=arm3"), label="arm3")
    fast, ref = task.make_world(np.random.default_rng(0)), task.make_world(np.random.default_rng(0))
    rng = np.random.default_rng(5)
    blocked = 0
    for _ in range(1000):
        x = rng.uniform(fast.lo, fast.hi)
        u = rng.normal(size=3) * rng.choice([0.0, 0.3, 1.0, 3.0])
        dt = float(rng.choice([0.05, rng.uniform(1e-4, 0.05), rng.uniform(0.05, 0.4)]))
        fast.state, ref.state = x.copy(), x.copy()
        assert fast.hold(u, dt) == HiddenEnvironment.hold(ref, u, dt)
        assert np.array_equal(fast.state, ref.state)
        blocked += not np.array_equal(ref.state, np.clip(x + dt * u, ref.lo, ref.hi))
    assert blocked > 100  # the collision branch was exercised


@pytest.mark.parametrize("task", ["arm3", "arm3_blocked"])
def test_compiled_collisions_are_numpy_s(compose_cfg, task) -> None:
    """`collides` (compiled, the oracle's obstacle test) against `collides_reference`:
    random configurations in the joint box, and configurations on the boundary of a
    contact (bisected along random moves, where rounding would show)."""
    from graphrl.app.main import build_run_task
    from graphrl.tasks.arm import collides, collides_reference

    world = build_run_task(compose_cfg(f"task={task}"), label=task).make_world(
        np.random.default_rng(0))
    args = (world.body, world.obstacles.lo, world.obstacles.hi)
    rng = np.random.default_rng(7)
    q = rng.uniform(world.lo, world.hi, (50_000, 3))
    hit = collides(q, *args)
    np.testing.assert_array_equal(hit, collides_reference(q, *args))
    assert 0.05 < hit.mean() < 0.95
    # boundary configurations: bisect between a free and a colliding configuration
    a, b = q[~hit][:2000], q[hit][:2000]
    for _ in range(40):
        m = (a + b) / 2
        inside = collides_reference(m, *args)
        a, b = np.where(inside[:, None], a, m), np.where(inside[:, None], m, b)
    edge = np.concatenate([a, b])
    np.testing.assert_array_equal(collides(edge, *args), collides_reference(edge, *args))
    for shape in [(3,), (4, 5, 3)]:
        x = rng.uniform(world.lo, world.hi, shape)
        assert np.shape(collides(x, *args)) == shape[:-1]
        np.testing.assert_array_equal(collides(x, *args), collides_reference(x, *args))


def test_tip_offset_is_bit_identical(compose_cfg) -> None:
    from graphrl.app.main import build_run_task
    from graphrl.tasks.arm import joint_positions

    goal = build_run_task(compose_cfg("task=arm3"), label="arm3").prior.goal
    rng = np.random.default_rng(6)
    for shape in [(3,), (1, 3), (17, 3), (4, 5, 3)]:
        for _ in range(200):
            q = rng.uniform(-np.pi, np.pi, shape)
            ref = np.linalg.norm(joint_positions(q, goal.body)[..., -1, :] - goal.center, axis=-1)
            out = goal.tip_offset(q)
            assert np.shape(out) == np.shape(ref) and np.array_equal(out, ref)
            assert type(goal.contains(q)) is type(ref <= goal.radius)


def test_a_compiled_hold_that_disagrees_with_numpy_is_not_used(monkeypatch) -> None:
    """On a machine whose BLAS forms the products otherwise, the probe keeps numpy's path."""
    world, ref = _world("max", CLASSIC), _world("max", CLASSIC)
    assert world.hold(np.array([0.3, 0.1]), 0.05) == HiddenEnvironment.hold(
        ref, np.array([0.3, 0.1]), 0.05)
    off = _world("max", CLASSIC)
    monkeypatch.setattr(PuddleWorld, "_compiled_hold",
                        lambda self, u, dt: HiddenEnvironment.hold(self, u, dt) + 1e-16)
    r = off.hold(np.array([0.3, 0.1]), 0.05)
    assert off._compiled_agrees is False
    ref.state = np.array([0.25, 0.6])
    assert r == HiddenEnvironment.hold(ref, np.array([0.3, 0.1]), 0.05)


@pytest.mark.parametrize("feedback", [False, True])
@pytest.mark.parametrize("puddles", [CLASSIC, SLANTED])
def test_puddle_execute_is_the_base_class_s_execute(feedback: bool,
                                                    puddles: tuple[Puddle, ...]) -> None:
    """`PuddleWorld.execute` (its interval loop compiled, where its probe agrees) against
    `HiddenEnvironment.execute`: the same end state, reward and duration, bit for bit."""
    from graphrl.tasks.base import StraightLineController

    rng = np.random.default_rng(3)
    ctrl = StraightLineController(v_max=1.0, delta=0.005, feedback=feedback)
    fast, ref = _world("max", puddles), _world("max", puddles)
    for i in range(500):
        x = rng.uniform(0, 1, 2)
        target = (x + rng.normal(size=2) * 0.01 if i % 5 == 0
                  else rng.uniform(-0.1, 1.1, 2))  # near, and outside the box (walls)
        limit = float(rng.uniform(0.01, 1.0)) if i % 3 == 0 else None
        fast.state, ref.state = x.copy(), x.copy()
        a = fast.execute(ctrl, target, limit)
        b = HiddenEnvironment.execute(ref, ctrl, target, limit)
        assert (a.reward, a.duration) == (b.reward, b.duration)
        assert np.array_equal(a.state, b.state) and np.array_equal(fast.state, ref.state)
    assert isinstance(fast._execute_agrees[ctrl], bool)


def test_a_noisy_or_changed_world_executes_by_the_base_class() -> None:
    from graphrl.tasks.base import StraightLineController

    ctrl = StraightLineController(v_max=1.0)
    noisy = PuddleWorld(start=np.array([0.25, 0.6]), rng=np.random.default_rng(0),
                        velocity_noise=0.1, lo=np.zeros(2), hi=np.ones(2), puddles=CLASSIC,
                        penalty=400.0, combine="max")
    twin = PuddleWorld(start=np.array([0.25, 0.6]), rng=np.random.default_rng(0),
                       velocity_noise=0.1, lo=np.zeros(2), hi=np.ones(2), puddles=CLASSIC,
                       penalty=400.0, combine="max")
    a = noisy.execute(ctrl, np.array([0.7, 0.2]))
    b = HiddenEnvironment.execute(twin, ctrl, np.array([0.7, 0.2]))
    assert a.reward == b.reward and np.array_equal(a.state, b.state)
    assert not noisy._execute_agrees  # the noisy world never asked the probe
