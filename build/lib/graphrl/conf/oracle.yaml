# graphrl oracle: the optimal return of a task by second-order fast marching. It takes the
# same overrides as `graphrl train` (task, variant, experiment, ...) and computes the
# optimum that run would be measured against; the agent part of the config is not used.
defaults:
  - train
  - _self_

hydra:
  job:
    name: oracle
  run:
    dir: outputs/oracle/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}_${hydra:runtime.choices.task}
