# hydra/launcher=slurm: each multirun job is one SLURM job (an array job per sweep), through
# hydra-submitit-launcher (`pip install graphrl[slurm]`). Every key below can be overridden
# on the command line, e.g.
#   graphrl train -m experiment=fig3a hydra/launcher=slurm hydra.launcher.partition=cpu \
#       hydra.launcher.timeout_min=120 hydra.launcher.cpus_per_task=2
# `hydra/launcher=submitit_slurm` is the plugin's own config, without these defaults.
# Results do not depend on the launcher: every job seeds its generators from its config.
defaults:
  - submitit_slurm
  - _self_

# the partition (queue) to submit to; null: the cluster's default partition
partition: ${oc.env:GRAPHRL_SLURM_PARTITION,null}
# wall-clock limit per job, in minutes: the longest default runs (the arm, Fig. 5) take
# about 5 min on one core; 60 leaves room for a slow node
timeout_min: 60
# a run is single-threaded (train.yaml sets OMP_NUM_THREADS=1)
cpus_per_task: 1
mem_gb: 4                # the arm's oracle needs about 2 GB
# at most this many jobs of a sweep run at once
array_parallelism: 256
# where submitit keeps each job's submission script and logs (%j: the SLURM job id)
submitit_folder: ${hydra.sweep.dir}/.submitit/%j
# e.g. ["module load python", "source .venv/bin/activate"]: run before each job
setup: null
