# @package _global_
# The agent has no optimistic value (V̂ ≡ 0) and may test only visited states for the
# goal (Fig. 3b).
variant:
  name: unknown_goal
  velocity_noise: 0.0
  known_goal: false
