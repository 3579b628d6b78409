"""The planar 3-link arm of the paper's Sec. 5.2, reaching under static stability constraints.

State: joint angles q = (q1, q2, q3); q1 is the upper arm's angle from the +x axis, q2 and q3
are relative angles. The body is a point mass at the origin and each link's mass sits at its
midpoint, so the centre of mass m(q) is a weighted mean of the link midpoints. The hidden
environment knows the obstacles (axis-aligned rectangles) and the stability cost; the agent
only gets the goal test (tip in a disk) and V̂ by inverse kinematics (`TipDisk`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from graphrl.kdtree import kd_tree
from graphrl.params import ConfigError, positive, vector
from graphrl.tasks.base import HiddenEnvironment, compiled_or_reference_hold
from graphrl.tasks.goals import GoalRegion
from graphrl.tasks.kernels import arm_collisions, arm_path, arm_path_reward, tip_offsets


@dataclass(frozen=True)
class RectangleParams:
    """An axis-aligned obstacle [lo, hi] in the plane."""

    lo: list[float]
    hi: list[float]

    def __post_init__(self) -> None:
        vector(self, "lo", 2)
        vector(self, "hi", 2)
        if any(a > b for a, b in zip(self.lo, self.hi, strict=True)):
            raise ConfigError("", f"lo={self.lo} must be <= hi={self.hi} in every axis")


@dataclass(frozen=True)
class TipGoalParams:
    """The tip's goal disk in the plane."""

    center: list[float]
    radius: float

    def __post_init__(self) -> None:
        vector(self, "center", 2)
        positive(self, "radius")


@dataclass(frozen=True)
class ArmTaskParams:
    """The planar 3-link arm (tasks.md `arm3`): every constant of the spec is a key; the
    values and the chosen layout are in graphrl/conf/task/arm3.yaml."""

    start: list[float]
    goal: TipGoalParams
    obstacles: list[RectangleParams]
    link_lengths: list[float]   # upper arm, fore arm, hand (m)
    link_masses: list[float]    # each at its link's midpoint (kg)
    body_mass: float            # point mass at the origin (kg)
    joint_lo: list[float]
    joint_hi: list[float]
    neutral: list[float]        # half-widths of the CoM's neutral zone (m)
    support: list[float]        # half-widths of the support polygon (m)
    stability_weight: float
    v_max: float                # rad/s, on the Euclidean norm of q̇
    max_episode_time: float
    oracle_grids: list[int]     # the oracle's 3-D grids (points on the longest side)
    # the oracle's fast marching in a box around the optimised path: grid spacings (rad),
    # coarse to fine, and the box's padding around the path (graphrl/oracle/study.py)
    oracle_corridor: list[float]
    oracle_corridor_pad: float
    controller_delta: float     # the local controller's δ on this task (rad)
    kind: str = "arm3"

    def __post_init__(self) -> None:
        for key, dim in (("start", 3), ("link_lengths", 3), ("link_masses", 3),
                         ("joint_lo", 3), ("joint_hi", 3), ("neutral", 2), ("support", 2)):
            vector(self, key, dim)
        if min(self.link_lengths) <= 0 or min(self.link_masses) < 0:
            raise ConfigError("", f"link_lengths={self.link_lengths} must be > 0 and "
                                  f"link_masses={self.link_masses} >= 0")
        lo, hi = np.asarray(self.joint_lo), np.asarray(self.joint_hi)
        if np.any(lo >= hi) or lo[0] < -np.pi - 1e-9 or hi[0] > np.pi + 1e-9:
            raise ConfigError("", f"joint_lo={self.joint_lo} must be < joint_hi="
                                  f"{self.joint_hi}, with q1 within [-pi, pi] (no wrap-around)")
        if min(self.neutral) <= 0 or any(s <= n for s, n in zip(self.support, self.neutral,
                                                                  strict=True)):
            raise ConfigError("", f"support={self.support} must exceed "
                                  f"neutral={self.neutral} > 0 on both axes")
        positive(self, "body_mass", "v_max", "max_episode_time", "oracle_corridor_pad",
                 "controller_delta")
        spacings = self.oracle_corridor
        if any(not h > 0 for h in spacings) or any(
                b >= a for a, b in zip(spacings, spacings[1:], strict=False)):
            raise ConfigError("oracle_corridor", f"={self.oracle_corridor} must be grid "
                                                 "spacings > 0, strictly decreasing")
        positive(self, "stability_weight", allow_zero=True)


