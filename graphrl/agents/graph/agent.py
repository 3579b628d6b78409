"""Graph-based RL with adaptive state graphs: Algorithm 1 of Neumann, Pfeiffer & Maass (2007).

The agent sees a `Prior` (box, metric, start, goal test, local model, controller, V̂) and an
`EnvironmentInterface` (execute a controller, observe reached state, reward, duration).
Nothing in this package can reach puddles, obstacles or the reward function.

`GraphAgent.train_episode` is the loop of Algorithm 1; each section lives in a unit:

* sampling      §4.1 sample_new_node
* exploration   §4.2 exploration_score (local GP: σ, var_σ)
* queue         §4.3 insert_exploration_node: Q and its θσ targets
* planners      §4.4 replan: V, V^exp, c(x^S, ·)
* selection     §4.5 select the next edge from V^exp
* insertion     §4.6 insert_new_node, update_edge, exploration edges
* additions/    what goes beyond the paper, each behind its own switch (see its docstring)
"""

from __future__ import annotations

from dataclasses import replace
from functools import partial

import numpy as np
import pyarrow as pa

from graphrl.agents.common.policy import GreedyGraphPolicy, graph_tables
from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.common.stats import EpisodeStats, EpisodeTally
from graphrl.agents.graph import sampling
from graphrl.agents.graph.additions.blocked import BlockedCones, DeadEndVariance
from graphrl.agents.graph.additions.goal_bias import GoalBias
from graphrl.agents.graph.additions.goal_nodes import GoalVariance
from graphrl.agents.graph.additions.rescore import TargetRescoring
from graphrl.agents.graph.additions.shortcuts import ShortcutCandidates
from graphrl.agents.graph.exploration import ExplorationScorer, VarianceRule
from graphrl.agents.graph.insertion import GraphInsertion, InsertedNode
from graphrl.agents.graph.params import GraphAgentParams
from graphrl.agents.graph.planners import GraphPlanners
from graphrl.agents.graph.queue import ExplorationQueue
from graphrl.agents.graph.schedule import Schedule
from graphrl.agents.graph.selection import Action, select_action
from graphrl.tasks.base import EnvironmentInterface, Prior, Transition


def weighted_heuristic(prior: Prior, weight: float) -> Prior:
    """Addition (heuristic_weight): the prior as the exploration scores see it, with V̂
    times w > 0. Until a node reaches the goal every node's value is V̂'s (the GP has
    nothing else), so σ = c(x^S, x̃) + V̂(x̃) orders the candidates as A* orders its open
    list. V̂ <= 0: w > 1 makes it weighted A* (greedier, a first path with fewer expansions
    where V̂ leads the right way), w < 1 a weaker, still optimistic heuristic (broader)."""
    if weight == 1.0:
        return prior
    v_hat = prior.optimistic_value
    return replace(prior, optimistic_value=lambda x: weight * v_hat(x))


