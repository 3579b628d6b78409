"""The guard against a loop of steps that take no time.

A step takes no time when the controller's target is already within δ of the state. A
policy that keeps choosing such a target would loop without the clock moving, so no time
budget would ever end the episode. The training loop of the uniform baseline and every
evaluation rollout count consecutive such steps and give up after `MAX_IDLE_STEPS`.
"""

from __future__ import annotations

# consecutive zero-time steps taken as "stuck": far more than a policy that is getting
# anywhere takes in a row, and cheap (steps that take no time cost no simulation)
MAX_IDLE_STEPS = 100


def count_idle(idle: int, duration: float) -> int:
    """The run of consecutive zero-time steps after a step of this duration."""
    return idle + 1 if duration <= 0.0 else 0
