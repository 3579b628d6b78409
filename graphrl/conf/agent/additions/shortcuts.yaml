# Extra candidates between a best-path node's successor and the chord that skips it,
# exempt from line 8's density test (docs/additions.md, "shortcuts").
shortcuts:
  candidates: 1      # per visit of a best-path node
  span: 2            # the chord p_i -> p_{i+k}, k drawn from 2..span (2: always p_{i+2})
  new_states: true   # each farther than δ from every node: one within δ is that node (line 20)
  # where the segment has no new state, half the draws in the path triangle and half on
  # its two path sides (segment | triangle | segment_or_triangle | segment_or_triangle_sides)
  region: segment_or_triangle_sides
  detours: true      # one more beside a path edge that cost more than r̂
  spacing: 0.01      # each farther than this from the path's nodes (null: δ)
  # ... and δ once the schedules end: the route is found, only its nodes' places improve
  final_spacing: ${controller.delta}
  # on a straight final leg, chords to the nearest goal state once the schedules end
  # (never | always | final)
  goal_chord: final
