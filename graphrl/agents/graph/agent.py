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
* additions/    what goes beyond the paper: components behind the hooks of
                `hooks.Addition`, called as `self.additions.<hook>(...)`; with none
                composed (`agent=graph_paper`) every hook is the paper's
"""

from __future__ import annotations

import numpy as np
import pyarrow as pa

from graphrl.agents.common.policy import GreedyGraphPolicy, graph_tables
from graphrl.agents.common.state_graph import StateGraph
from graphrl.agents.common.stats import EpisodeStats, EpisodeTally
from graphrl.agents.graph import sampling
from graphrl.agents.graph.additions.registry import additions as compose_additions
from graphrl.agents.graph.exploration import ExplorationScorer
from graphrl.agents.graph.hooks import MoveOutcome
from graphrl.agents.graph.insertion import GraphInsertion, InsertedNode
from graphrl.agents.graph.params import GraphAgentParams
from graphrl.agents.graph.planners import GraphPlanners
from graphrl.agents.graph.queue import ExplorationQueue
from graphrl.agents.graph.schedule import Schedule
from graphrl.agents.graph.selection import Action, select_action
from graphrl.tasks.base import EnvironmentInterface, Prior, Transition


class GraphAgent:
    name = "graph"

    def __init__(self, prior: Prior, params: GraphAgentParams, rng: np.random.Generator) -> None:
        self.prior, self.p, self.rng = prior, params, rng
        self.controller = prior.controller
        # the additions' hooks; their components are built once the paper's parts exist
        self.additions = compose_additions(params.additions)
        self.graph = StateGraph(prior.dim)
        self.queue = ExplorationQueue(prior.dim)
        self.planners = GraphPlanners(self.graph, self.additions)
        self.scorer = ExplorationScorer(prior, self.graph, params.beta, params.gp_neighbours,
                                        params.gp_noise, self.planners.value,
                                        self.planners.path_value, self.additions)
        self.insertion = GraphInsertion(prior, self.graph, self.planners, self.queue,
                                        self.scorer, params.neighbour_radius, params.beta,
                                        self.additions)
        self.additions.bind(self)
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
        self.additions.start_episode(self.episode)
        x = 0  # line 3: x = x^S
        tally = EpisodeTally()
        # lines 4, 27: until x is terminal (or the episode's time is up)
        while (not bool(self.prior.in_goal(state)) and tally.duration < max_episode_time
               and tally.duration < time_left):
            self.state = state  # where the next move starts (within δ of node x)
            # lines 5-6: N_t candidates x̃ = sample_new_node(), scored as one batch
            candidates = self.sample_new_node(x)
            n_random = len(candidates)
            extra = self.additions.path_candidates(x)  # exempt from line 8
            if extra is not None:
                candidates = np.vstack([candidates, extra])
            score = self.scorer.exploration_score(candidates, x)        # line 7
            keep = self.density_test(score.var, n_random, x)            # line 8
            self.queue.insert_exploration_node(x, candidates[keep], score.sigma[keep],
                                               score.exit_value[keep])  # line 9
            self.additions.candidates_queued(x)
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
        has no option); an addition that filters candidates may then keep them all.
        """
        here = self.graph.positions[x]
        n = max(1, int(round(self._sched(self.p.schedule.n_candidates))))
        t_max = self._sched(self.p.schedule.t_max)
        cand = sampling.sample_new_node(self.prior, self.rng, here, n,
                                        self._sched(self.p.schedule.t_min), t_max)
        extra = self.additions.extra_candidates(x, here, t_max, self.state)
        if extra is not None:
            cand = np.vstack([cand, extra])
        keep = sampling.admissible(self.prior, here, cand)
        keep = self.additions.keep_candidates(here, cand, keep, fallback)
        return cand[keep]

    def density_test(self, var: np.ndarray, n_random: int, x: int) -> np.ndarray:
        """Line 8: which candidates sampled at node x are kept (var_σ above θexp_min).

        Candidates after the first n_random come from an addition's `path_candidates`
        and are exempt: one lies next to the node it would replace, so its variance is low
        by construction.
        """
        keep = var > self.theta_exp_min(x)
        keep[n_random:] = True
        return keep

    def theta_exp_min(self, x: int) -> float:
        """Line 8's density threshold for the candidates sampled at node x."""
        return self.additions.theta_exp_min(x, self._sched(self.p.schedule.theta_exp_min))

    def replan(self) -> None:
        """Line 12: [V, V^exp, Q] = replan(G)."""
        self.planners.replan(self.queue, self._sched(self.p.schedule.theta_sigma),
                             self.insertion.stale_exploration_edges)

    def select_action(self, x: int, state: np.ndarray) -> Action:
        """Line 13: the next edge, ε-greedy on V^exp."""
        return select_action(x, state, self.prior, self.graph, self.queue, self.planners,
                             self.p.epsilon, self.rng,
                             lambda x: self.sample_new_node(x, fallback=True))

    def incorporate(self, x: int, action: Action, tr: Transition) -> int:
        """Lines 16-26: edge replacement, insert_new_node, update_edge; returns the new x."""
        g = self.graph
        delta = self.controller.delta
        if action.item is not None:
            self.queue.deactivate(np.array([action.item]))  # the target is being explored
        if tr.duration <= 0.0:
            return x  # nothing happened: no edge was traversed
        reached = tr.state
        origin = g.positions[x]
        self.additions.move_outcome(MoveOutcome(
            node=x, origin=origin, start=self.state, target=action.target, reached=reached,
            blocked=bool(self.prior.distance(origin, reached) <= delta),
            short=bool(self.prior.distance(reached, action.target) > delta)))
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
