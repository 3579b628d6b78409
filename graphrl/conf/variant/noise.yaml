# @package _global_
# 10 % Gaussian velocity noise (std relative to the commanded speed), drawn every control
# interval, with the feedback controller (Fig. 3b). A return is then a random variable:
# each evaluation averages 10 rollouts.
defaults:
  - override /controller: feedback

variant:
  name: noise
  velocity_noise: 0.1
  known_goal: true
train:
  eval_rollouts: 10
controller:
  # The arrival radius must exceed what the noise scatters in one control interval (std
  # 0.1 x v_max x 0.05 s = 0.005 per axis), or a move rarely ends within δ and runs to its
  # timeout: with the puddle worlds' δ = 0.005 the maze's noisy runs ended 55.3 % from the
  # optimum against 20.3 % at 0.01 (10 seeds). So 0.01 under noise.
  delta: 0.01
