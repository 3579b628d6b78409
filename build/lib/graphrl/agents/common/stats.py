"""What every agent's `train_episode` reports, and the running tally that builds it."""

from __future__ import annotations

from dataclasses import dataclass

from graphrl.tasks.base import Transition


@dataclass(frozen=True)
class EpisodeStats:
    ret: float
    duration: float
    steps: int
    reached_goal: bool


@dataclass
class EpisodeTally:
    ret: float = 0.0
    duration: float = 0.0
    steps: int = 0

    def add(self, tr: Transition) -> None:
        self.ret += tr.reward
        self.duration += tr.duration
        self.steps += 1

    def stats(self, reached_goal: bool) -> EpisodeStats:
        return EpisodeStats(self.ret, self.duration, self.steps, bool(reached_goal))
