"""A run's progress: a bar in a terminal, plain lines elsewhere (piped, nohup, a batch job).

Both show the episode, the training time, the latest greedy return and the agent's size.
The fraction done respects both budgets: the larger of training time / max_training_time
and episodes / max_episodes. The plain lines go to the `graphrl.progress` logger, which
Hydra's job logging writes to stdout and to the run's train.log; one line every
`LINE_INTERVAL` seconds of wall time, and one at the end.
"""

from __future__ import annotations

import logging
import sys
import time

log = logging.getLogger("graphrl.progress")

LINE_INTERVAL = 5.0  # seconds of wall time between two plain progress lines


class RunProgress:
    """Call `update(agent, row)` after each episode (row: an evaluation's metrics, if one
    was made) and `close(agent)` at the end."""

    def __init__(self, enabled: bool, max_training_time: float, max_episodes: int, label: str,
                 bar: bool | None = None, interval: float = LINE_INTERVAL) -> None:
        self.enabled = enabled
        self.max_training_time, self.max_episodes = max_training_time, max_episodes
        self.label, self.interval = label, interval
        self.last_return = float("nan")
        self.wall0 = self.last_line = time.perf_counter()
        self.bar = None
        if not enabled:
            return
        if bar is None:
            bar = sys.stderr.isatty()
        if bar:
            from rich.progress import (
                BarColumn,
                Progress,
                TaskProgressColumn,
                TextColumn,
                TimeElapsedColumn,
                TimeRemainingColumn,
            )

            self.bar = Progress(TextColumn("{task.description}"), BarColumn(),
                                TaskProgressColumn(), TextColumn("{task.fields[status]}"),
                                TimeElapsedColumn(), TextColumn("ETA"), TimeRemainingColumn(),
                                transient=False)
            self.task = self.bar.add_task(label, total=1.0, status="")
            self.bar.start()
        else:
            log.info("%s: started (budget %g s of training time, %d episodes)", label,
                     max_training_time, max_episodes)

    def fraction(self, agent) -> float:
        """How much of the budget is spent: whichever budget runs out first."""
        return min(1.0, max(agent.training_time / self.max_training_time,
                            agent.episode / self.max_episodes))

    def status(self, agent) -> str:
        nodes = agent.size()[0]
        return (f"episode {agent.episode}  training time {agent.training_time:7.1f} s  "
                f"return {self.last_return:8.4f}  nodes {nodes}")

    def update(self, agent, row: dict | None = None) -> None:
        if not self.enabled:
            return
        if row is not None:
            self.last_return = row["eval_return"]
        if self.bar is not None:
            self.bar.update(self.task, completed=self.fraction(agent), status=self.status(agent))
            return
        now = time.perf_counter()
        if now - self.last_line >= self.interval:
            self.last_line = now
            self._line(agent, now)

    def _line(self, agent, now: float) -> None:
        log.info("%s: %3.0f %%  %s  wall %.1f s", self.label, 100 * self.fraction(agent),
                 self.status(agent), now - self.wall0)

    def close(self, agent=None) -> None:
        if not self.enabled:
            return
        if self.bar is not None:
            self.bar.stop()
        elif agent is not None:
            self._line(agent, time.perf_counter())
        self.enabled = False  # closed once, also when an interrupt closes it first
