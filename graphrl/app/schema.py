"""Config schemas as plain dataclasses (registered in Hydra's ConfigStore by `graphrl.app.main`).

They make a mistyped key or a wrong type fail when the config is composed, naming the key.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Optional

from omegaconf import MISSING


@dataclass
class GoalConfig:
    kind: str = "halfplane"  # halfplane | box | disk
    a: Optional[list[float]] = None
    b: Optional[float] = None
    lo: Optional[list[float]] = None
    hi: Optional[list[float]] = None
    center: Optional[list[float]] = None
    radius: Optional[float] = None


@dataclass
class PuddleConfig:
    a: list[float] = MISSING
    b: list[float] = MISSING
    radius: float = 0.1


@dataclass
class PuddleTaskConfig:
    start: list[float] = MISSING
    goal: GoalConfig = field(default_factory=GoalConfig)
    puddles: list[PuddleConfig] = field(default_factory=list)
    penalty: float = 400.0
    combine: str = "max"
    v_max: float = 1.0
    max_episode_time: float = 20.0


@dataclass
class RectangleConfig:
    lo: list[float] = MISSING
    hi: list[float] = MISSING


@dataclass
class TipGoalConfig:
    center: list[float] = MISSING
    radius: float = MISSING


@dataclass
class ArmTaskConfig:
    """The planar 3-link arm (tasks.md, `arm3`); every constant of the spec is a key."""

    start: list[float] = MISSING
    goal: TipGoalConfig = field(default_factory=TipGoalConfig)
    obstacles: list[RectangleConfig] = field(default_factory=list)
    link_lengths: list[float] = field(default_factory=lambda: [0.5, 0.5, 0.2])
    link_masses: list[float] = field(default_factory=lambda: [0.2, 0.1, 0.05])
    body_mass: float = 1.0
    joint_lo: list[float] = field(default_factory=lambda: [-3.141592653589793, -2.5, -2.5])
    joint_hi: list[float] = field(default_factory=lambda: [3.141592653589793, 2.5, 2.5])
    neutral: list[float] = field(default_factory=lambda: [0.2, 0.1])
    support: list[float] = field(default_factory=lambda: [0.3, 0.15])
    stability_weight: float = 10.0
    v_max: float = 1.0
    max_episode_time: float = 30.0


@dataclass
class ScheduleConfig:
    start: float = MISSING
    end: float = MISSING
    episodes: int = 1
    kind: str = "exponential"


@dataclass
class ExplorationSchedules:
    theta_sigma: ScheduleConfig = MISSING
    theta_exp_min: ScheduleConfig = MISSING
    n_candidates: ScheduleConfig = MISSING
    t_min: ScheduleConfig = MISSING
    t_max: ScheduleConfig = MISSING


@dataclass
class GraphAgentConfig:
    name: str = "graph"
    kind: str = "graph"
    beta: float = MISSING
    gp_neighbours: int = MISSING
    gp_noise: float = MISSING
    epsilon: float = MISSING
    neighbour_radius: float = MISSING
    goal_bias: bool = True
    rescore_targets: bool = False
    dead_end_radius: float = 0.05
    dead_end_angle: float = 45.0
    shortcut_candidates: int = 1


@dataclass
class PSAgentConfig:
    """Prioritized sweeping on a uniform grid (Moore & Atkeson 1993)."""

    name: str = "ps"
    kind: str = "ps"
    cells_per_axis: int = MISSING
    k_backups: int = MISSING
    theta: float = MISSING
    epsilon: float = 0.0


@dataclass
class UniformAgentConfig:
    """Greedy search on uniformly sampled nodes."""

    name: str = "uniform"
    kind: str = "uniform"
    n_nodes: int = MISSING
    radius: float = MISSING


@dataclass
class TDAgentConfig:
    """Sarsa(λ) with tile coding."""

    name: str = "td"
    kind: str = "td"
    n_tilings: int = MISSING
    tiles_per_axis: int = MISSING
    alpha: float = MISSING
    lam: float = MISSING
    epsilon: float = 0.0
    dt: float = MISSING


@dataclass
class ControllerConfig:
    name: str = "straight"
    delta: float = 0.01
    feedback: bool = False
    interval: float = 0.05
    timeout_factor: float = 1.5
    timeout_extra: float = 0.05


@dataclass
class VariantConfig:
    name: str = "none"
    velocity_noise: float = 0.0
    known_goal: bool = True


@dataclass
class BudgetConfig:
    max_training_time: float = 900.0
    max_episodes: int = 100000
    eval_every: int = 5
    eval_rollouts: int = 1


@dataclass
class OracleConfig:
    # grid points on the longest side, coarse to fine; None: the task's own default
    resolutions: Optional[list[int]] = None
    cache_dir: str = "outputs/.cache/oracle"


@dataclass
class SnapshotConfig:
    times: list[float] = field(default_factory=list)  # training times to snapshot the graph
    first_goal: bool = False  # also when the greedy policy first reaches the goal


@dataclass
class TrainConfig:
    task: Any = MISSING
    agent: Any = MISSING
    controller: ControllerConfig = MISSING
    schedule: ExplorationSchedules = MISSING
    variant: VariantConfig = field(default_factory=VariantConfig)
    seed: int = 0
    train: BudgetConfig = field(default_factory=BudgetConfig)
    oracle: OracleConfig = field(default_factory=OracleConfig)
    snapshots: SnapshotConfig = field(default_factory=SnapshotConfig)
    progress: bool = True


@dataclass
class OracleRunConfig:
    task: Any = MISSING
    controller: ControllerConfig = field(default_factory=ControllerConfig)
    variant: VariantConfig = field(default_factory=VariantConfig)
    oracle: OracleConfig = field(default_factory=OracleConfig)
