"""Agents: each learns through `EnvironmentInterface` only and exposes a greedy policy.

`AGENTS` maps an agent kind to its class, its parameter type (also its config schema), and
how its greedy task policy is rebuilt from the tables a finished run wrote. `agent.kind`
selects the kind; `agent.name` is only the preset's label (e.g. `ps_fine`).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np
import pyarrow as pa

from graphrl.agents.baselines import ps, td
from graphrl.agents.baselines.ps import PrioritizedSweepingAgent, PSParams
from graphrl.agents.baselines.td import SarsaLambdaAgent, TDParams
from graphrl.agents.baselines.uniform import UniformGraphAgent, UniformParams
from graphrl.agents.common.policy import GreedyGraphPolicy
from graphrl.agents.graph.agent import GraphAgent
from graphrl.agents.graph.params import GraphAgentParams
from graphrl.params import ConfigError
from graphrl.tasks.base import Prior


def _graph_policy(tables: dict[str, pa.Table], prior: Prior, params: Any) -> GreedyGraphPolicy:
    return GreedyGraphPolicy.from_tables(tables, prior)


@dataclass(frozen=True)
class AgentKind:
    agent: type
    params: type
    tables: tuple[str, ...]  # the tables (file stems) its greedy policy is rebuilt from
    policy: Callable[[dict[str, pa.Table], Prior, Any], Any]


AGENTS: dict[str, AgentKind] = {
    "graph": AgentKind(GraphAgent, GraphAgentParams, ("graph_nodes", "graph_edges"),
                       _graph_policy),
    "ps": AgentKind(PrioritizedSweepingAgent, PSParams, ("ps_model",), ps.policy_from_tables),
    "uniform": AgentKind(UniformGraphAgent, UniformParams, ("graph_nodes", "graph_edges"),
                         _graph_policy),
    "td": AgentKind(SarsaLambdaAgent, TDParams, ("td_weights",), td.policy_from_tables),
}


def agent_kind(params: Any) -> AgentKind:
    for kind in AGENTS.values():
        if isinstance(params, kind.params):
            return kind
    raise TypeError(f"not an agent's parameters: {type(params).__name__}")


def make_agent(params: Any, prior: Prior, rng: np.random.Generator):
    return agent_kind(params).agent(prior, params, rng)


def make_policy(params: Any, tables: Mapping[str, pa.Table], prior: Prior):
    """The greedy task policy of a finished run, rebuilt from the tables its agent wrote."""
    kind = agent_kind(params)
    missing = [t for t in kind.tables if t not in tables]
    if missing:
        raise ConfigError("", f"agent.kind={params.kind!r} needs the table(s) "
                              f"{', '.join(missing)}, which the run did not write")
    return kind.policy(dict(tables), prior, params)
