"""The best return a PS grid allows: why prioritized sweeping stays where it stays.

PS (`graphrl.agents.baselines.ps`) moves from its state to the centre of one of the
3^d - 1 cells around it. However well it learns, its policy is a path through cell
centres. The grid optimum is the best such path: a shortest path over the moves from the
start to a neighbouring cell's centre and from every centre to its neighbours' centres,
each costed in the hidden world (the time integral of the cost rate along the straight
segment at full speed, infinite where it collides), to a centre in the goal (the world
checks the goal when a move ends, and PS gives such a centre the value 0). That path,
replayed in the hidden world as a policy (`graphrl.oracle.replay`), is the return a
perfect model of the grid would give. Where a contact stops a move, PS goes on from the
state it stopped at, which this model leaves out: there it is only the best path of
collision-free centre-to-centre moves. Analysis only: it reads the hidden world, as the
oracle does; no agent sees it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import dijkstra

from graphrl.agents.common.grid import UniformGrid
from graphrl.oracle import replay
from graphrl.oracle.path import segment_costs
from graphrl.tasks.registry import Task

CHUNK = 20_000  # segments costed at once (memory: up to about 70 points each)


@dataclass(frozen=True)
class GridOptimum:
    cells_per_axis: int
    planned_return: float     # minus the shortest path's cost, as costed segment by segment
    replayed_return: float    # that path driven by the task's controller (-inf: it failed)
    waypoints: np.ndarray     # the start, then the cell centres it visits


def grid_optimum(task: Task, cells_per_axis: int, resolution: float = 0.005) -> GridOptimum:
    """The best path through cell centres that PS on this grid could follow (module doc)."""
    prior = task.prior
    grid = UniformGrid(prior.lo, prior.hi, cells_per_axis)
    n = grid.n_cells
    start, terminal = n, n + 1  # graph nodes: the cells, the start state, the goal
    src, dst = np.nonzero(grid.neighbour >= 0)
    dst = grid.neighbour[src, dst]
    first = grid.neighbour[grid.cell_of(prior.start)]
    first = first[first >= 0]
    a = np.vstack([grid.centres[src], np.repeat(prior.start[None], len(first), axis=0)])
    b = np.vstack([grid.centres[dst], grid.centres[first]])
    tails = np.r_[src, np.full(len(first), start)]
    heads = np.r_[dst, first]
    cost = np.concatenate([segment_costs(a[i:i + CHUNK], b[i:i + CHUNK], task.cost_rate,
                                         task.blocked, prior.v_max, resolution)
                           for i in range(0, len(a), CHUNK)])
    # a centre in the goal is terminal: the episode ends there (PS never moves on from it)
    in_goal = np.asarray(prior.in_goal(grid.centres), dtype=bool)
    ok = np.isfinite(cost) & ~np.r_[in_goal[src], np.zeros(len(first), dtype=bool)]
    goals = np.flatnonzero(in_goal)
    rows = np.r_[tails[ok], goals]
    cols = np.r_[heads[ok], np.full(len(goals), terminal)]
    # explicit zeros stay edges in a csgraph, so the goal centres' zero exits count
    m = sp.csr_matrix((np.r_[cost[ok], np.zeros(len(goals))], (rows, cols)),
                      shape=(n + 2, n + 2))
    dist, pred = dijkstra(m, directed=True, indices=start, return_predecessors=True)
    if not np.isfinite(dist[terminal]):
        return GridOptimum(cells_per_axis, float("-inf"), float("-inf"), prior.start[None])
    nodes = [int(pred[terminal])]
    while nodes[-1] != start:
        nodes.append(int(pred[nodes[-1]]))
    waypoints = np.vstack([prior.start, grid.centres[nodes[::-1][1:]]])
    return GridOptimum(cells_per_axis, -float(dist[terminal]), replay(task, waypoints),
                       waypoints)
