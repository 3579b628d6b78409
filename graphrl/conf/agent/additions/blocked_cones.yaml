# A move blocked at once rules out the moves into its cone from nearby nodes: candidates,
# Q's items and untried edges (docs/additions.md, "blocked_cones").
blocked_cones:
  radius: 0.05          # from nodes this near where it was blocked (5 δ on the arm)
  angle: 45.0           # the cone's half-angle (degrees)
  # a move stopped part way by contact also blocks the moves past its stop in this cone
  # (null: off; in the puddle worlds nothing stops a move part way)
  contact_angle: null
