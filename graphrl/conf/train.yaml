# graphrl train: one run of an agent on a task. Every key can be overridden on the
# command line (`graphrl train task.penalty=200 seed=3`); `-m` sweeps.
defaults:
  - train_schema
  - agent: graph
  # after the agent: a task may choose the agent that suits its scale (task/arm3.yaml);
  # the command line still wins (`task=arm3 agent=ps_arm_fine`)
  - task: puddle
  - controller: straight
  - _self_
  # a variant (conf/variant/, `# @package _global_`) may also set the controller and the
  # evaluation, so it comes after this file's own values
  - variant: none
  # an ablation (conf/ablation/, `# @package _global_`) switches one of the graph agent's
  # additions off, after the agent's own values (experiment=ablation sweeps them)
  - ablation: none
  # an experiment config (conf/experiment/, `# @package _global_`) overrides all of the above
  - experiment: null
  # joblib, one job per core (conf/hydra/launcher/joblib_cores.yaml); on a cluster
  # hydra/launcher=slurm, on one machine also submitit_local
  - override hydra/launcher: joblib_cores

seed: 0
train:
  # Seconds of agent movement. The paper's Fig. 3 reports learning curves over training
  # time; this is enough for the graph agent to converge on puddle.
  max_training_time: 900
  max_episodes: 100000
  eval_every: 5
  eval_rollouts: 1   # averaged rollouts per evaluation (the noise experiment uses more)
  # also evaluate once training time passes each multiple of this many seconds (null:
  # every eval_every episodes only; Fig. 5 and both Fig. 3(a) sweeps set it)
  eval_every_time: null
oracle:
  # grid points on the longest side, coarse to fine (the finest two are compared);
  # null: the task's own `oracle_grids`
  resolutions: null
  cache_dir: outputs/.cache/oracle  # relative to the directory graphrl was started from
snapshots:            # save the graph during training (Fig. 2): at these training times,
  times: []           # and when the greedy policy first reaches the goal
  first_goal: true
  # and a graph agent's picture (nodes, traversed edges, greedy path) every this many
  # seconds of training time, for `graphrl animate`; null: none. Chosen: 11 frames over the
  # 900 s budget, about 0.4 MB of snapshots per run and no measurable run time (~2 % CPU)
  every: 75
progress: true

hydra:
  callbacks:
    # in a multirun, one "sweep: k of N jobs done" line as each job ends
    sweep_progress:
      _target_: graphrl.app.callbacks.SweepProgress
  job:
    name: train
    env_set:
      OMP_NUM_THREADS: "1"       # one BLAS thread per worker
      OPENBLAS_NUM_THREADS: "1"
      MKL_NUM_THREADS: "1"
  run:
    dir: outputs/runs/${now:%Y-%m-%d}/${now:%H-%M-%S-%f}_${hydra:runtime.choices.task}_${hydra:runtime.choices.agent}_s${seed}
  sweep:
    dir: outputs/multirun/${now:%Y-%m-%d}/${now:%H-%M-%S}
    subdir: ${hydra.job.num}_${hydra:runtime.choices.agent}_s${seed}