@dataclass(frozen=True)
class ArmBody:
    """Link lengths and masses (m, kg) and the body's point mass."""

    lengths: tuple[float, float, float]
    masses: tuple[float, float, float]
    body_mass: float

    @property
    def reach(self) -> float:
        return float(sum(self.lengths))


def joint_positions(q: np.ndarray, body: ArmBody) -> np.ndarray:
    """Shoulder, elbow, wrist and tip positions, shape (..., 4, 2)."""
    q = np.asarray(q, dtype=float)
    angles = np.cumsum(q, axis=-1)  # absolute link angles
    links = np.asarray(body.lengths)[:, None] * np.stack([np.cos(angles), np.sin(angles)], -1)
    tips = np.cumsum(links, axis=-2)
    return np.concatenate([np.zeros(q.shape[:-1] + (1, 2)), tips], axis=-2)


def centre_of_mass(q: np.ndarray, body: ArmBody) -> np.ndarray:
    """m(q), shape (..., 2): body at the origin, each link's mass at its midpoint."""
    p = joint_positions(q, body)
    mid = (p[..., :-1, :] + p[..., 1:, :]) / 2
    masses = np.asarray(body.masses)
    return np.einsum("l,...lk->...k", masses, mid) / (body.body_mass + masses.sum())


def stability_cost_rate(q: np.ndarray, body: ArmBody, neutral: np.ndarray, support: np.ndarray,
                        weight: float) -> np.ndarray:
    """c(q) = 1 + w Σ_axis (max(0, |m_a| - n_a) / (s_a - n_a))²."""
    m = np.abs(centre_of_mass(np.atleast_2d(q), body))
    excess = np.maximum(0.0, m - neutral) / (support - neutral)
    return 1.0 + weight * np.sum(excess ** 2, axis=-1)


def segments_meet_rectangles(a: np.ndarray, b: np.ndarray, lo: np.ndarray,
                             hi: np.ndarray) -> np.ndarray:
    """Whether segment a-b meets the closed rectangle [lo, hi]; a, b (..., 2), lo, hi (k, 2).

    Slab clipping (Liang-Barsky): the segment's parameter interval inside each axis slab,
    intersected over both axes and [0, 1]. Returns shape (..., k).
    """
    a, b = a[..., None, :], b[..., None, :]
    d = b - a
    with np.errstate(divide="ignore", invalid="ignore"):
        t1, t2 = (lo - a) / d, (hi - a) / d
    t_enter = np.where(d == 0, np.where((a >= lo) & (a <= hi), -np.inf, np.inf),
                       np.minimum(t1, t2))
    t_exit = np.where(d == 0, np.where((a >= lo) & (a <= hi), np.inf, -np.inf),
                      np.maximum(t1, t2))
    enter = np.maximum(np.max(t_enter, axis=-1), 0.0)
    leave = np.minimum(np.min(t_exit, axis=-1), 1.0)
    return enter <= leave


