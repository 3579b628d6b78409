"""Known-map planners: OMPL's RRT* and BIT* given the hidden world. NOT learners.

Every agent in `graphrl.agents` learns without a map, through `EnvironmentInterface` only.
The planners here are the opposite reference: they are handed the task's hidden side (its
cost rate and its obstacles, `Task.cost_rate` and `Task.blocked`, as the oracle is) and plan
offline in wall time. Their rows and curves are labelled "known-map planner, not a
learner" everywhere (`label`). `graphrl.agents` never imports this package
(tests/test_layers.py).

This module holds only the parameters (the Hydra schema of `agent=ompl_*`), so configs
compose without `ompl` installed; `graphrl.planners_known_map.ompl_planner` imports `ompl`
when a planner actually runs (`pip install 'graphrl[ompl]'`).
"""

from __future__ import annotations

import importlib.util
from dataclasses import dataclass

from graphrl.params import ConfigError, one_of

# what every table and figure says next to a planner's name
KNOWN_MAP = "known-map planner, not a learner"
PLANNER_NAMES = ("rrtstar", "bitstar")


@dataclass(frozen=True)
class OMPLPlannerParams:
    """Values and reasons: graphrl/conf/agent/ompl_*.yaml (this is also their schema)."""

    name: str                  # the preset's name; rows are labelled `label(name)`
    planner: str               # rrtstar (OMPL's RRT*) or bitstar (OMPL's BIT*)
    # cumulative seconds of planning wall time after which the best path so far is taken,
    # replayed in the true world and recorded (one metrics row each): the planner's x-axis
    planning_times: list[float]
    kind: str = "ompl"

    def __post_init__(self) -> None:
        one_of(self, "planner", PLANNER_NAMES)
        times = [float(t) for t in self.planning_times]
        rising = all(b > a for a, b in zip(times[:-1], times[1:], strict=True))
        if not times or min(times) <= 0 or not rising:
            raise ConfigError("planning_times", f"={times} must be a non-empty, strictly "
                                                "increasing list of seconds > 0")


# planner kind -> its parameter type (the config schema), beside graphrl.agents.AGENTS
PLANNERS: dict[str, type] = {"ompl": OMPLPlannerParams}


def is_planner(params: object) -> bool:
    return isinstance(params, tuple(PLANNERS.values()))


def label(name: str) -> str:
    return f"{name} ({KNOWN_MAP})"


def ompl_available() -> bool:
    return importlib.util.find_spec("ompl") is not None


def require_ompl(name: str) -> None:
    """One ConfigError (one `error:` line, exit 2) when the optional package is missing."""
    if not ompl_available():
        raise ConfigError("agent", f"={name} is a known-map planner from the optional "
                                   "package ompl, which is not installed: pip install "
                                   "'graphrl[ompl]'")
