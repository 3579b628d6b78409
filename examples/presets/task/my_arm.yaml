# An arm layout of your own: graphrl's `arm3` preset (which also selects the arm-scaled
# graph agent), then only the keys that change.
defaults: [arm3, _self_]

obstacles:
  - {lo: [-0.5, 0.63], hi: [1.3, 0.7]}   # one bar, no gap: the arm has to go round it
stability_weight: 5.0
