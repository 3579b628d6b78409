"""Config registration and config -> objects: the only place that knows both Hydra and
the library's parameter types.

The library's frozen parameter dataclasses are the Hydra schemas (one definition per key);
the YAML presets in graphrl/conf hold the values and their reasons. A composed config is
turned into those dataclasses once, by `graphrl.params.build`, which names the full key of
any unknown, missing or out-of-range value.
"""

from __future__ import annotations

import dataclasses
import re
import types
import typing
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from hydra.core.config_store import ConfigStore
from omegaconf import MISSING, DictConfig, OmegaConf

from graphrl.agents import AGENTS
from graphrl.params import ConfigError, build, positive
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
    # a graph agent's picture (its nodes, traversed edges and greedy path) every this many
    # seconds of training time, for `graphrl animate`; None: none
    every: float | None

    def __post_init__(self) -> None:
        if self.every is not None:
            positive(self, "every")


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
            factory = f.default_factory  # a nested dataclass's default is its twin's
            spec["default_factory"] = (_thawed(factory) if isinstance(factory, type)
                                       and dataclasses.is_dataclass(factory) else factory)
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
    if typing.get_origin(hint) in (typing.Union, types.UnionType) and type(None) in args:
        (inner,) = [a for a in args if a is not type(None)]
        return typing.Optional[_thawed_type(inner)]  # noqa: UP045 (OmegaConf reads Optional)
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
    if kind is None and key == "task":  # a user's preset with only the keys it changes
        raise ConfigError("task.kind", " is missing: a preset of your own starts from one of "
                                       "graphrl's, e.g. `defaults: [puddle, _self_]` (or "
                                       "arm3) and then gives only the keys it changes")
    if kind not in registry:
        raise ConfigError(f"{key}.kind", f"={kind!r} is not one of: {', '.join(registry)}")
    return registry[kind].params


# directories a task class's module is also looked up in (`_target_`), besides sys.path:
# the config directories of `--config-dir` / `hydra.searchpath` (the CLI's pre-check adds
# them here; inside the Hydra app they come from the Hydra config) and the current one
IMPORT_DIRS: list[str] = []


def _search_dirs() -> list[str]:
    dirs = list(IMPORT_DIRS)
    from hydra.core.hydra_config import HydraConfig

    if HydraConfig.initialized():
        dirs += [s.path for s in HydraConfig.get().runtime.config_sources
                 if s.schema == "file"]
    return [*dirs, str(Path.cwd())]


def import_dirs_of_run(run_dir: Path) -> None:
    """Look a finished run's task class up where the run found it: the file config
    directories its Hydra snapshot (.hydra/hydra.yaml) lists (`graphrl evaluate`, `plot`)."""
    path = Path(run_dir) / ".hydra" / "hydra.yaml"
    if not path.exists():
        return
    try:
        sources = OmegaConf.load(path).hydra.runtime.config_sources
        dirs = [str(s.path) for s in sources if s.schema == "file"]
    except Exception:  # an unreadable snapshot: the module may still be importable
        return
    IMPORT_DIRS.extend(d for d in dirs if d not in IMPORT_DIRS)


def task_class(target: Any) -> type:
    """The task class a config's `_target_` names by import path (graphrl/tasks/api.py)."""
    import importlib
    import sys

    if not isinstance(target, str) or "." not in target.strip("."):
        raise ConfigError("task._target_", f"={target!r} must be an import path "
                                           "'module.TaskClass'")
    module_name, _, attr = target.rpartition(".")
    try:
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as err:
            if err.name is None or module_name.split(".")[0] != err.name.split(".")[0]:
                raise
            extra = [d for d in _search_dirs() if d not in sys.path]
            sys.path[len(sys.path):] = extra  # after everything installed: never shadows it
            module = importlib.import_module(module_name)
    except Exception as err:  # an import error or one raised by the module itself
        raise ConfigError("task._target_", f"={target!r} cannot be imported: "
                                           f"{type(err).__name__}: {err}") from None
    cls = getattr(module, attr, None)
    if not (isinstance(cls, type) and dataclasses.is_dataclass(cls)
            and callable(getattr(cls, "build", None))):
        raise ConfigError("task._target_", f"={target!r} is not a task class: a dataclass "
                                           "with a build(controller, variant, name) method")
    return cls


def task_params(cfg: DictConfig) -> Any:
    task = plain(cfg.task)
    if isinstance(task, dict) and "_target_" in task:
        cls = task_class(task["_target_"])
        return build(cls, {k: v for k, v in task.items() if k != "_target_"}, "task")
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


_ADDITION_KEY = re.compile(r"^agent\.additions\.(\w+)\.\w")


def uncomposed_addition(config_name: str, overrides: list[str]) -> str | None:
    """The one-line message for an override of a key of an addition the agent does not
    compose (OmegaConf's own is "Unexpected type for root"), else None."""
    from hydra import compose, initialize_config_dir

    keys = [o for o in overrides if _ADDITION_KEY.match(o)]
    if not keys:
        return None
    rest = [o for o in overrides if o not in keys]
    try:
        with initialize_config_dir(config_dir=CONF_DIR, version_base="1.3"):
            cfg = compose(config_name=config_name, overrides=rest)
        additions = cfg.agent.additions
    except Exception:  # the rest fails too, or the agent has no additions: Hydra's message
        return None
    for o in keys:
        name = _ADDITION_KEY.match(o).group(1)
        if name in additions and additions[name] is None:
            return (f"{o.split('=', 1)[0]}: the addition {name!r} is not composed in "
                    f"agent={cfg.agent.name}; add it first with +agent/additions=[{name}] "
                    "(graphrl/conf/agent/additions/, docs/additions.md)")
    return None
