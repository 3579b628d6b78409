"""One definition per parameter: every preset composes and builds, no code default can
drift from the YAML, and nothing is accepted and ignored."""

from __future__ import annotations

import dataclasses
import typing
from pathlib import Path

import pytest
from hydra.errors import ConfigCompositionException

from graphrl.agents import AGENTS
from graphrl.agents.graph.additions.params import AdditionsParams
from graphrl.agents.graph.params import GraphAgentParams
from graphrl.agents.graph.schedule import ExplorationSchedules, Schedule
from graphrl.app.config import CONF_DIR, OracleConfig, SnapshotConfig, agent_params
from graphrl.app.main import check_config
from graphrl.params import ConfigError, build
from graphrl.planners_known_map import PLANNERS, is_planner, ompl_available
from graphrl.tasks.base import ControllerParams, VariantParams
from graphrl.tasks.registry import TASKS
from graphrl.training import Budget

CONF = Path(CONF_DIR)


def presets(group: str) -> list[str]:
    return sorted(p.stem for p in (CONF / group).glob("*.yaml"))


@pytest.mark.slow  # 40 compositions; the fast tier composes the defaults and error cases
@pytest.mark.parametrize("group, name", [
    (group, name) for group in ("task", "agent", "controller", "variant", "experiment")
    for name in presets(group)])
def test_every_preset_composes_and_builds(compose_cfg, group, name):
    cfg = compose_cfg(f"{group}={name}")
    if is_planner(agent_params(cfg)) and not ompl_available():
        # a known-map planner without its optional package: refused at check time, in one
        # line (CI runs without ompl)
        with pytest.raises(ConfigError, match=r"graphrl\[ompl\]"):
            check_config(cfg)
        return
    check_config(cfg)  # builds the task, the agent, the budget, the oracle and snapshots


@pytest.mark.parametrize("name", presets("agent/schedule"))
def test_every_schedule_preset_builds(compose_cfg, name):
    cfg = compose_cfg(f"agent/schedule={name}")
    assert isinstance(agent_params(cfg).schedule, ExplorationSchedules)


def _schemas() -> set[type]:
    """Every parameter dataclass reachable from the registries and the run config."""
    roots = [k.params for k in AGENTS.values()] + [k.params for k in TASKS.values()] + [
        *PLANNERS.values(),
        ControllerParams, VariantParams, Budget, OracleConfig, SnapshotConfig]
    seen: set[type] = set()
    stack = list(roots)
    while stack:
        cls = stack.pop()
        if cls in seen:
            continue
        seen.add(cls)
        for hint in typing.get_type_hints(cls).values():
            for t in (hint, *typing.get_args(hint)):
                if dataclasses.is_dataclass(t):
                    stack.append(t)
    return seen


# Defaults that are not tuned values, so they cannot drift from a preset: which registry
# entry a dataclass is, the keys of the other kinds of goal, and the interpolation of a
# schedule (every preset interpolates exponentially); and the graph agent's additions,
# each absent (None) unless a preset composes it: absent is the paper.
STRUCTURAL_DEFAULTS = {"kind", "a", "b", "lo", "hi", "center", "radius", "additions",
                       *AdditionsParams.__dataclass_fields__}


def test_no_code_default_can_differ_from_the_yaml():
    for cls in _schemas():
        for f in dataclasses.fields(cls):
            has_default = (f.default is not dataclasses.MISSING
                           or f.default_factory is not dataclasses.MISSING)
            if not has_default:
                continue
            assert f.name in STRUCTURAL_DEFAULTS, f"{cls.__name__}.{f.name} has a code default"
            assert f.name == "kind" or f.default is None or (
                f.name == "additions" and f.default_factory() == AdditionsParams()), \
                f"{cls.__name__}.{f.name}"


def test_graph_preset_matches_its_yaml_values(compose_cfg):
    """The built object carries exactly the composed values (nothing re-defaulted)."""
    cfg = compose_cfg()
    params = agent_params(cfg)
    assert isinstance(params, GraphAgentParams)
    for key, value in cfg.agent.items():
        if key != "schedule":
            assert getattr(params, key) == value, key
    for key, sched in cfg.agent.schedule.items():
        assert getattr(params.schedule, key) == Schedule(**sched), key