def collides(q: np.ndarray, body: ArmBody, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Whether any link segment meets any rectangle; q (..., 3) -> (...).

    Compiled (`kernels.arm_collisions`: `joint_positions` and `segments_meet_rectangles`
    operation by operation, numpy's cos and sin): the oracle asks it of every grid node,
    tens of millions on the arm's fine grids. `collides_reference` is the numpy original.
    """
    q = np.asarray(q, dtype=float)
    if len(lo) == 0:
        return np.zeros(q.shape[:-1], dtype=bool)
    angles = np.cumsum(q.reshape(-1, q.shape[-1]), axis=-1)  # absolute link angles
    hit = arm_collisions(np.cos(angles), np.sin(angles),
                         np.asarray(body.lengths, dtype=float),
                         np.asarray(lo, dtype=float).reshape(-1, 2),
                         np.asarray(hi, dtype=float).reshape(-1, 2))
    return hit.reshape(q.shape[:-1])


def collides_reference(q: np.ndarray, body: ArmBody, lo: np.ndarray,
                       hi: np.ndarray) -> np.ndarray:
    """`collides` in numpy (the tests compare the two)."""
    if len(lo) == 0:
        return np.zeros(np.shape(q)[:-1], dtype=bool)
    p = joint_positions(q, body)
    hits = segments_meet_rectangles(p[..., :-1, :], p[..., 1:, :], lo, hi)  # (..., 3, k)
    return np.any(hits, axis=(-2, -1))


def _point_rectangle_distance(p: np.ndarray, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Signed distance of points p (..., 2) to rectangles (k, 2): negative inside; (..., k)."""
    p = p[..., None, :]
    outside = np.linalg.norm(np.maximum(np.maximum(lo - p, p - hi), 0.0), axis=-1)
    depth = np.min(np.minimum(p - lo, hi - p), axis=-1)
    return np.where(depth > 0, -depth, outside)


def _point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance of points p (..., k, 2) to segments a-b (..., 1, 2): shape (..., k)."""
    d = b - a
    t = np.clip(np.sum((p - a) * d, axis=-1) / np.maximum(np.sum(d * d, axis=-1), 1e-300),
                0.0, 1.0)
    return np.linalg.norm(p - (a + t[..., None] * d), axis=-1)


# points per link where a link meets a rectangle: the depth is sampled there
_DEPTH_SAMPLES = 16


def clearance(q: np.ndarray, body: ArmBody, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """Signed distance (m) of the arm to the nearest obstacle; q (..., 3) -> (...).

    Positive: the distance between the nearest link and rectangle (an end point of the link
    to the rectangle or a corner of the rectangle to the link, which is exact for a segment
    and a convex polygon). Where a link meets a rectangle: minus the depth of the deepest of
    `_DEPTH_SAMPLES` points along it (0 when it only touches), so that the value is
    continuous and points out of the obstacle. For the oracle's path optimisation only.
    """
    q = np.asarray(q, dtype=float)
    if len(lo) == 0:
        return np.full(q.shape[:-1], np.inf)
    p = joint_positions(q, body)
    a, b = p[..., :-1, :], p[..., 1:, :]                                    # (..., 3, 2)
    corners = np.stack([lo, np.column_stack([lo[:, 0], hi[:, 1]]), hi,
                        np.column_stack([hi[:, 0], lo[:, 1]])], axis=1)     # (k, 4, 2)
    ends = np.minimum(_point_rectangle_distance(a, lo, hi),
                      _point_rectangle_distance(b, lo, hi))                 # (..., 3, k)
    to_corner = _point_segment_distance(corners.reshape(-1, 2),
                                        a[..., None, :], b[..., None, :])   # (..., 3, 4k)
    apart = np.minimum(np.maximum(ends, 0.0),
                       np.min(to_corner.reshape(to_corner.shape[:-1] + (len(lo), 4)),
                              axis=-1))
    meets = segments_meet_rectangles(a, b, lo, hi)                          # (..., 3, k)
    if np.any(meets):
        s = np.linspace(0.0, 1.0, _DEPTH_SAMPLES)[:, None]
        am, bm = a[np.any(meets, axis=-1)], b[np.any(meets, axis=-1)]     # (j, 2)
        along = am[:, None, :] + s * (bm - am)[:, None, :]                  # (j, n, 2)
        depth = np.minimum(np.min(_point_rectangle_distance(along, lo, hi), axis=-2), 0.0)
        inside = apart[np.any(meets, axis=-1)]
        apart[np.any(meets, axis=-1)] = np.where(meets[np.any(meets, axis=-1)], depth, inside)
    return np.min(apart, axis=(-2, -1))


def _wrap(angle: np.ndarray) -> np.ndarray:
    return (angle + np.pi) % (2 * np.pi) - np.pi


def inverse_kinematics(tips: np.ndarray, hand_angles: np.ndarray, body: ArmBody,
                       lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    """All joint configurations within [lo, hi] that put the tip at one of `tips` (n, 2) with
    the hand at one of `hand_angles` (m,), both elbow branches; shape (k, 3)."""
    l1, l2, l3 = body.lengths
    phi = hand_angles[None, :]
    wx = tips[:, None, 0] - l3 * np.cos(phi)
    wy = tips[:, None, 1] - l3 * np.sin(phi)
    cos_q2 = (wx ** 2 + wy ** 2 - l1 ** 2 - l2 ** 2) / (2 * l1 * l2)
    ok = np.abs(cos_q2) <= 1.0
    wx, wy, cos_q2, phi = wx[ok], wy[ok], cos_q2[ok], np.broadcast_to(phi, ok.shape)[ok]
    out = []
    for sign in (1.0, -1.0):
        q2 = sign * np.arccos(cos_q2)
        q1 = np.arctan2(wy, wx) - np.arctan2(l2 * np.sin(q2), l1 + l2 * np.cos(q2))
        q1 = _wrap(q1)
        q3 = _wrap(phi - q1 - q2)
        out.append(np.column_stack([q1, q2, q3]))
    q = np.vstack(out)
    return q[np.all((q >= lo) & (q <= hi), axis=1)]


# boundary samples (and their kd-trees) by everything they are computed from; read-only
_SHARED_BOUNDARIES: dict[tuple, object] = {}


@dataclass(frozen=True, eq=False)
class TipDisk(GoalRegion):
    """Goal region in joint space: the configurations whose tip lies in a disk.

    Membership is forward kinematics. `distance` (for V̂) and `nearest_point` are inverse
    kinematics: the joint-space distance to a dense sample of the goal boundary (tip on the
    circle, every hand angle, both elbows, within the joint limits) minus the sample's
    covering radius, so the estimate never exceeds the true distance (V̂ stays optimistic).
    Obstacles and stability are ignored, as the paper's V̂ does.
    """

    center: np.ndarray
    radius: float
    body: ArmBody
    lo: np.ndarray
    hi: np.ndarray
    n_circle: int = 180
    n_hand: int = 720
    _samples: dict = field(default_factory=dict, repr=False)

    def contains(self, x: np.ndarray) -> np.ndarray:
        return self.tip_offset(x) <= self.radius

    def tip_offset(self, x: np.ndarray) -> np.ndarray:
        # np.linalg.norm(joint_positions(x, self.body)[..., -1, :] - self.center, axis=-1),
        # with numpy's cumsum, cos and sin and the rest compiled (the same operations)
        x = np.asarray(x, dtype=float)
        angles = np.cumsum(x, axis=-1).reshape(-1, 3)
        out = tip_offsets(np.cos(angles), np.sin(angles),
                          np.asarray(self.body.lengths, dtype=float),
                          np.asarray(self.center, dtype=float))
        return out.reshape(x.shape[:-1])[()]

    def signed_distance(self, x: np.ndarray) -> np.ndarray:
        # for the oracle's level set only: negative exactly where the tip is in the disk
        return self.tip_offset(x) - self.radius

    def _shared_key(self, what: object) -> tuple:
        # everything the boundary sample is computed from: equal keys, equal samples
        return (tuple(np.asarray(self.center, float).tolist()), float(self.radius), self.body,
                tuple(np.asarray(self.lo, float).tolist()),
                tuple(np.asarray(self.hi, float).tolist()), self.n_circle, self.n_hand, what)

    def _boundary(self, tip_margin: float) -> tuple[object, np.ndarray, float]:  # a cKDTree
        key = round(float(tip_margin), 9)
        if key not in self._samples:
            # a task is built twice per run (the command line's pre-check, then the run),
            # and once per run of a sweep: the same goal's sample is computed only once
            shared = self._shared_key(float(tip_margin))
            if shared in _SHARED_BOUNDARIES:
                self._samples[key] = _SHARED_BOUNDARIES[shared]
                return self._samples[key]
            r = max(self.radius - tip_margin, 0.0)
            a = np.linspace(0, 2 * np.pi, self.n_circle, endpoint=False)
            tips = self.center + r * np.column_stack([np.cos(a), np.sin(a)])
            hand = np.linspace(-np.pi, np.pi, self.n_hand, endpoint=False)
            q = inverse_kinematics(tips, hand, self.body, self.lo, self.hi)
            if not len(q):
                raise ValueError(f"the goal disk at {self.center.tolist()} is out of reach")
            tree = kd_tree(q)
            # covering radius of the sample on the boundary manifold: every boundary point
            # lies within about one sample spacing of a sample
            spacing = float(np.max(tree.query(q, k=2)[0][:, 1]))
            self._samples[key] = _SHARED_BOUNDARIES[shared] = (tree, q, spacing)
        return self._samples[key]

    def sample_distance(self, x: np.ndarray) -> np.ndarray:
        """Joint-space distance to the nearest boundary sample (at least the true distance)."""
        x = np.ascontiguousarray(x, dtype=float)
        key = "distance_tree"
        if key not in self._samples:
            # the same points in a tree built by plain median splits without node
            # compaction: nearest distances are the same floats (each is the exact minimum
            # of the same point-to-sample distances), queried ~4x faster on this sample
            shared = self._shared_key(key)
            if shared not in _SHARED_BOUNDARIES:
                _, q, _ = self._boundary(0.0)
                _SHARED_BOUNDARIES[shared] = kd_tree(q, compact_nodes=False,
                                                     balanced_tree=False)
            self._samples[key] = _SHARED_BOUNDARIES[shared]
            self._samples["recent"] = {}
        # the agent asks for V̂ of the same candidates twice in a row (the GP's prior mean,
        # then the bound on σ): the last few answers are kept, keyed by the exact input
        recent = self._samples["recent"]
        memo = (x.shape, x.tobytes())
        if memo not in recent:
            if len(recent) >= 4:
                del recent[next(iter(recent))]
            recent[memo] = self._samples[key].query(x.reshape(-1, 3))[0].reshape(x.shape[:-1])
        return recent[memo].copy()

    def reachable_without_collision(self, lo: np.ndarray, hi: np.ndarray) -> bool:
        """Whether some configuration of the goal's sample (the tip on the boundary circle,
        or at the centre, every hand angle, both elbows) is free of the rectangles [lo, hi]:
        a configuration check only (whether the start can get there is the oracle's)."""
        _, q, _ = self._boundary(0.0)
        hand = np.linspace(-np.pi, np.pi, self.n_hand, endpoint=False)
        centre = inverse_kinematics(np.asarray(self.center, float)[None, :], hand, self.body,
                                    self.lo, self.hi)
        return bool(not np.all(collides(np.vstack([q, centre]), self.body, lo, hi)))

    def distance(self, x: np.ndarray) -> np.ndarray:
        _, _, spacing = self._boundary(0.0)
        return np.where(self.contains(x), 0.0,
                        np.maximum(self.sample_distance(x) - spacing, 0.0))

    def nearest_point(self, x: np.ndarray, margin: float = 1e-6) -> np.ndarray:
        # a joint-space margin m moves the tip by at most reach * m
        x = np.asarray(x, dtype=float)
        tree, q, _ = self._boundary(self.body.reach * margin)
        near = q[tree.query(x.reshape(-1, 3))[1]].reshape(x.shape)
        return np.where(self.contains(x)[..., None], x, near)


@dataclass(frozen=True)
class Rectangles:
    """Axis-aligned obstacles, rectangle i = [lo[i], hi[i]]."""

    lo: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    hi: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))


