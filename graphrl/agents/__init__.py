"""Agents: each learns through `EnvironmentInterface` only and exposes a greedy policy.

`agent.kind` selects the agent; `agent.name` is only the preset's label (e.g. `ps_fine`).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import pyarrow as pa

from graphrl.tasks.base import ConfigError, Prior

KINDS = ("graph", "ps", "uniform", "td")


def agent_kind(agent: Mapping[str, Any]) -> str:
    kind = agent.get("kind", agent.get("name"))
    if kind not in KINDS:
        raise ConfigError(f"agent.kind={kind!r} is not one of: {', '.join(KINDS)}")
    return str(kind)


def make_agent(agent: Mapping[str, Any], schedule: Mapping[str, Any], prior: Prior,
               rng: np.random.Generator):
    kind = agent_kind(agent)
    if kind == "graph":
        from graphrl.agents.graph.agent import GraphAgent
        from graphrl.agents.graph.config import graph_params

        return GraphAgent(prior, graph_params(agent, schedule), rng)
    from graphrl.agents.baselines import params

    if kind == "ps":
        from graphrl.agents.baselines.ps import PrioritizedSweepingAgent

        return PrioritizedSweepingAgent(prior, params.ps_params(agent), rng)
    if kind == "uniform":
        from graphrl.agents.baselines.uniform import UniformGraphAgent

        return UniformGraphAgent(prior, params.uniform_params(agent), rng)
    from graphrl.agents.baselines.td import SarsaLambdaAgent

    return SarsaLambdaAgent(prior, params.td_params(agent), rng)


# the tables each kind's greedy policy is rebuilt from (file stems in a run directory)
POLICY_TABLES = {"graph": ("graph_nodes", "graph_edges"), "uniform": ("graph_nodes", "graph_edges"),
                 "ps": ("ps_model",), "td": ("td_weights",)}


def make_policy(agent: Mapping[str, Any], tables: Mapping[str, pa.Table], prior: Prior):
    """The greedy task policy of a finished run, rebuilt from the tables its agent wrote."""
    kind = agent_kind(agent)
    missing = [t for t in POLICY_TABLES[kind] if t not in tables]
    if missing:
        raise ConfigError(f"agent.kind={kind!r} needs the table(s) {', '.join(missing)}, "
                          "which the run did not write")
    if kind in ("graph", "uniform"):
        from graphrl.agents.common.policy import GreedyGraphPolicy

        return GreedyGraphPolicy.from_tables(dict(tables), prior)
    from graphrl.agents.baselines import params

    if kind == "ps":
        from graphrl.agents.baselines.ps import policy_from_tables

        return policy_from_tables(dict(tables), prior, params.ps_params(agent))
    from graphrl.agents.baselines.td import policy_from_tables as td_policy

    return td_policy(dict(tables), prior, params.td_params(agent))
