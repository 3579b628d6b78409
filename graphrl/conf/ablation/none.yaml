# @package _global_
# No ablation: the agent as selected. The other files in this group each switch one of the
# graph agent's additions beyond Algorithm 1 off (experiment=ablation sweeps them).