@dataclass(kw_only=True)
class ArmWorld(HiddenEnvironment):
    """Hidden part of arm3: obstacles, the stability cost, and the joint limits (the
    values come from the task's parameters, `ArmTaskParams`)."""

    lo: np.ndarray
    hi: np.ndarray
    body: ArmBody
    obstacles: Rectangles
    neutral: np.ndarray
    support: np.ndarray
    weight: float
    # the constants of the compiled hold, built on first use
    _consts: tuple | None = field(default=None, init=False, repr=False)
    # whether the compiled hold gives numpy's floats on this machine (checked on first use)
    _compiled_agrees: bool | None = field(default=None, init=False, repr=False)

    def cost_rate(self, points: np.ndarray) -> np.ndarray:
        return stability_cost_rate(points, self.body, self.neutral, self.support, self.weight)

    def advance(self, x: np.ndarray, u: np.ndarray, taus: np.ndarray) -> np.ndarray:
        # joint limits clip like walls; the sub-steps are <= 0.001 rad apart, finer than the
        # spec's 0.01 rad, and every one is checked: at the first colliding configuration the
        # arm stays at the last free one for the rest of the interval
        path = np.clip(x + taus[:, None] * u, self.lo, self.hi)
        hit = collides(path, self.body, self.obstacles.lo, self.obstacles.hi)
        if np.any(hit):
            first = int(np.argmax(hit))
            path[first:] = path[max(first - 1, 0)]
        return path

    def hold(self, u: np.ndarray, dt: float) -> float:
        # the base class's hold with `advance` and `cost_rate` above, compiled except for
        # cos and sin (numpy's): the same float operations (graphrl/tasks/kernels.py)
        return compiled_or_reference_hold(self, ArmWorld, u, dt)

    def _compiled_hold(self, u: np.ndarray, dt: float) -> float:
        if self._consts is None:
            masses = np.asarray(self.body.masses, dtype=float)
            self._consts = (np.asarray(self.body.lengths, dtype=float), masses,
                            float(self.body.body_mass + masses.sum()),
                            np.asarray(self.obstacles.lo, dtype=float).reshape(-1, 2),
                            np.asarray(self.obstacles.hi, dtype=float).reshape(-1, 2),
                            np.asarray(self.neutral, dtype=float),
                            np.asarray(self.support - self.neutral, dtype=float),
                            float(self.weight))
        path, angles = arm_path(np.asarray(self.state, dtype=float),
                                np.asarray(u, dtype=float), float(dt), self.substep,
                                np.asarray(self.lo, dtype=float),
                                np.asarray(self.hi, dtype=float))
        state, reward = arm_path_reward(path, np.cos(angles), np.sin(angles), *self._consts,
                                        float(dt))
        self.state = state
        return float(reward)
