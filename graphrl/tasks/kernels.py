"""Compiled kernels of the hidden environments' integration (numba), bit-identical to numpy.

Each kernel repeats, operation by operation, the float arithmetic numpy performs for the
reference code in `puddle.py` / `base.py` (on this machine's numpy and OpenBLAS, checked on
millions of random inputs, see tests/test_env_kernels.py):

* ``v @ v`` / ``np.linalg.norm(v)`` of a 1-D vector is OpenBLAS ``ddot``: on the machine
  these kernels were written on, a forward chain of fused multiply-adds,
  ``fma(v[i], v[i], s)`` from ``s = 0`` (`dot_fma2`); on an AMD EPYC with AVX-512 the plain
  sum of the squares. The hold uses it only for its speed, which sets the number of
  sub-steps through a ceiling; `puddle_execute`, whose norms set the velocity, is told
  which one numpy uses (`puddle._dot_fused`). Each is checked on first use.
* ``(n, 2) @ (2,)`` with n >= 2 is ``dgemv``: ``fma(D[i, 0], w[0], D[i, 1] * w[1])``.
* ``np.linalg.norm(X, axis=-1)`` is ``sqrt`` of the plain (unfused) sum of squares.
* ``np.sum`` of a contiguous 1-D array is numpy's pairwise sum (`pairwise_sum`).
* elementwise +, -, *, /, min, max, sqrt are IEEE operations; numba emits no FMA
  contraction without ``fastmath``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit, types
from numba.extending import intrinsic


@intrinsic
def fma(typingctx, a, b, c):  # noqa: ARG001 (numba's intrinsic signature)
    """a * b + c with a single rounding (llvm.fma.f64), as OpenBLAS's kernels compute it."""
    sig = types.float64(types.float64, types.float64, types.float64)

    def codegen(context, builder, signature, args):  # noqa: ARG001
        return builder.fma(*args)

    return sig, codegen


@njit(cache=True, inline="always")
def dot_fma2(x0: float, x1: float) -> float:
    """``v @ v`` of v = (x0, x1), as ddot forms it."""
    return fma(x1, x1, fma(x0, x0, 0.0))


@njit(cache=True)
def _pairwise_block(a, lo: int, n: int) -> float:
    """numpy's pairwise sum of a[lo:lo+n] for n <= 128: eight running sums, then the rest."""
    if n < 8:
        res = -0.0
        for i in range(n):
            res += a[lo + i]
        return res
    r0, r1, r2, r3 = a[lo], a[lo + 1], a[lo + 2], a[lo + 3]
    r4, r5, r6, r7 = a[lo + 4], a[lo + 5], a[lo + 6], a[lo + 7]
    i = 8
    while i < n - (n % 8):
        r0 += a[lo + i]
        r1 += a[lo + i + 1]
        r2 += a[lo + i + 2]
        r3 += a[lo + i + 3]
        r4 += a[lo + i + 4]
        r5 += a[lo + i + 5]
        r6 += a[lo + i + 6]
        r7 += a[lo + i + 7]
        i += 8
    res = ((r0 + r1) + (r2 + r3)) + ((r4 + r5) + (r6 + r7))
    while i < n:
        res += a[lo + i]
        i += 1
    return res


@njit(cache=True)
def pairwise_sum(a, lo: int, n: int) -> float:
    """numpy's pairwise summation of a[lo:lo+n] (``np.sum`` of a contiguous float64 array).

    numpy recurses: sum(n) = sum(n2) + sum(n - n2), n2 = n // 2 rounded down to a multiple
    of 8, down to blocks of <= 128. The same tree is walked here with an explicit stack
    (numba's on-disk cache cannot hold a recursive function).
    """
    if n <= 128:
        return _pairwise_block(a, lo, n)
    f_lo = np.empty(64, dtype=np.int64)
    f_n = np.empty(64, dtype=np.int64)
    f_left = np.empty(64)
    f_stage = np.empty(64, dtype=np.int64)  # 0: left half pending, 1: right half pending
    top = 0
    f_lo[0], f_n[0], f_stage[0] = lo, n, 0
    while True:
        if f_n[top] <= 128:  # a leaf: its value goes up the stack
            val = _pairwise_block(a, f_lo[top], f_n[top])
            top -= 1
            while top >= 0 and f_stage[top] == 1:
                val = f_left[top] + val
                top -= 1
            if top < 0:
                return val
            f_left[top] = val  # the left half is done: now the right half
            f_stage[top] = 1
            n2 = f_n[top] // 2
            n2 -= n2 % 8
            top += 1
            f_lo[top], f_n[top], f_stage[top] = f_lo[top - 1] + n2, f_n[top - 1] - n2, 0
        else:  # split: the left half first
            n2 = f_n[top] // 2
            n2 -= n2 % 8
            top += 1
            f_lo[top], f_n[top], f_stage[top] = f_lo[top - 1], n2, 0


