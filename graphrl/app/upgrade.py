"""Stored run configs as today's code reads them: a run made before a key existed, or
before it moved, has the key at what the run did then, so old runs still load for
`evaluate` and `plot`, and a resumed sweep skips the runs that are still valid."""

from __future__ import annotations

from omegaconf import DictConfig, OmegaConf
from omegaconf.errors import OmegaConfBaseException

from graphrl.app.config import plain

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
    if cfg.agent.get("kind") == "graph":
        # runs from before these additions had switches: the behaviour they had then
        cfg.agent.setdefault("link_came_from", True)
        cfg.agent.setdefault("bound_gp_mean", True)
        cfg.agent.setdefault("shortcut_span", 2)
        cfg.agent.setdefault("blocked_short", False)
        cfg.agent.setdefault("contact_cones", False)
        cfg.agent.setdefault("contact_cone_angle", 45.0)
        cfg.agent.setdefault("shortcut_new_states", False)
        cfg.agent.setdefault("bound_exploration_edges", False)
        cfg.agent.setdefault("eligible_sigma_max", False)
        cfg.agent.setdefault("bound_edge_rewards", False)
        cfg.agent.setdefault("path_refinement", 1.0)
        cfg.agent.setdefault("shortcut_region", "segment")
        cfg.agent.setdefault("shortcut_detours", False)
        cfg.agent.setdefault("new_states_only", False)
        cfg.agent.setdefault("shortcut_spacing", None)
        cfg.agent.setdefault("shortcut_final_spacing", None)
        cfg.agent.setdefault("shortcut_goal_chord", "never")
        cfg.agent.setdefault("heuristic_weight", 1.0)
        if isinstance(cfg.agent.shortcut_goal_chord, bool):  # a boolean until 2026-12-21
            cfg.agent.shortcut_goal_chord = "always" if cfg.agent.shortcut_goal_chord else "never"
        # main at 5dec8b7 had the boolean goal_bias_once, renamed in 3267093
        once = cfg.agent.pop("goal_bias_once", False)
        cfg.agent.setdefault("goal_bias_repeat", "once" if once else "every_step")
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


def upgraded_config(config: dict) -> dict:
    """A stored run config as today's code reads it, for comparing runs: a run made before
    a switch existed has that switch at what the run did then (`upgrade_config`), so a sweep
    resumed after the switch was added is one group, not two. A config without the keys
    the upgrade reads (not written by `graphrl train`) is compared as it is."""
    try:
        return plain(upgrade_config(OmegaConf.create(config)))
    except OmegaConfBaseException:
        return config
