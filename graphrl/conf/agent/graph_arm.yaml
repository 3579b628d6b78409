# The graph agent with its lengths scaled to the arm's joint space (radians; the joint box
# is 2π x 5 x 5, against the puddle world's 1 x 1). `task=arm3` selects it.
defaults:
  - graph
  - override schedule: arm
  - _self_

name: graph_arm
# the cost varies over tenths of a radian, and obstacles are excluded by contact, not by
# the GP's smoothing
beta: 0.15
neighbour_radius: 0.35  # a little more than the longest early step (0.3 rad)
additions:
  shortcuts:
    region: segment     # the triangle and sides measured worse on the arm
    detours: false
    goal_chord: never   # measured in the puddle worlds only
  blocked_cones:
    contact_angle: 45.0  # moves pressing into a contact state reached before
  path_refinement: null  # measured worse on the arm, where the gap is the route