@njit(cache=True)
def substep_times(dt: float, n: int):
    """``np.linspace(0.0, dt, n + 1)``: i * (dt / n), the last one exactly dt."""
    taus = np.empty(n + 1)
    step = dt / n
    for i in range(n + 1):
        taus[i] = i * step if step != 0.0 else (i / n) * dt
    taus[n] = dt
    return taus


@njit(cache=True)
def puddle_hold(x, u, dt: float, substep: float, lo, hi, pa, pab, pdenom, pradius,
                penalty: float, combine_max: bool):
    """`HiddenEnvironment.hold` in the puddle world: the end state and the reward.

    x, u, lo, hi (2,); puddle k is the capsule a = pa[k], b - a = pab[k] (denom = its
    ``ab @ ab``) of radius pradius[k]. Same operations as `PuddleWorld.advance` and
    `puddle_cost_rate` on the sub-step path, then the trapezoid rule of `hold`.
    """
    speed = math.sqrt(dot_fma2(u[0], u[1]))
    n = max(1, int(math.ceil(dt * max(speed, 1e-12) / substep)))
    taus = substep_times(dt, n)
    m = n + 1
    px = np.empty(m)
    py = np.empty(m)
    for i in range(m):
        px[i] = min(max(x[0] + taus[i] * u[0], lo[0]), hi[0])
        py[i] = min(max(x[1] + taus[i] * u[1], lo[1]), hi[1])
    cost = np.empty(m)
    n_puddles = pa.shape[0]
    for i in range(m):
        combined = 0.0
        for k in range(n_puddles):
            a0, a1 = pa[k, 0], pa[k, 1]
            ab0, ab1 = pab[k, 0], pab[k, 1]
            if pdenom[k] == 0.0:
                t = 0.0
            else:
                d0, d1 = px[i] - a0, py[i] - a1
                # (points - a) @ ab: dgemv for >= 2 points (a path always has >= 2)
                t = min(max(fma(d0, ab0, d1 * ab1) / pdenom[k], 0.0), 1.0)
            e0 = px[i] - (a0 + t * ab0)
            e1 = py[i] - (a1 + t * ab1)
            depth = max(0.0, pradius[k] - math.sqrt(e0 * e0 + e1 * e1))
            if k == 0:
                combined = depth
            elif combine_max:
                combined = max(combined, depth)
            else:
                combined = combined + depth
        cost[i] = 1.0 + penalty * combined if n_puddles else 1.0
    pair = np.empty(n)
    for i in range(n):
        pair[i] = cost[i + 1] + cost[i]
    reward = -(pairwise_sum(pair, 0, n) * (dt / n) / 2)
    end = np.empty(2)
    end[0] = px[n]
    end[1] = py[n]
    return end, reward


@njit(cache=True, inline="always")
def _norm2(x0: float, x1: float, fused: bool) -> float:
    # ``vector_norm`` of (x0, x1): sqrt of numpy's ``v.dot(v)``, which forms the sum with
    # fused multiply-adds on some machines and without on others (the caller says which)
    return math.sqrt(dot_fma2(x0, x1) if fused else x0 * x0 + x1 * x1)