def test_arm_task_selects_the_arm_scaled_agent(compose_cfg):
    cfg = compose_cfg("task=arm3")
    assert cfg.agent.name == "graph_arm" and cfg.agent.beta == 0.15
    assert cfg.agent.schedule.t_max.start == 0.3  # agent/schedule/arm.yaml
    assert compose_cfg("task=arm3", "agent=ps_arm_fine").agent.name == "ps_arm_fine"
    assert compose_cfg("task=arm3", "agent=graph").agent.name == "graph"


def test_keys_the_agent_does_not_read_are_refused(compose_cfg):
    with pytest.raises(ConfigCompositionException):
        compose_cfg("agent=ps_fine", "schedule.t_min.start=99")
    with pytest.raises(ConfigCompositionException):
        compose_cfg("agent=ps_fine", "agent/schedule=arm")
    with pytest.raises(ConfigError, match="agent.beta is not a key of PSParams"):
        build(AGENTS["ps"].params, dict(name="x", cells_per_axis=3, k_backups=1, theta=0.0,
                                        epsilon=0.0, beta=0.1), "agent")


def test_errors_name_the_full_key():
    sched = {"start": 0.1, "end": 0.1, "episodes": 1}
    schedules = {k: dict(sched) for k in ("theta_sigma", "theta_exp_min", "n_candidates",
                                          "t_min", "t_max")}
    schedules["n_candidates"] = {"start": 10, "end": 5, "episodes": 3}
    schedules["t_min"] = {"start": -1.0, "end": -0.1, "episodes": 1}
    with pytest.raises(ConfigError) as err:
        build(ExplorationSchedules, schedules, "agent.schedule")
    assert str(err.value) == ("agent.schedule.t_min.start=-1.0 is out of range: "
                              "must be in (0.0, inf]")
    with pytest.raises(ConfigError, match="agent.schedule.t_max is missing"):
        build(ExplorationSchedules, {k: v for k, v in schedules.items() if k != "t_max"},
              "agent.schedule")
    with pytest.raises(ConfigError, match=r"controller.delta='x' is not a valid float"):
        build(ControllerParams, {"delta": "x", "feedback": False, "interval": 0.05,
                                 "timeout_factor": 1.5, "timeout_extra": 0.05}, "controller")


def test_a_task_built_outside_hydra_is_named_by_its_kind(compose_cfg):
    # `run_train(cfg)` from a script or a test has no Hydra choices to name the preset by:
    # the metrics and the oracle's messages then say the task's kind, not always "puddle"
    from graphrl.app.main import build_run_task

    assert build_run_task(compose_cfg("task=arm3")).name == "arm3"
    assert build_run_task(compose_cfg("task=puddle_maze")).name == "puddle"


@pytest.mark.parametrize("overrides, delta", [
    ((), 0.005),                                       # the puddle worlds choose 0.005
    (("task=puddle_maze",), 0.005),
    (("task=arm3",), 0.01),                            # the arm: 0.01 rad
    (("task.controller_delta=0.002",), 0.002),         # a task's δ set on the command line
    (("controller.delta=0.02",), 0.02),                # ... and the controller's own key wins
    (("controller=feedback",), 0.005),                 # the feedback preset reads it too
    (("variant=noise",), 0.01),                        # under noise 0.01 (variant/noise.yaml)
])
def test_the_controller_delta_is_the_tasks_unless_set(compose_cfg, overrides, delta):
    from graphrl.app.main import build_run_task

    assert build_run_task(compose_cfg(*overrides)).prior.controller.delta == delta


def test_the_tasks_delta_is_not_part_of_the_oracles_cache_key(compose_cfg):
    from graphrl.app.run import task_spec

    assert (task_spec(compose_cfg("task.controller_delta=0.002"))
            == task_spec(compose_cfg()))


@pytest.mark.slow
@pytest.mark.parametrize("config_name", ["train", "oracle"])
def test_no_config_sets_hydra_mode(config_name):
    """`cli._mode_known` answers Hydra's `get_mode` (the mode the configs set) without
    composing: unset. Every preset of every group must leave it unset."""
    from hydra import compose, initialize_config_dir

    choices = [None] + [f"{group}={name}" for group in
                        ("task", "agent", "controller", "variant", "experiment")
                        for name in presets(group)]
    with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
        for choice in choices:
            cfg = compose(config_name=config_name, overrides=[choice] if choice else [],
                          return_hydra_config=True)
            assert cfg.hydra.mode is None, choice
