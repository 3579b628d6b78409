# The planar 3-link arm reaching under static stability constraints (paper Sec. 5.2, Fig. 4),
# exactly as ../shared/spec/tasks.md defines it; the layout (obstacles, start, goal) is chosen
# here. Lengths in metres, angles in radians, masses in kg.
#
# Chosen layout: a thin bar of two obstacles above the robot, beyond the reach of the elbow,
# with a 0.25 m gap. The start holds the arm up to the right under the bar; the goal is
# above the bar's left part. The optimal route (oracle) rotates the arm and straightens it
# through the gap; with the gap blocked the arm must swing around the left end of the
# top-left obstacle, reaching up and out, which is longer and leaves the neutral zone
# (README: both oracle numbers).
defaults:
  - arm_schema

start: [0.2, 0.4, 0.1]                  # q1, q2, q3: tip at (1.07, 0.50), under the bar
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