@njit(cache=True)
def puddle_execute(x, target, v_max: float, delta: float, feedback: bool, interval: float,
                   timeout_factor: float, timeout_extra: float, time_limit: float,
                   has_limit: bool, substep: float, lo, hi, pa, pab, pdenom, pradius,
                   penalty: float, combine_max: bool, dot_fused: bool):
    """`HiddenEnvironment.execute` of a `StraightLineController` in the puddle world, each
    interval's hold by `puddle_hold`: the end state, the reward and the time taken.

    The controller's norms are ``vector_norm`` (`_norm2`, with numpy's ``dot`` as
    `dot_fused` says it forms sums here) and the planned duration's ``row_norms`` of a 1-D
    vector (a plain sum from -0.0, coordinate order)."""
    x_start = x.copy()
    if _norm2(x_start[0] - target[0], x_start[1] - target[1], dot_fused) <= delta:
        return x_start, 0.0, 0.0
    c0, c1 = target[0] - x_start[0], target[1] - x_start[1]
    planned = math.sqrt((-0.0 + c0 * c0) + c1 * c1) / v_max
    timeout = timeout_factor * planned + timeout_extra
    if has_limit:
        timeout = min(timeout, time_limit)
    t, reward = 0.0, 0.0
    n_intervals = max(1, int(np.ceil(planned / interval - 1e-9)))
    first = planned - interval * (n_intervals - 1)
    steps = 0
    state = x_start.copy()
    u = np.empty(2)
    while t < timeout - 1e-12:
        if t < planned - 1e-12:
            dt = first if steps == 0 else min(interval, planned - t)
        else:
            dt = interval
        dt = min(dt, timeout - t)
        # StraightLineController.command
        o0, o1 = (state[0], state[1]) if feedback else (x_start[0], x_start[1])
        a0, a1 = target[0] - o0, target[1] - o1
        dist = _norm2(a0, a1, dot_fused)
        if dist == 0.0:
            u[0], u[1] = 0.0, 0.0
        else:
            speed = v_max
            if feedback:
                speed = min(v_max, _norm2(target[0] - state[0], target[1] - state[1],
                                          dot_fused) / dt)
            u[0], u[1] = a0 * (speed / dist), a1 * (speed / dist)
        state, r = puddle_hold(state, u, dt, substep, lo, hi, pa, pab, pdenom, pradius,
                               penalty, combine_max)
        reward += r
        t += dt
        steps += 1
        if _norm2(state[0] - target[0], state[1] - target[1], dot_fused) <= delta:
            break
    return state, reward, t


# the arm --------------------------------------------------------------------------------------
# np.cos / np.sin stay in numpy (its SIMD versions may differ from libm in the last bit);
# the arm's hold is: `arm_path` (the joint path and absolute link angles), numpy's cos and
# sin of the angles, then `arm_path_reward` (forward kinematics, collisions, stability).

@njit(cache=True)
def arm_path(x, u, dt: float, substep: float, lo, hi):
    """The sub-step path of `HiddenEnvironment.hold` (clipped to the joint limits) and
    ``np.cumsum(path, axis=-1)``, the absolute link angles `joint_positions` takes cos of."""
    s = 0.0
    for j in range(x.shape[0]):
        s = fma(u[j], u[j], s)
    n = max(1, int(math.ceil(dt * max(math.sqrt(s), 1e-12) / substep)))
    taus = substep_times(dt, n)
    m, d = n + 1, x.shape[0]
    path = np.empty((m, d))
    angles = np.empty((m, d))
    for i in range(m):
        acc = 0.0
        for j in range(d):
            path[i, j] = min(max(x[j] + taus[i] * u[j], lo[j]), hi[j])
            acc = path[i, j] if j == 0 else acc + path[i, j]
            angles[i, j] = acc
    return path, angles


@njit(cache=True)
def _arm_points(cos, sin, i, lengths, pts):
    # joint_positions: shoulder at the origin, then the running sum of the link vectors
    pts[0, 0], pts[0, 1] = 0.0, 0.0
    for j in range(3):
        pts[j + 1, 0] = lengths[j] * cos[i, j] if j == 0 else pts[j, 0] + lengths[j] * cos[i, j]
        pts[j + 1, 1] = lengths[j] * sin[i, j] if j == 0 else pts[j, 1] + lengths[j] * sin[i, j]


