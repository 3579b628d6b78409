"""Stored run configs as today's code reads them: a run made before a key existed, or
before it moved, has the key at what the run did then, so old runs still load for
`evaluate` and `plot`, and a resumed sweep skips the runs that are still valid."""

from __future__ import annotations

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from graphrl.agents.graph.additions.params import AdditionsParams
from graphrl.app.config import plain
from graphrl.params import ConfigError

# Runs written before the schedules moved into the graph agent's config and the tasks
# named their kind and oracle grids: what those runs used, so they still load.
_OLD_TASK_KINDS = (("puddles", "puddle", [501, 1001, 2001]), ("obstacles", "arm3", [161, 241, 321]))


def upgrade_config(cfg: DictConfig) -> DictConfig:
    cfg = OmegaConf.create(plain(cfg))
    if "schedule" in cfg:
        if cfg.agent.get("kind") == "graph":
            cfg.agent.schedule = cfg.schedule
        del cfg["schedule"]
    cfg.controller.pop("name", None)
    cfg.train.setdefault("eval_every_time", None)  # runs from before it: episodes only
    if "snapshots" in cfg:
        cfg.snapshots.setdefault("every", None)  # runs from before it: no picture snapshots
    if cfg.agent.get("kind") == "graph":
        if "additions" not in cfg.agent:
            cfg.agent = _nested_additions(plain(cfg.agent))
        for name in AdditionsParams.__dataclass_fields__:  # one added since: not composed
            cfg.agent.additions.setdefault(name, None)
    for marker, kind, grids in _OLD_TASK_KINDS:
        if marker in cfg.task and "kind" not in cfg.task:
            cfg.task.kind = kind
            cfg.task.setdefault("oracle_grids", grids)
    if cfg.task.get("kind") in ("puddle", "arm3") and "delta" in cfg.controller:
        # runs from before the task chose its controller's δ: the δ they ran with
        cfg.task.setdefault("controller_delta", cfg.controller.delta)
    if cfg.task.get("kind") == "arm3":
        # arm runs from before the oracle's corridor grids: none
        cfg.task.setdefault("oracle_corridor", [])
        cfg.task.setdefault("oracle_corridor_pad", 0.2)
    return cfg


# Runs written while the graph agent's additions were flat switches: what each switch did
# then, nested as `agent.additions.<name>`. A key missing from a run is one from before it
# existed, at what the run did then.
_SWITCHES = ("goal_variance", "blocked_variance", "goal_ends_exploration", "link_came_from",
             "bound_gp_mean", "bound_exploration_edges", "bound_edge_rewards")
_SWITCHES_ON_BEFORE = ("link_came_from", "bound_gp_mean")  # on before they had a switch
_SHORTCUT_KEYS = {"span": ("shortcut_span", 2), "new_states": ("shortcut_new_states", False),
                  "region": ("shortcut_region", "segment"),
                  "detours": ("shortcut_detours", False),
                  "spacing": ("shortcut_spacing", None),
                  "final_spacing": ("shortcut_final_spacing", None),
                  "goal_chord": ("shortcut_goal_chord", "never")}
# switches since removed (docs/additions.md): a run that had one on cannot be replayed
_REMOVED = {"goal_bias_repeat": "every_step", "goal_bias_once": False,
            "rescore_targets": False, "blocked_short": False, "new_states_only": False,
            "heuristic_weight": 1.0, "eligible_sigma_max": False}


def _nested_additions(agent: dict) -> DictConfig:
    a = dict(agent)
    for key, off in _REMOVED.items():
        value = a.pop(key, off)
        if value != off:
            raise ConfigError(f"agent.{key}", f"={value!r} is an addition graphrl no longer "
                              f"has (only {off!r} can be reloaded; docs/additions.md)")
    adds: dict = {name: None for name in AdditionsParams.__dataclass_fields__}
    if a.pop("goal_bias", False):
        adds["goal_bias"] = {}
    n = a.pop("shortcut_candidates", 0)
    shortcut = {k: a.pop(old, default) for k, (old, default) in _SHORTCUT_KEYS.items()}
    if isinstance(shortcut["goal_chord"], bool):  # once a boolean
        shortcut["goal_chord"] = "always" if shortcut["goal_chord"] else "never"
    if n > 0:
        adds["shortcuts"] = {"candidates": n, **shortcut}
    cones = {"radius": a.pop("dead_end_radius", 0.05), "angle": a.pop("dead_end_angle", 45.0),
             "contact_angle": a.pop("contact_cone_angle", 45.0)}
    if not a.pop("contact_cones", False):
        cones["contact_angle"] = None
    if a.pop("blocked_cones", False):
        adds["blocked_cones"] = cones
    for name in _SWITCHES:
        if a.pop(name, name in _SWITCHES_ON_BEFORE):
            adds[name] = {}
    factor = a.pop("path_refinement", 1.0)
    if factor < 1.0:
        adds["path_refinement"] = {"factor": factor}
    a["additions"] = adds
    return OmegaConf.create(a)


def upgraded_config(config: dict) -> dict:
    """A stored run config as today's code reads it, for comparing runs: a run made before
    a switch existed has that switch at what the run did then (`upgrade_config`), so a sweep
    resumed after the switch was added is one group, not two. A config without the keys
    the upgrade reads (not written by `graphrl train`) is compared as it is."""
    try:
        return plain(upgrade_config(OmegaConf.create(config)))
    except OmegaConfBaseException:
        return config
