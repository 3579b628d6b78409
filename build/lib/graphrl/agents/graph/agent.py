"""Graph-based RL with adaptive state graphs: Algorithm 1 of Neumann, Pfeiffer & Maass (2007).

The agent sees a `Prior` (box, metric, start, goal test, local model, controller, V̂) and an
`EnvironmentInterface` (execute a controller, observe reached state, reward, duration).
Nothing in this module can reach puddles, obstacles or the reward function.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pyarrow as pa
from scipy.spatial import cKDTree

from graphrl.agents.common.policy import GreedyGraphPolicy, graph_tables
from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.common.stats import EpisodeStats, EpisodeTally
from graphrl.agents.graph.exploration import (
    EDGE,
    NODE,
    ExplorationQueue,
    local_gp,
    shortcut_points,
)
from graphrl.agents.graph.params import GraphAgentParams
from graphrl.agents.graph.planning import PrioritizedSweeping
from graphrl.agents.graph.schedule import Schedule
from graphrl.tasks.base import EnvironmentInterface, Prior, Transition


@dataclass(frozen=True)
class Action:
    """What the exploration policy chose at the current node."""

    target: np.ndarray
    node: int | None = None   # destination node of a real edge (or of an exploration edge)
    item: int | None = None   # exploration-queue item consumed by this action


class GraphAgent:
    name = "graph"

    def __init__(self, prior: Prior, params: GraphAgentParams, rng: np.random.Generator) -> None:
        self.prior, self.p, self.rng = prior, params, rng
        self.controller = prior.controller
        self.graph = StateGraph(prior.dim)
        self.queue = ExplorationQueue(prior.dim)
        self.in_set = np.zeros(0, dtype=bool)  # items within θσ of σ_max (terminals of V^exp)
        self._dirty_parents: set[int] = set()  # nodes whose exits must be re-set before replan
        # targets the controller could not move towards at all (motion blocked at once, e.g.
        # an arm in contact): an attempt is knowledge, so candidates there are not novel
        self.dead_ends = np.zeros((0, prior.dim))
        self._dead_tree: cKDTree | None = None
        # where a move was blocked at once, and its direction (see _blocked_cone)
        self.blocked_from = np.zeros((0, prior.dim))
        self.blocked_dir = np.zeros((0, prior.dim))
        self._blocked_tree: cKDTree | None = None
        self._node_v_hat = np.zeros(0)  # V̂ at each node, computed once (see _add_node)
        # V and V^exp: cost-to-go over every edge (optimistic ones included)
        self.V = PrioritizedSweeping(self._succ_all, self._pred_all)
        # V^exp: the same edges, but none out of a goal node, where every episode ends
        self.V_exp = PrioritizedSweeping(self._succ_exp, self._pred_exp)
        # C: path cost from the start over *visited* edges only (the graph read backwards)
        self.C = PrioritizedSweeping(self._pred_visited, self._succ_visited)
        self.episode = 0
        self.training_time = 0.0
        self._path_cache: tuple[np.ndarray, np.ndarray] = (np.zeros(0, np.int64), np.zeros(0))
        self._add_node(prior.start)
        self.C.set_exit(0, 0.0)

    # graph views handed to the planners ------------------------------------------------
    def _succ_all(self, u: int):
        return self.graph.succ_cost[u].items()

    def _pred_all(self, v: int):
        return self.graph.pred_cost[v].items()

    def _succ_exp(self, u: int):
        return () if self.graph.in_goal[u] else self.graph.succ_cost[u].items()

    def _pred_exp(self, v: int):
        g = self.graph
        if not g.n_goal_pred[v]:
            return g.pred_cost[v].items()
        return ((u, c) for u, c in g.pred_cost[v].items() if not g.in_goal[u])

    def _pred_visited(self, v: int):
        g = self.graph
        return ((u, -g.reward[e]) for u, e in g.pred[v].items() if g.visited[e])

    def _succ_visited(self, u: int):
        g = self.graph
        return ((v, -g.reward[e]) for v, e in g.succ[u].items() if g.visited[e])

    def _edge_changed(self, u: int, v: int, visited: bool) -> None:
        self.V.edge_changed(u, v)
        self.V_exp.edge_changed(u, v)
        if visited:
            self.C.edge_changed(v, u)

    # values (rewards, not costs) --------------------------------------------------------
    def value(self, nodes) -> np.ndarray:
        return -self.V.costs()[nodes]

    def path_value(self, nodes) -> np.ndarray:
        """c(x^S, x): return of the best path from the start over visited edges."""
        return -self.C.costs()[nodes]

    # schedules ----------------------------------------------------------------------------
    def _sched(self, s: Schedule) -> float:
        return s(self.episode)

    # Algorithm 1 ----------------------------------------------------------------------------
    def train_episode(self, env: EnvironmentInterface, max_episode_time: float,
                      time_left: float) -> EpisodeStats:
        state = env.reset()
        x = 0  # the start node
        tally = EpisodeTally()
        while (not bool(self.prior.in_goal(state)) and tally.duration < max_episode_time
               and tally.duration < time_left):
            # lines 5-11: N_t candidates, scored and filtered as one batch
            candidates = self.sample_new_node(x)
            n_random = len(candidates)
            if self.p.shortcut_candidates > 0:
                candidates = np.vstack([candidates, self._shortcut_candidates(x)])
            sigma, var, exit_value = self.exploration_score(candidates, x)
            keep = var > self._sched(self.p.schedule.theta_exp_min)
            # a shortcut lies next to the node it would replace, so its variance is low by
            # construction: the density test would reject nearly every one
            keep[n_random:] = True
            self.insert_exploration_nodes(x, candidates[keep], sigma[keep], exit_value[keep])
            self.prune_blocked(x)
            self.replan()                                     # line 12
            action = self.select_action(x, state)             # line 13
            tr = env.execute(self.controller, action.target)  # lines 14-15
            x = self.incorporate(x, action, tr)               # lines 16-26
            state = tr.state
            tally.add(tr)
        self.episode += 1
        self.training_time += tally.duration
        return tally.stats(self.prior.in_goal(state))

    def sample_new_node(self, x: int) -> np.ndarray:
        """N_t candidates x̃ = f̂(x, u) held for t, u uniform in U, t uniform in [t_min, t_max]."""
        n = max(1, int(round(self._sched(self.p.schedule.n_candidates))))
        d = self.prior.dim
        t_lo, t_hi = self._sched(self.p.schedule.t_min), self._sched(self.p.schedule.t_max)
        t = self.rng.uniform(min(t_lo, t_hi), max(t_lo, t_hi), n)
        direction = self.rng.normal(size=(n, d))
        direction /= np.linalg.norm(direction, axis=1, keepdims=True)
        speed = self.prior.v_max * self.rng.uniform(size=n) ** (1.0 / d)  # uniform in the ball
        here = self.graph.positions[x]
        cand = self.prior.local_model(here, direction * speed[:, None], t)
        if self.prior.goal_known and self.p.goal_bias:
            # goal bias (as in RRT): once the known goal region is within one longest step,
            # also propose its nearest state, so a small goal is not missed by chance
            reach = t_hi * self.prior.v_max
            if float(self.prior.goal.distance(here)) <= reach:
                near = self.prior.goal.nearest_point(here)
                if float(self.prior.distance(near, here)) <= self.controller.delta:
                    # on the goal's doorstep: aim deeper, or the target is x itself
                    near = self.prior.goal.nearest_point(here, margin=2 * self.controller.delta)
                cand = np.vstack([cand, near[None]])
        keep = self.prior.in_box(cand)  # the box is part of the prior
        # a target within δ of x is x itself for the controller: no new state
        keep &= self.prior.distance(cand, here) > self.controller.delta
        keep &= ~self._blocked_cone(here, cand)
        return cand[keep]

    def prune_blocked(self, x: int) -> None:
        """Drop the untried moves from x into a direction seen blocked at once nearby:
        exploration targets leave Q, optimistic edges leave the graph (as if tried)."""
        if not len(self.blocked_from):
            return
        g, q = self.graph, self.queue
        here = g.positions[x]
        items = [i for i in q.by_parent.get(x, ()) if q.active[i]]
        if items:
            ids = np.array(items)
            pos = np.where((q.kind[ids] == NODE)[:, None], q.pos[ids],
                           g.positions[np.asarray(g.dst)[np.maximum(q.edge[ids], 0)]])
            dead = ids[self._blocked_cone(here, pos)]
            if len(dead):
                self._dirty_parents |= q.deactivate(dead)
        untried = [j for j, e in g.succ[x].items() if not g.visited[e]]
        if untried:
            for j in np.array(untried)[self._blocked_cone(here, g.positions[untried])]:
                g.remove_edge(x, int(j))
                self._edge_changed(x, int(j), False)

    def _blocked_cone(self, origin: np.ndarray, targets: np.ndarray) -> np.ndarray:
        """Whether moving from `origin` to each target repeats a move seen blocked at once.

        An obstacle that stops a move dead stops every move into it from nearby states, and
        the blocked directions there form (locally) a half-space around the one observed.
        """
        blocked = np.zeros(len(targets), dtype=bool)
        if not len(self.blocked_from) or not len(targets):
            return blocked
        if self._blocked_tree is None or self._blocked_tree.n != len(self.blocked_from):
            self._blocked_tree = cKDTree(self.blocked_from)
        near = self._blocked_tree.query_ball_point(origin, self.p.dead_end_radius)
        if not near:
            return blocked
        step = targets - origin
        length = np.linalg.norm(step, axis=1, keepdims=True)
        cos = (step / np.maximum(length, 1e-12)) @ self.blocked_dir[near].T
        return np.max(cos, axis=1) > np.cos(np.radians(self.p.dead_end_angle))

    def _shortcut_candidates(self, x: int) -> np.ndarray:
        """Candidates between x's successor on the best path and the chord that skips it.

        Random steps from the path's nodes refine the path only by chance, and late in
        training they are short. From p_i = x, the straight chord to p_{i+2} (or to the
        nearest goal state once p_{i+1} is a goal node) is the shortcut a smoother path
        would take. Points a random fraction of the way from p_{i+1} towards that chord are
        scored by σ like any candidate, so the agent visits them only when they promise a
        better return; where the chord cuts into an obstacle, the shorter fractions still
        approach its edge.
        """
        none = np.zeros((0, self.prior.dim))
        path = self.best_path()
        where = np.flatnonzero(path[:-1] == x)
        if not len(where):
            return none
        i = int(where[0])
        pos = self.graph.positions
        a, m = pos[path[i]], pos[path[i + 1]]
        if i + 2 < len(path):
            b = pos[path[i + 2]]
        elif self.prior.goal_known:
            b = self.prior.goal.nearest_point(a)
        else:
            return none
        pts = shortcut_points(a, m, b, self.rng.uniform(size=self.p.shortcut_candidates))
        delta = self.controller.delta
        # within δ of a or of m a point is a state the path already has
        return pts[self.prior.in_box(pts) & (self.prior.distance(pts, a) > delta)
                   & (self.prior.distance(pts, m) > delta)]

    def best_path(self) -> np.ndarray:
        """Nodes of the best known start-to-goal path over visited edges (the task policy's).

        Read backwards from the goal node with the best c(x^S, ·); cached while the path
        costs along it are unchanged, which is all a backtrack depends on.
        """
        g = self.graph
        c = self.C.costs()
        goals = np.flatnonzero(g.in_goal)
        goals = goals[np.isfinite(c[goals])]
        if not len(goals):
            return np.zeros(0, dtype=np.int64)
        end = int(goals[np.argmin(c[goals])])
        path, cost = self._path_cache
        if len(path) and path[-1] == end and np.array_equal(c[path], cost):
            return path
        nodes = [end]
        while nodes[-1] != 0 and len(nodes) <= g.n_nodes:
            v = nodes[-1]
            # the predecessor a shortest path came through: ties go to the smaller id
            best = min(self._pred_visited(v), key=lambda uc: (c[uc[0]] + uc[1], uc[0]),
                       default=None)
            if best is None:
                break
            nodes.append(best[0])
        path = np.asarray(nodes[::-1], dtype=np.int64)
        self._path_cache = (path, c[path].copy())
        return path

    def gp_predict(self, points: np.ndarray):
        """V̂ posterior from the task values V of the nearest nodes (local GP)."""
        g = self.graph
        _, idx = g.k_nearest(points, self.p.gp_neighbours)
        train_x = g.positions[idx]
        prior_train = self._node_v_hat[idx]
        train_y = self.value(idx)
        # nodes that cannot reach any terminal carry no information beyond the prior
        train_y = np.where(np.isfinite(train_y), train_y, prior_train)
        return local_gp(points, train_x, train_y, self.prior.optimistic_value(points),
                        prior_train, self.p.beta, self.p.gp_noise)

    def exploration_score(self, candidates: np.ndarray, parent: int):
        """σ(x̃) = c(x^S, x̃) + V̂(x̃) and var_σ(x̃); also the reward of the exploration edge."""
        return self._score(candidates, np.full(len(candidates), parent))

    def _score(self, candidates: np.ndarray, parent: np.ndarray):
        if not len(candidates):
            return np.zeros(0), np.zeros(0), np.zeros(0)
        pred = self.gp_predict(candidates)
        # with an unknown goal only visited states may be tested for membership
        in_goal = (self.prior.in_goal(candidates) if self.prior.goal_known
                   else np.zeros(len(candidates), dtype=bool))
        # V̂ is an upper bound; the GP may only refine it downwards (its weights can
        # extrapolate above it), and the value-to-go inside the goal is exactly 0
        v_hat = np.where(in_goal, 0.0,
                         np.minimum(pred.mean, self.prior.optimistic_value(candidates)))
        var = pred.var
        if np.any(in_goal):
            # a goal state's value is known, so non-goal nodes around it say nothing about
            # whether reaching the goal there is new: measure its density among goal nodes
            goals = self.graph.positions[np.flatnonzero(self.graph.in_goal)]
            var = np.where(in_goal, self._variance_near(candidates, goals), var)
        if len(self.dead_ends):
            var = np.minimum(var, self._dead_end_variance(candidates))
        r_hat = -self.controller.planned_duration(self.graph.positions[parent], candidates)
        exit_value = r_hat + v_hat
        sigma = self.path_value(parent) + exit_value
        return sigma, var, exit_value

    def _dead_end_variance(self, points: np.ndarray) -> np.ndarray:
        """GP variance at each point given the nearest dead ends (a variance-only local GP)."""
        if self._dead_tree is None or self._dead_tree.n != len(self.dead_ends):
            self._dead_tree = cKDTree(self.dead_ends)
        k = min(self.p.gp_neighbours, len(self.dead_ends))
        _, idx = self._dead_tree.query(points, k=k)
        train = self.dead_ends[np.asarray(idx).reshape(len(points), k)]
        zeros = np.zeros(train.shape[:2])
        return local_gp(points, train, zeros, np.zeros(len(points)), zeros, self.p.beta,
                        self.p.gp_noise).var

    def _variance_near(self, points: np.ndarray, known: np.ndarray) -> np.ndarray:
        """GP variance at each point given only its nearest `known` state."""
        if not len(known):
            return np.ones(len(points))
        d2 = np.min(np.sum((points[:, None, :] - known[None]) ** 2, axis=-1), axis=1)
        k = np.exp(-d2 / (2 * self.p.beta ** 2))
        return 1.0 - k * k / (1.0 + self.p.gp_noise)

    def insert_exploration_nodes(self, parent: int, candidates: np.ndarray,
                                 sigma: np.ndarray, exit_value: np.ndarray) -> None:
        if len(candidates):
            self.queue.push(NODE, parent, candidates, sigma, exit_value)
            self._dirty_parents.add(parent)

    def replan(self) -> None:
        """Re-plan C, V, the exploration targets within θσ, then V^exp (all incremental)."""
        self.C.replan()
        self._refresh_exits(rescore=self.p.rescore_targets)
        self.V.replan()
        # V's exits are final now: re-scoring again would leave V stale until the next step
        self._refresh_exits()
        self.V_exp.replan()

    def _refresh_exits(self, rescore: bool = False) -> None:
        q = self.queue
        if len(self.in_set) < q.n:
            self.in_set = np.concatenate([self.in_set, np.zeros(q.n - len(self.in_set), bool)])
        theta = self._sched(self.p.schedule.theta_sigma)
        if rescore:
            self._rescore_current_targets()
        path_value = self.path_value(slice(None))
        while True:
            ids = q.active_ids()
            if not len(ids):
                new_set = np.zeros(q.n, dtype=bool)
                break
            # σ = c(x^S, parent) + exit reward: the path part follows the visited graph as it
            # improves; the exit reward (V̂ or V at insertion) stays as it was scored
            q.sigma[ids] = path_value[q.parent[ids]] + q.exit_value[ids]
            sigma_max = q.sigma[ids].max()
            new_set = np.zeros(q.n, dtype=bool)
            new_set[ids[q.sigma[ids] >= sigma_max - theta]] = True
            stale = self._stale_edge_items(np.flatnonzero(new_set & (q.kind[: q.n] == EDGE)))
            if not len(stale):
                break
            self._dirty_parents |= q.deactivate(stale)
        changed = np.flatnonzero(new_set != self.in_set[: q.n])
        self._dirty_parents |= set(q.parent[changed].tolist())
        self.in_set = new_set
        for p in sorted(self._dirty_parents):
            goal = 0.0 if self.graph.in_goal[p] else None
            best_node = q.best_exit(p, q.kind == NODE)[0]
            best_exp = q.best_exit(p, self.in_set)[0]
            self.V.set_exit(p, goal if goal is not None else _cost(best_node))
            # §4.4: V^exp has *only* the targets within θσ of σ_max as terminals, so the
            # exploration policy keeps refining around the best known route
            self.V_exp.set_exit(p, _cost(best_exp))
        self._dirty_parents = set()

    def _rescore_current_targets(self) -> None:
        """Re-score the exploration nodes that are current targets with today's V.

        A score is computed when a candidate is created; by the time the agent heads for
        it, nearby nodes may have shown that region to be worse. Re-scoring only the few
        targets within θσ keeps the planners' exits nearly fixed (no feedback loop through
        the whole queue) while the agent stops travelling to targets it already knows are bad.
        """
        q = self.queue
        n = min(len(self.in_set), q.n)
        ids = np.flatnonzero(self.in_set[:n] & q.active[:n] & (q.kind[:n] == NODE))
        if not len(ids):
            return
        _, var, exit_value = self._score(q.pos[ids], q.parent[ids])
        changed = exit_value != q.exit_value[ids]
        q.exit_value[ids] = exit_value
        self._dirty_parents |= set(q.parent[ids[changed]].tolist())
        self._dirty_parents |= q.deactivate(ids[var <= self._sched(self.p.schedule.theta_exp_min)])

    def _stale_edge_items(self, items: np.ndarray) -> np.ndarray:
        """Exploration edges already traversed, deleted, or no longer a shortcut."""
        g, q = self.graph, self.queue
        stale = []
        for i in items:
            e = int(q.edge[i])
            if not g.alive[e] or g.visited[e]:
                stale.append(i)
                continue
            a, b = g.src[e], g.dst[e]
            if self.path_value(a) + g.reward[e] <= self.path_value(b):
                stale.append(i)
        return np.asarray(stale, dtype=np.int64)

    def select_action(self, x: int, state: np.ndarray) -> Action:
        """ε-greedy on V^exp over real out-edges and the exploration targets rooted here."""
        g, q = self.graph, self.queue
        options: list[tuple[float, Action]] = []
        v_exp = -self.V_exp.costs()
        for j, e in g.succ[x].items():
            options.append((g.reward[e] + v_exp[j], Action(g.positions[j], node=j)))
        for i in q.by_parent.get(x, ()):
            if q.active[i] and self.in_set[i]:
                if q.kind[i] == NODE:
                    options.append((q.exit_value[i], Action(q.pos[i].copy(), item=i)))
                else:
                    j = g.dst[int(q.edge[i])]
                    options.append((q.exit_value[i], Action(g.positions[j], node=j, item=i)))
        delta = self.controller.delta

        def moves(o: tuple[float, Action]) -> bool:
            # a target within δ of the actual state is "reached" without moving: a
            # zero-time transition that would let the agent cycle without the clock running
            return np.isfinite(o[0]) and float(self.prior.distance(o[1].target, state)) > delta

        finite = [o for o in options if moves(o)]
        if not finite:
            # no exploration target is reachable: follow the task policy instead
            v = -self.V.costs()
            finite = [o for o in ((g.reward[e] + v[j], Action(g.positions[j], node=j))
                                  for j, e in g.succ[x].items()) if moves(o)]
        if not finite:
            # nothing known leads anywhere: step to a random neighbour state
            cand = self.sample_new_node(x)
            target = cand[0] if len(cand) else self.prior.start
            return Action(np.asarray(target, dtype=float))
        if self.rng.uniform() < self.p.epsilon:
            return finite[int(self.rng.integers(len(finite)))][1]
        best = int(np.argmax([o[0] for o in finite]))
        return finite[best][1]

    def incorporate(self, x: int, action: Action, tr: Transition) -> int:
        """Lines 16-26: edge replacement, insert_new_node, update_edge, replan."""
        g = self.graph
        delta = self.controller.delta
        if action.item is not None:
            self._dirty_parents |= self.queue.deactivate(np.array([action.item]))
        if tr.duration <= 0.0:
            return x  # nothing happened: no edge was traversed
        reached = tr.state
        if self.prior.distance(g.positions[x], reached) <= delta:
            # blocked at once: remember the target and the direction, so the exploration
            # looks elsewhere
            self.dead_ends = np.vstack([self.dead_ends, action.target[None]])
            step = action.target - g.positions[x]
            self.blocked_from = np.vstack([self.blocked_from, g.positions[x][None]])
            self.blocked_dir = np.vstack([self.blocked_dir,
                                          (step / max(float(np.linalg.norm(step)), 1e-12))[None]])
        if action.node is not None:
            if self.prior.distance(g.positions[action.node], reached) <= delta:
                self.update_edge(x, action.node, tr.reward)
                return action.node
            e = g.edge_id(x, action.node)
            if e is not None:  # line 17: the controller cannot complete this edge
                visited = g.visited[e]
                g.remove_edge(x, action.node)
                self._edge_changed(x, action.node, visited)
        # line 18: x' = x̂', the state actually reached (also for exploration nodes)
        near, dist = g.nearest(reached)
        if dist <= delta:  # x̂' is a state we already know
            if near != x:
                self.update_edge(x, near, tr.reward)
            return near
        new = self.insert_new_node(reached, came_from=x)
        self.update_edge(x, new, tr.reward)
        self.C.replan()
        self.V.replan()
        self._insert_exploration_edges(new)
        return new

    def _add_node(self, x: np.ndarray) -> int:
        g = self.graph
        i = g.add_node(x, bool(self.prior.in_goal(x)))
        # V̂ at the nodes, once: the GP needs it at every training point of every query
        self._node_v_hat = np.append(self._node_v_hat, self.prior.optimistic_value(x[None]))
        for planner in (self.V, self.V_exp, self.C):
            planner.add_node()
        if g.in_goal[i]:
            self.V.set_exit(i, 0.0)
        return i

    def insert_new_node(self, x_new: np.ndarray, came_from: int) -> int:
        """Add x' with optimistic edges to and from every node within the radius.

        The node it was reached from is always a neighbour, however far: a controller that
        drove x -> x' can be asked to drive back, and without that edge a node reached by a
        long step would have no way out in the graph.
        """
        g = self.graph
        i = self._add_node(x_new)
        self._new_edges: list[int] = []
        near = set(g.within(x_new, self.p.neighbour_radius)) | {came_from}
        for j in sorted(near):
            if j == i:
                continue
            r_hat = -float(self.controller.planned_duration(g.positions[i], g.positions[j]))
            for a, b in ((i, j), (j, i)):
                self._new_edges.append(g.add_edge(a, b, r_hat, visited=False))
                self._edge_changed(a, b, visited=False)
        self._invalidate_exploration_nodes(x_new)
        return i

    def _invalidate_exploration_nodes(self, x_new: np.ndarray) -> None:
        """Drop exploration nodes whose GP variance has now fallen below θexp_min."""
        q = self.queue
        # beyond this distance from x' the single new training point cannot matter much
        near = q.node_items_near(x_new, 3.0 * self.p.beta)
        if not len(near):
            return
        var = self.gp_predict(q.pos[near]).var
        drop = near[var <= self._sched(self.p.schedule.theta_exp_min)]
        self._dirty_parents |= q.deactivate(drop)

    def update_edge(self, x: int, y: int, reward: float) -> None:
        g = self.graph
        e = g.edge_id(x, y)
        if e is None:
            e = g.add_edge(x, y, reward, visited=True)
        else:
            g.observe_edge(e, reward)
        self._edge_changed(x, y, visited=True)

    def _insert_exploration_edges(self, new: int) -> None:
        """§4.6: new edges that would shorten the visited path to their end node go on Q."""
        g = self.graph
        c = -self.C.costs()
        v = -self.V.costs()
        for e in self._new_edges:
            if not g.alive[e] or g.visited[e]:
                continue
            a, b = g.src[e], g.dst[e]
            if g.in_goal[a]:
                continue  # an episode ends at a goal node: an edge out of it is never taken
            if np.isfinite(c[a]) and c[a] + g.reward[e] > c[b] and np.isfinite(v[b]):
                exit_value = np.array([g.reward[e] + v[b]])
                self.queue.push(EDGE, a, g.positions[b][None], c[a] + exit_value, exit_value,
                                edge=np.array([e]))
                self._dirty_parents.add(a)
        self._new_edges = []

    # outputs ------------------------------------------------------------------------------
    def greedy_policy(self) -> GreedyGraphPolicy:
        return GreedyGraphPolicy.from_tables(self.tables(), self.prior)

    def size(self) -> tuple[int, int]:
        return self.graph.n_nodes, self.graph.n_edges

    @property
    def n_backups(self) -> int:
        return self.V.n_backups + self.V_exp.n_backups + self.C.n_backups

    def tables(self) -> dict[str, pa.Table]:
        g, q = self.graph, self.queue
        ids = q.active_ids()
        targets = {"kind": q.kind[ids].astype(np.int64), "parent": q.parent[ids],
                   "sigma": q.sigma[ids],
                   "in_theta_sigma": np.isin(ids, np.flatnonzero(self.in_set))}
        return graph_tables(g, value=-self.V.costs(), value_exp=-self.V_exp.costs(),
                            path_value=-self.C.costs(), targets=targets,
                            target_pos=q.pos[ids])


def _cost(exit_value: float | None) -> float | None:
    return None if exit_value is None else -exit_value
