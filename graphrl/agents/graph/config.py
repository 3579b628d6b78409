"""Plain-mapping -> GraphAgentParams, with range checks that name the offending key."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from graphrl.agents.graph.agent import GraphAgentParams
from graphrl.agents.graph.schedule import Schedule
from graphrl.tasks.base import ConfigError


def _schedule(spec: Mapping[str, Any], name: str, lo: float, hi: float | None = None,
              inclusive_lo: bool = False) -> Schedule:
    try:
        sched = Schedule(start=float(spec["start"]), end=float(spec["end"]),
                         episodes=int(spec.get("episodes", 1)),
                         kind=str(spec.get("kind", "exponential")))
    except ValueError as err:
        raise ConfigError(f"schedule.{name}: {err}") from None
    for key in ("start", "end"):
        v = getattr(sched, key)
        ok = (v >= lo if inclusive_lo else v > lo) and (hi is None or v <= hi)
        if not ok:
            rng = f"{'[' if inclusive_lo else '('}{lo}, {hi if hi is not None else 'inf'}]"
            raise ConfigError(f"schedule.{name}.{key}={v} is out of range: must be in {rng}")
    return sched


def _angle(value: Any) -> float:
    v = float(value)
    if not 0.0 <= v < 90.0:
        raise ConfigError(f"agent.dead_end_angle={value} is out of range: must be in [0, 90)")
    return v


def graph_params(agent: Mapping[str, Any], schedule: Mapping[str, Any]) -> GraphAgentParams:
    def positive(key: str) -> float:
        v = float(agent[key])
        if not v > 0:
            raise ConfigError(f"agent.{key}={agent[key]} is out of range: must be > 0")
        return v

    eps = float(agent["epsilon"])
    if not 0.0 <= eps <= 1.0:
        raise ConfigError(f"agent.epsilon={eps} is out of range: must be in [0, 1]")
    k = int(agent["gp_neighbours"])
    if k < 1:
        raise ConfigError(f"agent.gp_neighbours={k} is out of range: must be >= 1")
    t_min = _schedule(schedule["t_min"], "t_min", 0.0)
    t_max = _schedule(schedule["t_max"], "t_max", 0.0)
    for ep in (0, max(t_min.episodes, t_max.episodes)):
        if t_min(ep) > t_max(ep):
            raise ConfigError(f"schedule: t_min={t_min(ep):.4g} exceeds t_max={t_max(ep):.4g} "
                              f"at episode {ep}")
    n_short = int(agent.get("shortcut_candidates", 1))
    if n_short < 0:
        raise ConfigError(f"agent.shortcut_candidates={n_short} is out of range: must be >= 0")
    return GraphAgentParams(
        beta=positive("beta"), gp_neighbours=k, gp_noise=positive("gp_noise"), epsilon=eps,
        neighbour_radius=positive("neighbour_radius"), goal_bias=bool(agent.get("goal_bias", True)),
        rescore_targets=bool(agent.get("rescore_targets", False)),
        dead_end_radius=float(agent.get("dead_end_radius", 0.05)),
        dead_end_angle=_angle(agent.get("dead_end_angle", 45.0)),
        shortcut_candidates=n_short,
        theta_sigma=_schedule(schedule["theta_sigma"], "theta_sigma", 0.0, inclusive_lo=True),
        theta_exp_min=_schedule(schedule["theta_exp_min"], "theta_exp_min", 0.0, 1.0),
        n_candidates=_schedule(schedule["n_candidates"], "n_candidates", 1.0, inclusive_lo=True),
        t_min=t_min, t_max=t_max)
