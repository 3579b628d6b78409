# The planar 3-link arm reaching under static stability constraints (paper Sec. 5.2, Fig. 4),
# exactly as docs/tasks.md defines it; the layout (obstacles, start, goal) is chosen
# here. Lengths in metres, angles in radians, masses in kg.
#
# Chosen layout: a thin bar of two obstacles above the robot, beyond the reach of the elbow,
# with a 0.25 m gap. The arm starts folded, its tip under the gap; the goal is above the
# bar's left part. The optimal route (oracle) unfolds the arm up through the gap and bends
# the hand over the top-left obstacle; with the gap blocked the arm must swing around the
# left end of the top-left obstacle, which is much longer (task=arm3_blocked).
# The straight joint-space line to the nearest goal configuration (what V̂ suggests)
# hits the bar, so the agent has to find the passage.
defaults:
  - arm3_schema
  # the arm-scaled graph agent (and its schedules) unless the command line names another
  - override /agent@_global_.agent: graph_arm

start: [0.5, 2.4, 0.9]                  # q1, q2, q3: folded, the tip at (-0.20, 0.24)
goal: {center: [-0.37, 0.9], radius: 0.08}   # the tip's goal disk, above the top-left obstacle
obstacles:
  - {lo: [-0.5, 0.63], hi: [-0.25, 0.7]}     # top-left obstacle
  - {lo: [0.0, 0.63], hi: [1.3, 0.7]}        # top-right obstacle, beyond reach at its right end
link_lengths: [0.5, 0.5, 0.2]           # upper arm, fore arm, hand
link_masses: [0.2, 0.1, 0.05]           # each at its link's midpoint
body_mass: 1.0                          # point mass at the origin
joint_lo: [-3.141592653589793, -2.5, -2.5]   # no wrap-around
joint_hi: [3.141592653589793, 2.5, 2.5]
neutral: [0.2, 0.1]                     # half-widths of the neutral zone of the CoM
support: [0.3, 0.15]                    # half-widths of the support polygon
stability_weight: 10.0
v_max: 1.0                              # rad/s, on the Euclidean norm of q̇
# Chosen: the optimal route takes about 3 s; 30 s leaves room for an exploratory episode
# in the 3-D joint space without one lost episode eating much of the budget.
max_episode_time: 30.0
# The oracle's 3-D grids (points on the longest side): the finest a full grid allows in
# 24 GiB of memory.
oracle_grids: [161, 241, 321]
# ... which converge only at first order here (staircased obstacles narrow the passage), so
# the oracle also solves a box around the optimised path (padded by 0.2 rad on every side),
# on grids of spacing 0.01, 0.01/√2 and 0.005 rad (the last about 11 M nodes), and
# extrapolates them (docs/results.md gives both methods' numbers)
oracle_corridor: [0.01, 0.007071, 0.005]
oracle_corridor_pad: 0.2
# The local controller's δ (controller/straight.yaml), in radians: about 0.6 degrees per
# joint.
controller_delta: 0.01
