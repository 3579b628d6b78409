"""Config registration and config -> objects: the only place that knows both Hydra and
the library's parameter types.

The library's frozen parameter dataclasses are the Hydra schemas (one definition per key);
the YAML presets in graphrl/conf hold the values and their reasons. A composed config is
turned into those dataclasses once, by `graphrl.params.build`, which names the full key of
any unknown, missing or out-of-range value.
"""

from __future__ import annotations

import dataclasses
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from graphrl.agents import AGENTS
from graphrl.params import ConfigError, build
from graphrl.planners_known_map import PLANNERS
from graphrl.tasks.base import ControllerParams, VariantParams
from graphrl.tasks.registry import TASKS
from graphrl.training import Budget

CONF_DIR = str(Path(__file__).resolve().parent.parent / "conf")  # graphrl/conf, package data


@dataclass(frozen=True)
class OracleConfig:
    # grid points on the longest side, coarse to fine; None: the task's `oracle_grids`
    resolutions: list[int] | None
    cache_dir: str  # relative to the directory graphrl was started from


@dataclass(frozen=True)
class SnapshotConfig:
    times: list[float]  # training times at which to save the graph
    first_goal: bool    # also when the greedy policy first reaches the goal


@dataclass
class TrainConfig:
    """`graphrl train` (graphrl/conf/train.yaml); `graphrl oracle` reads the same config."""

    task: Any = MISSING       # one of TASKS' parameter types, chosen by the task preset
    agent: Any = MISSING      # one of AGENTS' parameter types, chosen by the agent preset
    controller: ControllerParams = MISSING
    variant: VariantParams = MISSING
    train: Budget = MISSING
    oracle: OracleConfig = MISSING
    snapshots: SnapshotConfig = MISSING
    seed: int = MISSING
    progress: bool = MISSING


def _schema(cls: type) -> DictConfig:
    """The dataclass as a structured config Hydra can merge presets into.

    OmegaConf makes a frozen dataclass's node read-only, so Hydra could not merge the YAML
    into it. The schema is therefore a mutable twin made from the dataclass itself (same
    fields, types and defaults, nothing to keep in step by hand); the objects built from
    the composed config are the frozen originals, checked by their `__post_init__`.
    """
    return OmegaConf.structured(_thawed(cls))


_THAWED: dict[type, type] = {}


def _thawed(cls: type) -> type:
    if cls in _THAWED:
        return _THAWED[cls]
    hints = typing.get_type_hints(cls)
    fields = []
    for f in dataclasses.fields(cls):
        spec = {}
        if f.default is not dataclasses.MISSING:
            spec["default"] = f.default
        elif f.default_factory is not dataclasses.MISSING:
            spec["default_factory"] = f.default_factory
        fields.append((f.name, _thawed_type(hints[f.name]), dataclasses.field(**spec)))
    # importable by name (graphrl.app.config.<Name>Schema): multirun launchers pickle the
    # config store to their workers, and a class pickled by value would lose the identity
    # of dataclasses.MISSING that tells OmegaConf a field has no default
    name = f"{cls.__name__}Schema"
    twin = dataclasses.make_dataclass(name, fields)
    twin.__module__ = __name__
    twin.__qualname__ = name
    globals()[name] = twin
    _THAWED[cls] = twin
    return twin


def _thawed_type(hint: Any) -> Any:
    if dataclasses.is_dataclass(hint):
        return _thawed(hint)
    args = typing.get_args(hint)
    if typing.get_origin(hint) is list and args and dataclasses.is_dataclass(args[0]):
        return list[_thawed(args[0])]
    return hint


def register() -> None:
    cs = ConfigStore.instance()
    cs.store(name="train_schema", node=_schema(TrainConfig))
    for kind, spec in TASKS.items():
        cs.store(group="task", name=f"{kind}_schema", node=_schema(spec.params))
    for kind, spec in AGENTS.items():
        cs.store(group="agent", name=f"{kind}_schema", node=_schema(spec.params))
    for kind, params in PLANNERS.items():  # known-map planners: selected like an agent
        cs.store(group="agent", name=f"{kind}_schema", node=_schema(params))
    cs.store(group="controller", name="controller_schema", node=_schema(ControllerParams))


register()


def plain(cfg: DictConfig | Any) -> Any:
    return OmegaConf.to_container(cfg, resolve=True) if isinstance(cfg, DictConfig) else cfg


def _kind_of(group: dict[str, Any], registry: dict[str, Any], key: str) -> Any:
    kind = group.get("kind")
    if kind not in registry:
        raise ConfigError(f"{key}.kind", f"={kind!r} is not one of: {', '.join(registry)}")
    return registry[kind].params


def task_params(cfg: DictConfig) -> Any:
    task = plain(cfg.task)
    return build(_kind_of(task, TASKS, "task"), task, "task")


def agent_params(cfg: DictConfig) -> Any:
    agent = plain(cfg.agent)
    # the learning agents, and the known-map planners (graphrl.planners_known_map)
    kinds = {**AGENTS, **{k: _Planner(v) for k, v in PLANNERS.items()}}
    return build(_kind_of(agent, kinds, "agent"), agent, "agent")


@dataclass(frozen=True)
class _Planner:
    params: type


def controller_params(cfg: DictConfig) -> ControllerParams:
    return build(ControllerParams, plain(cfg.controller), "controller")


def variant_params(cfg: DictConfig) -> VariantParams:
    return build(VariantParams, plain(cfg.variant), "variant")


def budget(cfg: DictConfig) -> Budget:
    return build(Budget, plain(cfg.train), "train")


def oracle_config(cfg: DictConfig) -> OracleConfig:
    return build(OracleConfig, plain(cfg.oracle), "oracle")


def snapshot_config(cfg: DictConfig) -> SnapshotConfig:
    return build(SnapshotConfig, plain(cfg.snapshots), "snapshots")
