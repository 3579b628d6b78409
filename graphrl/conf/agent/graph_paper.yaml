# Algorithm 1 as the paper writes it (Neumann, Pfeiffer & Maass 2007): no additions, and
# line 13's "stochastically (e.g. ε-greedy)" with ε > 0. `agent=graph` adds the additions.
defaults:
  - graph_schema
  - schedule: default
  - _self_

name: graph_paper
# β: kernel bandwidth of the exploration GP; half the puddle radius, so the GP does not
# smear a puddle's cost over the free space next to it
beta: 0.05
gp_neighbours: 10     # local GP on the 10 nearest nodes (kd-tree), not on all nodes
gp_noise: 0.001       # keeps the Gram matrix well conditioned for nodes closer than β
# ε of line 13, from a sweep over {0, 0.05, 0.1, 0.2} (experiment=graph_paper_epsilon)
epsilon: 0.05
# a little more than the longest early sampling step, so a new node links into the graph
neighbour_radius: 0.12
