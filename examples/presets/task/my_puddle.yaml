# A puddle world of your own: graphrl's `puddle` preset, then only the keys that change.
defaults: [puddle, _self_]

start: [0.2, 0.2]
penalty: 100.0
puddles:
  - {a: [0.3, 0.5], b: [0.7, 0.5], radius: 0.1}
