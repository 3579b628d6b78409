# @package _global_
# The sweep that chose graph_paper's ε (line 13's "e.g. ε-greedy"): ε in {0, 0.05, 0.1,
# 0.2}, 5 seeds, on the maze and the classic world; picked by the median final gap
# (docs/extras.md).   graphrl train -m experiment=graph_paper_epsilon
defaults:
  - override /agent: graph_paper

progress: false
agent:
  name: graph_paper-eps${agent.epsilon}

hydra:
  sweeper:
    params:
      task: puddle_maze,puddle
      agent.epsilon: 0.0,0.05,0.1,0.2
      seed: range(5)
  sweep:
    dir: outputs/experiments/graph_paper_epsilon
    subdir: ${hydra:runtime.choices.task}/eps${agent.epsilon}_s${seed}
