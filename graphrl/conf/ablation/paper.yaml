# @package _global_
# Algorithm 1 as written (agent=graph_paper), as one entry of the ablation sweep.
defaults:
  - override /agent: graph_paper
