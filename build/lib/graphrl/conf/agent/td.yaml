# Sarsa(λ) with tile coding, the TD reference of the paper (Sec. 5.1: "needs several
# thousands of episodes to converge ... not considered for comparison"). Settings follow
# Sutton & Barto's tile-coded Sarsa(λ) mountain-car examples: α = 0.5 split over the
# tilings, λ = 0.9, replacing traces, zero (optimistic) weights and ε = 0, γ = 1.
defaults:
  - td_schema

name: td
n_tilings: 8          # 8 offset tilings: a resolution of an eighth of a tile, cheap updates
# 10 tiles per axis: a tile (0.1) is a puddle radius, fine enough to see the puddles,
# coarse enough to generalise over the ~25 steps of one traversal.
tiles_per_axis: 10
alpha: 0.5            # step size of the whole estimate (α / n_tilings per weight)
lam: 0.9              # trace decay λ
epsilon: 0.0          # zero weights are optimistic (every return is negative) and explore
# Control duration of one step: 0.05 s is the controller interval and the classic
# puddle-world step length (0.05 at v_max = 1); 0.1 s learned no better (measured).
dt: 0.05
