"""Parameter schedules over training episodes (N_t, t_min, t_max, θexp_min, θσ)."""

from __future__ import annotations

from dataclasses import dataclass

from graphrl.params import ConfigError, at_least, one_of


@dataclass(frozen=True)
class Schedule:
    """Moves from `start` to `end` over the first `episodes` episodes, then stays at `end`.

    `exponential` interpolates geometrically (equal ratios per episode), which suits
    quantities that set a length scale or a density; `linear` interpolates arithmetically.
    """

    start: float
    end: float
    episodes: int
    kind: str = "exponential"  # the interpolation, not a tuned value

    def __post_init__(self) -> None:
        one_of(self, "kind", ("exponential", "linear"))
        at_least(self, "episodes", 1)
        if self.kind == "exponential" and (self.start <= 0) != (self.end <= 0):
            raise ConfigError("", f"start={self.start} and end={self.end}: an exponential "
                                  "schedule needs both of the same sign")

    def __call__(self, episode: int) -> float:
        frac = min(max(episode, 0) / self.episodes, 1.0)
        if self.kind == "linear" or self.start == self.end or self.start == 0:
            return float(self.start + (self.end - self.start) * frac)
        return float(self.start * (self.end / self.start) ** frac)

    def check(self, key: str, lo: float, hi: float | None = None,
              lo_open: bool = False) -> None:
        """Both ends within [lo, hi] (or (lo, hi]); every value in between is then too."""
        for end in ("start", "end"):
            v = getattr(self, end)
            ok = (v > lo if lo_open else v >= lo) and (hi is None or v <= hi)
            if not ok:
                bound = f"{'(' if lo_open else '['}{lo}, {'inf' if hi is None else hi}]"
                raise ConfigError(f"{key}.{end}", f"={v} is out of range: must be in {bound}")


@dataclass(frozen=True)
class ExplorationSchedules:
    """The schedules of Algorithm 1's exploration parameters (paper Secs. 4.1-4.3)."""

    theta_sigma: Schedule    # θσ: targets within θσ of σ_max are terminals of V^exp
    theta_exp_min: Schedule  # θexp_min: candidates with var_σ at or below it are rejected
    n_candidates: Schedule   # N_t: candidates per visit
    t_min: Schedule          # shortest sampled step duration (s)
    t_max: Schedule          # longest sampled step duration (s)

    @property
    def last_episode(self) -> int:
        """The episode from which every schedule stays at its end value."""
        return max(s.episodes for s in (self.theta_sigma, self.theta_exp_min,
                                         self.n_candidates, self.t_min, self.t_max))

    def __post_init__(self) -> None:
        self.theta_sigma.check("theta_sigma", 0.0)
        self.theta_exp_min.check("theta_exp_min", 0.0, 1.0, lo_open=True)
        self.n_candidates.check("n_candidates", 1.0)
        self.t_min.check("t_min", 0.0, lo_open=True)
        self.t_max.check("t_max", 0.0, lo_open=True)
        for ep in (0, max(self.t_min.episodes, self.t_max.episodes)):
            if self.t_min(ep) > self.t_max(ep):
                raise ConfigError("", f"t_min={self.t_min(ep):.4g} exceeds "
                                      f"t_max={self.t_max(ep):.4g} at episode {ep}")