class GraphAgent:
    name = "graph"

    def __init__(self, prior: Prior, params: GraphAgentParams, rng: np.random.Generator) -> None:
        self.prior, self.p, self.rng = prior, params, rng
        self.controller = prior.controller
        self.graph = StateGraph(prior.dim)
        self.queue = ExplorationQueue(prior.dim)
        self.planners = GraphPlanners(self.graph, params.goal_ends_exploration,
                                      params.bound_exploration_edges,
                                      params.eligible_sigma_max)
        # the additions: None when switched off, so with all off only Algorithm 1 runs
        self.goal_bias = (GoalBias(prior, params.goal_bias_repeat)
                          if params.goal_bias and prior.goal_known else None)
        self.cones = (BlockedCones(self.graph, self.queue, self.planners,
                                   params.dead_end_radius, params.dead_end_angle,
                                   params.contact_cone_angle)
                      if params.blocked_cones else None)
        self.dead_ends = (DeadEndVariance(prior.dim, params.beta, params.gp_neighbours,
                                          params.gp_noise)
                          if params.blocked_variance else None)
        self.goal_variance = (GoalVariance(self.graph, params.beta, params.gp_noise)
                              if params.goal_variance else None)
        # the order is the order the variance bounds apply in
        rules: tuple[VarianceRule, ...] = tuple(
            r for r in (self.goal_variance, self.dead_ends) if r is not None)
        self.scorer = ExplorationScorer(weighted_heuristic(prior, params.heuristic_weight),
                                        self.graph, params.beta, params.gp_neighbours,
                                        params.gp_noise, self.planners.value,
                                        self.planners.path_value, rules, params.bound_gp_mean)
        self.insertion = GraphInsertion(prior, self.graph, self.planners, self.queue,
                                        self.scorer, params.neighbour_radius, params.beta,
                                        params.goal_ends_exploration, params.link_came_from,
                                        params.bound_edge_rewards)
        self.shortcuts = (ShortcutCandidates(prior, rng, self.graph, self.planners,
                                             params.shortcut_candidates, params.shortcut_span,
                                             params.shortcut_new_states,
                                             params.shortcut_region,
                                             params.shortcut_detours,
                                             params.shortcut_spacing,
                                             params.shortcut_goal_chord == "always")
                          if params.shortcut_candidates > 0 else None)
        self.rescoring = (TargetRescoring(self.queue, self.scorer)
                          if params.rescore_targets else None)
        self.episode = 0
        self._sched_cache: dict[Schedule, float] = {}
        self.training_time = 0.0
        self.state = prior.start.copy()  # the true state the next move starts from
        self.insertion.add_node(prior.start)  # line 1: V = {x^S}
        self.planners.C.set_exit(0, 0.0)      # c(x^S, x^S) = 0

    # schedules ----------------------------------------------------------------------------
    def _sched(self, s: Schedule) -> float:
        # a schedule's value is fixed within an episode (the cache is emptied when one
        # ends), and read several times a step
        value = self._sched_cache.get(s)
        if value is None:
            value = self._sched_cache[s] = s(self.episode)
        return value

    # Algorithm 1 ----------------------------------------------------------------------------
    def train_episode(self, env: EnvironmentInterface, max_episode_time: float,
                      time_left: float) -> EpisodeStats:
        state = env.reset()
        if self.shortcuts is not None and self.episode >= self.p.schedule.last_episode:
            # additions (shortcut_final_spacing, shortcut_goal_chord=final): once the
            # schedules have run their course (the steps and θexp_min at their finest),
            # the shortcuts refine the path finer, and its final leg towards the goal
            if self.p.shortcut_final_spacing is not None:
                self.shortcuts.refine(self.p.shortcut_final_spacing)
            if self.p.shortcut_goal_chord == "final":
                self.shortcuts.chord_to_goal()
        x = 0  # line 3: x = x^S
        tally = EpisodeTally()
        # lines 4, 27: until x is terminal (or the episode's time is up)
        while (not bool(self.prior.in_goal(state)) and tally.duration < max_episode_time
               and tally.duration < time_left):
            self.state = state  # where the next move starts (within δ of node x)
            # lines 5-6: N_t candidates x̃ = sample_new_node(), scored as one batch
            candidates = self.sample_new_node(x)
            n_random = len(candidates)
            if self.shortcuts is not None:
                candidates = np.vstack([candidates, self.shortcuts.candidates(x)])
            score = self.scorer.exploration_score(candidates, x)        # line 7
            keep = self.density_test(candidates, score.var, n_random, x)   # line 8
            self.queue.insert_exploration_node(x, candidates[keep], score.sigma[keep],
                                               score.exit_value[keep])  # line 9
            if self.cones is not None:
                self.cones.prune(x)  # untried moves from x into a blocked cone leave Q and G
            self.replan()                                     # line 12
            action = self.select_action(x, state)             # line 13
            tr = env.execute(self.controller, action.target)  # lines 14-15
            x = self.incorporate(x, action, tr)               # lines 16-26
            state = tr.state
            tally.add(tr)
        self.episode += 1
        self._sched_cache.clear()
        self.training_time += tally.duration
        return tally.stats(self.prior.in_goal(state))

    def sample_new_node(self, x: int, fallback: bool = False) -> np.ndarray:
        """§4.1: the candidates around node x that could become new states.

        `fallback`: for a step from a node where nothing known leads anywhere (line 13
        has no option). If the blocked cones rule out every candidate there, the drawn
        ones are returned as they are: a node whose every direction was seen blocked
        nearby would otherwise have no move at all, and the agent pressed into the same
        obstacle for the rest of the episode (arm, Fig. 5's seed 2: 580 s of its 3000 s
        in such steps; README, Figure 5).
        """
        here = self.graph.positions[x]
        n = max(1, int(round(self._sched(self.p.schedule.n_candidates))))
        t_max = self._sched(self.p.schedule.t_max)
        cand = sampling.sample_new_node(self.prior, self.rng, here, n,
                                        self._sched(self.p.schedule.t_min), t_max)
        if self.goal_bias is not None:
            near = self.goal_bias.candidates(here, t_max, x, self.state)
            if near is not None:
                cand = np.vstack([cand, near])
        keep = sampling.admissible(self.prior, here, cand)
        if self.cones is not None:
            free = keep & ~self.cones.in_cone(here, cand)
            keep = free if free.any() or not fallback else keep
        return cand[keep]

    def density_test(self, candidates: np.ndarray, var: np.ndarray, n_random: int,
                     x: int) -> np.ndarray:
        """Line 8: which candidates sampled at node x are kept (var_σ above θexp_min).

        The shortcut candidates (after the first n_random) are exempt: one lies next to the
        node it would replace, so its variance is low by construction and the test would
        reject nearly every one. (Testing the triangle's candidates too measured worse on
        the maze: README, "Shortcuts in the path triangle".)

        Addition (new_states_only): a candidate within δ of a node is also rejected. Line 20
        makes an arrival there that node, so exploring it adds no state; late in a run, with
        θexp_min lowered along the path, such candidates passed the variance test and held
        the θσ window (puddle seed 8 at 1800 s: 1228 of its 1312 targets).
        """
        keep = var > self.theta_exp_min(x)
        if self.p.new_states_only and n_random:
            nearest, _ = self.graph.k_nearest(candidates[:n_random], 1)
            keep[:n_random] &= nearest[:, 0] > self.controller.delta
        if self.shortcuts is not None:
            keep[n_random:] = True
        return keep

    def theta_exp_min(self, x: int) -> float:
        """Line 8's density threshold for the candidates sampled at node x.

        Addition (path_refinement < 1): at a node of the best path it is lower by that
        factor, so refinement concentrates along the path as θexp_min falls (the paper's
        "refinement in critical regions"), while exploration elsewhere keeps the schedule's.
        """
        theta = self._sched(self.p.schedule.theta_exp_min)
        if self.p.path_refinement < 1.0 and self.planners.on_best_path(x):
            theta *= self.p.path_refinement
        return theta

    def replan(self) -> None:
        """Line 12: [V, V^exp, Q] = replan(G)."""
        rescore = (None if self.rescoring is None else
                   partial(self.rescoring.rescore, self._sched(self.p.schedule.theta_exp_min)))
        self.planners.replan(self.queue, self._sched(self.p.schedule.theta_sigma),
                             self.insertion.stale_exploration_edges, rescore)

    def select_action(self, x: int, state: np.ndarray) -> Action:
        """Line 13: the next edge, ε-greedy on V^exp."""
        return select_action(x, state, self.prior, self.graph, self.queue, self.planners,
                             self.p.epsilon, self.rng,
                             partial(self.sample_new_node, fallback=True))

    def incorporate(self, x: int, action: Action, tr: Transition) -> int:
        """Lines 16-26: edge replacement, insert_new_node, update_edge; returns the new x."""
        g = self.graph
        delta = self.controller.delta
        if action.item is not None:
            self.queue.deactivate(np.array([action.item]))  # the target is being explored
        if tr.duration <= 0.0:
            return x  # nothing happened: no edge was traversed
        reached = tr.state
        if self.goal_bias is not None and action.item is not None:
            self.goal_bias.missed(x, action.target, reached, self.state)
        blocked_from = None
        if self.prior.distance(g.positions[x], reached) <= delta:
            blocked_from = g.positions[x]  # blocked at once
        elif self.p.blocked_short and self.prior.distance(reached, action.target) > delta:
            # addition (blocked_short): the controller stopped short of its target (it
            # reports arrival within δ), so the rest of the move is blocked from where it
            # stopped: the same event, at the state reached
            blocked_from = reached
        if blocked_from is not None:
            # an event for the additions that learn from it
            for listener in (self.dead_ends, self.cones):
                if listener is not None:
                    listener.blocked(blocked_from, action.target)
        elif (self.p.contact_cones and self.cones is not None
              and self.prior.distance(reached, action.target) > delta):
            # addition (contact_cones): stopped part way, by contact; the moves from here
            # that would go past that point join the cones
            self.cones.stopped(g.positions[x], action.target, reached)
        if action.node is not None:
            if self.prior.distance(g.positions[action.node], reached) <= delta:
                self.update_edge(x, action.node, tr.reward)  # line 25
                return action.node
            if g.edge_id(x, action.node) is not None:
                # lines 16-17: the controller cannot complete this edge (x̂' is inserted
                # below, by update_edge)
                self.insertion.delete_edge(x, action.node)
        # line 18: x' = x̂', the state actually reached (also for exploration nodes)
        near, dist = g.nearest(reached)
        if dist <= delta:  # line 20: x̂' is a state we already know
            if near != x:
                self.update_edge(x, near, tr.reward)  # line 25
            return near
        new = self.insert_new_node(reached, came_from=x)  # line 21
        self.update_edge(x, new.node, tr.reward)          # line 22
        # line 23 in part: the exploration edges of §4.6 compare c(x^S, ·) and V across
        # the new edges, so C and V are re-planned now; the full replan (V^exp, the θσ
        # targets) is line 12 of the next step, before anything reads it
        self.planners.replan_values()
        self.insertion.insert_exploration_edges(new.edges)
        return new.node

    def insert_new_node(self, x_new: np.ndarray, came_from: int) -> InsertedNode:
        """Line 21 (§4.6): x' joins the graph; returns it and its new optimistic edges."""
        return self.insertion.insert_new_node(x_new, came_from,
                                              self._sched(self.p.schedule.theta_exp_min))

    def update_edge(self, x: int, y: int, reward: float) -> None:
        """Lines 22/25 (§4.6)."""
        self.insertion.update_edge(x, y, reward)

    # outputs ------------------------------------------------------------------------------
    def greedy_policy(self) -> GreedyGraphPolicy:
        return GreedyGraphPolicy.from_graph(self.graph, self.prior)

    def size(self) -> tuple[int, int]:
        return self.graph.n_nodes, self.graph.n_edges

    def tables(self) -> dict[str, pa.Table]:
        g, q, pl = self.graph, self.queue, self.planners
        ids = q.active_ids()
        targets = {"kind": q.kind[ids].astype(np.int64), "parent": q.parent[ids],
                   "sigma": q.sigma[ids], "in_theta_sigma": q.in_targets[ids]}
        return graph_tables(g, value=-pl.V.costs(), value_exp=-pl.V_exp.costs(),
                            path_value=-pl.C.costs(), targets=targets, target_pos=q.pos[ids])
