# The graph agent's exploration schedules over training episodes (exponential
# interpolation from `start` to `end` over `episodes`, constant afterwards). Selected by the
# agent preset (`agent/schedule=arm` on the command line); values by
# `agent.schedule.t_min.start=...`.

# θσ: targets scoring within θσ of the best one are exploration terminals (Sec. 4.3).
theta_sigma: {start: 0.1, end: 0.1, episodes: 1}
# θexp_min: candidates with GP variance at or below it are rejected; falling over the
# episodes lets the graph refine where it already has nodes (Sec. 4.2).
theta_exp_min: {start: 0.5, end: 0.005, episodes: 150}
# N_t candidates per visit, and the range of the sampled step durations (Sec. 4.1):
# coarse, long steps first, then short ones to fine-tune the path.
n_candidates: {start: 10, end: 5, episodes: 150}
t_min: {start: 0.05, end: 0.005, episodes: 150}
t_max: {start: 0.12, end: 0.025, episodes: 150}
