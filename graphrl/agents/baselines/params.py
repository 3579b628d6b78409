"""Plain mapping -> baseline parameters, with range checks that name the offending key."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from graphrl.agents.baselines.ps import PSParams
from graphrl.agents.baselines.td import TDParams
from graphrl.agents.baselines.uniform import UniformParams
from graphrl.tasks.base import ConfigError


def _get(agent: Mapping[str, Any], key: str, kind: type, lo: float | None = None,
         hi: float | None = None, lo_open: bool = False) -> Any:
    raw = agent[key]
    try:
        v = kind(raw)
    except (TypeError, ValueError):
        raise ConfigError(f"agent.{key}={raw!r} is not a valid {kind.__name__}") from None
    if kind is int and float(raw) != v:
        raise ConfigError(f"agent.{key}={raw} is not an integer")
    bad = ((lo is not None and (v <= lo if lo_open else v < lo))
           or (hi is not None and v > hi) or v != v)  # v != v: NaN
    if bad:
        if lo is not None and hi is not None:
            bound = f"in {'(' if lo_open else '['}{lo}, {hi}]"
        else:
            bound = f"{'>' if lo_open else '>='} {lo}"
        raise ConfigError(f"agent.{key}={raw} is out of range: must be {bound}")
    return v


def ps_params(agent: Mapping[str, Any]) -> PSParams:
    return PSParams(cells_per_axis=_get(agent, "cells_per_axis", int, 2),
                    k_backups=_get(agent, "k_backups", int, 1),
                    theta=_get(agent, "theta", float, 0.0),
                    epsilon=_get(agent, "epsilon", float, 0.0, 1.0))


def uniform_params(agent: Mapping[str, Any]) -> UniformParams:
    return UniformParams(n_nodes=_get(agent, "n_nodes", int, 1),
                         radius=_get(agent, "radius", float, 0.0, lo_open=True))


def td_params(agent: Mapping[str, Any]) -> TDParams:
    return TDParams(n_tilings=_get(agent, "n_tilings", int, 1),
                    tiles_per_axis=_get(agent, "tiles_per_axis", int, 1),
                    alpha=_get(agent, "alpha", float, 0.0, 1.0, lo_open=True),
                    lam=_get(agent, "lam", float, 0.0, 1.0),
                    epsilon=_get(agent, "epsilon", float, 0.0, 1.0),
                    dt=_get(agent, "dt", float, 0.0, lo_open=True))
