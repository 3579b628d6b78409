"""§4.1 sample_new_node: candidates x̃ = f̂(x, u) around the current node.

An execution time t is drawn uniformly in [t_min, t_max] and a constant action u uniformly
in U (the ball of radius v_max); the prior's local model f̂ then gives the state reached.
"""

from __future__ import annotations

import numpy as np

from graphrl.tasks.base import Prior
from graphrl.tasks.norms import axis_norms


def sample_new_node(prior: Prior, rng: np.random.Generator, here: np.ndarray, n: int,
                    t_lo: float, t_hi: float) -> np.ndarray:
    """n candidates f̂(here, u) held for t, u uniform in U, t uniform in [t_lo, t_hi]."""
    d = prior.dim
    t = rng.uniform(min(t_lo, t_hi), max(t_lo, t_hi), n)
    direction = rng.normal(size=(n, d))
    direction /= axis_norms(direction, axis=1, keepdims=True)
    speed = prior.v_max * rng.uniform(size=n) ** (1.0 / d)  # uniform in the ball
    return prior.local_model(here, direction * speed[:, None], t)


def admissible(prior: Prior, here: np.ndarray, candidates: np.ndarray) -> np.ndarray:
    """Which candidates can become new states: inside the box (part of the prior), and
    farther than δ from `here`, as a target within δ of x is x itself for the controller."""
    keep = prior.in_box(candidates)
    keep &= prior.distance(candidates, here) > prior.controller.delta
    return keep
