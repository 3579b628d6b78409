"""The layers: agents import nothing that knows the hidden world, the library no Hydra."""

from __future__ import annotations

import importlib
import sys

import pytest

# What an agent may import: the agents themselves, the prior's side of a task, parameters,
# the numpy-to-Arrow helpers its tables are built with, and scipy's kd-tree imported late.
AGENT_MAY_IMPORT = ("graphrl", "graphrl.agents", "graphrl.arrow", "graphrl.kdtree",
                    "graphrl.params", "graphrl.tasks", "graphrl.tasks.base",
                    "graphrl.tasks.goals", "graphrl.tasks.norms")


def fresh_imports(module: str) -> set[str]:
    """The graphrl modules and the third-party roots that importing `module` loads, in a
    clean import state (restored afterwards, so other tests keep their module objects)."""
    saved = dict(sys.modules)
    try:
        for name in [m for m in sys.modules if m.split(".")[0] in ("graphrl", "hydra",
                                                                   "omegaconf")]:
            del sys.modules[name]
        before = set(sys.modules)
        importlib.import_module(module)
        return set(sys.modules) - before
    finally:
        sys.modules.clear()
        sys.modules.update(saved)


def test_agents_import_no_hidden_task_module():
    loaded = {m for m in fresh_imports("graphrl.agents") if m.startswith("graphrl")}
    allowed = {m for m in loaded if m in AGENT_MAY_IMPORT or m.startswith("graphrl.agents.")}
    # puddle, arm, registry, oracle, training, app, analysis: each would reach the world
    assert loaded == allowed, f"agents load {sorted(loaded - allowed)}"
    assert "graphrl.agents.graph.agent" in loaded and "graphrl.agents.baselines.ps" in loaded
    # the known-map planners (given the hidden world) are no agent's to import
    assert not {m for m in loaded if m.startswith("graphrl.planners_known_map")}


def test_planner_presets_need_no_ompl_to_compose():
    # the parameters (the config schema) import neither ompl nor the hidden world
    loaded = fresh_imports("graphrl.planners_known_map")
    assert "ompl" not in loaded and "graphrl.tasks.registry" not in loaded


@pytest.mark.parametrize("module", ["graphrl.agents", "graphrl.tasks.registry",
                                    "graphrl.training", "graphrl.oracle", "graphrl.analysis.plots",
                                    "graphrl.planners_known_map"])
def test_library_knows_nothing_of_hydra(module):
    loaded = fresh_imports(module)
    assert not {m for m in loaded if m.split(".")[0] in ("hydra", "omegaconf")}
    assert not {m for m in loaded if m.startswith("graphrl.app")}
