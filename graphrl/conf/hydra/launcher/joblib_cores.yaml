# The default launcher (train.yaml): multirun jobs run in parallel on this machine, one
# process per core (joblib); each seeds its own generators from its config, so results do
# not depend on n_jobs, nor on the launcher (hydra/launcher=slurm, submitit_local).
defaults:
  - joblib
  - _self_

n_jobs: ${oc.env:GRAPHRL_JOBS,-1}   # -1: one job per core