@njit(cache=True)
def _meets(pts, rect_lo, rect_hi) -> bool:
    """`segments_meet_rectangles` of the three links, any rectangle (Liang-Barsky)."""
    for seg in range(3):
        for r in range(rect_lo.shape[0]):
            enter, leave = -np.inf, np.inf
            for c in range(2):
                a, b = pts[seg, c], pts[seg + 1, c]
                d = b - a
                lo, hi = rect_lo[r, c], rect_hi[r, c]
                if d == 0:
                    inside = a >= lo and a <= hi
                    te = -np.inf if inside else np.inf
                    tx = np.inf if inside else -np.inf
                else:
                    t1, t2 = (lo - a) / d, (hi - a) / d
                    te, tx = min(t1, t2), max(t1, t2)
                enter = te if c == 0 else max(enter, te)
                leave = tx if c == 0 else min(leave, tx)
            if max(enter, 0.0) <= min(leave, 1.0):
                return True
    return False


@njit(cache=True)
def arm_collisions(cos, sin, lengths, rect_lo, rect_hi):
    """`collides` per row of cos and sin of the absolute link angles (m, 3): the oracle's
    obstacle test on millions of grid nodes (a boolean of the same float operations)."""
    m = cos.shape[0]
    out = np.zeros(m, dtype=np.bool_)
    pts = np.empty((4, 2))
    for i in range(m):
        _arm_points(cos, sin, i, lengths, pts)
        out[i] = _meets(pts, rect_lo, rect_hi)
    return out


@njit(cache=True, inline="always")
def _stability_cost(pts, masses, total_mass: float, neutral, span, weight: float) -> float:
    """c(q) at the configuration whose joint points are `pts` (stability_cost_rate's floats)."""
    s = 0.0
    for c in range(2):
        # centre_of_mass: the links' midpoints weighted by their masses, in link order
        com = 0.0
        for j in range(3):
            mid = (pts[j, c] + pts[j + 1, c]) / 2
            com = masses[j] * mid if j == 0 else com + masses[j] * mid
        excess = max(0.0, abs(com / total_mass) - neutral[c]) / span[c]
        s = excess * excess if c == 0 else s + excess * excess
    return 1.0 + weight * s


@njit(cache=True)
def arm_path_reward(path, cos, sin, lengths, masses, total_mass: float, rect_lo, rect_hi,
                    neutral, span, weight: float, dt: float):
    """`ArmWorld.advance` after the path (stop at the last free configuration before the
    first colliding one) and the trapezoid rule over `stability_cost_rate`; returns the end
    state and the reward. ``span`` is support - neutral, ``total_mass`` body + links."""
    m = path.shape[0]
    n = m - 1
    pts = np.empty((4, 2))
    cost = np.empty(m)
    stop = m  # rows from here on repeat the configuration before the first collision
    for i in range(m):
        _arm_points(cos, sin, i, lengths, pts)
        if rect_lo.shape[0] and _meets(pts, rect_lo, rect_hi):
            stop = i
            break
        cost[i] = _stability_cost(pts, masses, total_mass, neutral, span, weight)
    end = path[m - 1].copy()
    if stop < m:
        keep = max(stop - 1, 0)
        if stop == 0:
            # colliding at once: the whole interval is spent at the first configuration
            # (its cost is computed as for any free one)
            cost[0] = _stability_cost(pts, masses, total_mass, neutral, span, weight)
        for i in range(stop, m):
            cost[i] = cost[keep]
        end = path[keep].copy()
    pair = np.empty(n)
    for i in range(n):
        pair[i] = cost[i + 1] + cost[i]
    return end, -(pairwise_sum(pair, 0, n) * (dt / n) / 2)


@njit(cache=True)
def tip_offsets(cos, sin, lengths, center):
    """``|tip(q) - center|`` per row, from cos and sin of the absolute link angles (m, 3):
    `joint_positions`' running sum of the link vectors, then the 2-D norm (plain sum)."""
    m = cos.shape[0]
    out = np.empty(m)
    for i in range(m):
        tx = lengths[0] * cos[i, 0]
        ty = lengths[0] * sin[i, 0]
        for j in range(1, cos.shape[1]):
            tx = tx + lengths[j] * cos[i, j]
            ty = ty + lengths[j] * sin[i, j]
        dx, dy = tx - center[0], ty - center[1]
        out[i] = math.sqrt(dx * dx + dy * dy)
    return out
