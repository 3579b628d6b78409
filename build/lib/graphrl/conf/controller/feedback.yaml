# Straight line at full speed, re-aimed at the target every control interval.
defaults:
  - straight
  - _self_

feedback: true
