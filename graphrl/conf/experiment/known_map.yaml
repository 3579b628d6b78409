# @package _global_
# Known-map planners, NOT learners: OMPL's RRT* and BIT* given the hidden world
# of each task, its return after 1, 10 and 60 s of planning wall time, each path replayed in
# the true world by the evaluation every agent gets. Needs the optional package ompl
# (pip install 'graphrl[ompl]'); `make figures` runs it only where ompl is importable.
#   graphrl train -m experiment=known_map
#   graphrl known-map outputs/experiments/known_map outputs/experiments/fig3a ...
progress: false

hydra:
  launcher:
    # one run at a time: the x-axis is wall time, which a second job on the same cores
    # would stretch
    n_jobs: 1
  sweeper:
    params:
      task: puddle,puddle_maze,arm3
      agent: ompl_rrtstar,ompl_bitstar
      seed: range(3)
  sweep:
    dir: outputs/experiments/known_map
    subdir: ${hydra:runtime.choices.task}/${hydra:runtime.choices.agent}_s${seed}
