# graphrl oracle: the optimal return of a task by second-order fast marching.
defaults:
  - oracle_schema
  - task: puddle
  - controller: straight
  - _self_
  - variant: none

oracle:
  resolutions: null   # null: the task's default grids (see train.yaml)
  cache_dir: outputs/.cache/oracle

hydra:
  job:
    name: oracle
  run:
    dir: outputs/oracle/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}_${hydra:runtime.choices.task}
