"""A run's progress: a bar in a terminal, plain lines elsewhere (piped, nohup, a batch job).

Both show the episode, the training time, the latest greedy return and the agent's size.
The fraction done respects both budgets: the larger of training time / max_training_time
and episodes / max_episodes. The plain lines go to the `graphrl.progress` logger, which
Hydra's job logging writes to stdout and to the run's train.log; one line every
`LINE_INTERVAL` seconds of wall time, and one at the end.

A run's first episodes also compile numba's kernels when they are not in its cache (the
first run after an install or a change of the code): `CompileProgress` says so before the
first one compiles, then how many have compiled, in the bar's status or in plain lines.

The analysis commands (placement, gaps, report, summary and plot over many runs) show
theirs on stderr: `Steps` over their runs, `Notes` for their stages, `ticker` for a loop of
unknown length.
"""

from __future__ import annotations

import logging
import os
import sys
import threading
import time
from collections.abc import Callable, Iterable, Iterator
from typing import TypeVar

from numba.core import config as numba_config
from numba.core import event as numba_event

log = logging.getLogger("graphrl.progress")
T = TypeVar("T")

LINE_INTERVAL = 5.0  # seconds of wall time between two plain progress lines
# numba's compilation of a run's kernels on a cold cache, by agent kind (graphrl.agents):
# `graphrl train task=puddle agent=... train.max_training_time=10` with NUMBA_CACHE_DIR an
# empty directory compiled in 22-35 s (graph; 24-44 s in all against 5 s warm, nearly all
# of it in the first episode), 27 s (graph_arm on arm3), 11 s (ps_coarse), 4.6 s
# (uniform_500), 3.6 s (td)
COMPILE_SECONDS = {"graph": "20-40 s", "ps": "10-20 s", "uniform": "5-10 s", "td": "5 s"}
COMPILE_DEFAULT = "20-40 s"


def compile_seconds(agent_params: object) -> str:
    """How long the first run of this agent compiles its kernels, in words."""
    from graphrl.agents import AGENTS

    kind = next((k for k, v in AGENTS.items() if isinstance(agent_params, v.params)), None)
    return COMPILE_SECONDS.get(kind, COMPILE_DEFAULT)


def numba_cache() -> str:
    """Where numba keeps the compiled kernels."""
    if numba_config.CACHE_DIR:
        return numba_config.CACHE_DIR
    return f"the __pycache__ folders under {os.path.dirname(os.path.dirname(__file__))}"


class CompileProgress(numba_event.Listener):
    """numba's compilations, told through `say`: a line before the first one (compiling
    takes long only on a cold cache, and then without this line the run looks hung), one
    every `interval` seconds while they go on, and `summary()` at the end."""

    def __init__(self, say: Callable[[str], None], interval: float = LINE_INTERVAL,
                 short: bool = False, expected: str = COMPILE_DEFAULT) -> None:
        self.say, self.interval, self.short = say, interval, short  # short: a bar's status
        self.expected = expected
        self.depth = self.count = 0  # a kernel's callees compile inside it: nested events
        self.seconds = self.t0 = self.last = 0.0

    def on_start(self, event: numba_event.Event) -> None:
        if self.depth == 0:
            self.t0 = time.perf_counter()
            if self.count == 0:
                self.last = self.t0
                self.say(f"compiling kernels (first run only, about {self.expected})"
                         if self.short else
                         f"compiling the numerical kernels (first run only, about "
                         f"{self.expected}; numba caches them in {numba_cache()})...")
        self.depth += 1

    def on_end(self, event: numba_event.Event) -> None:
        self.depth -= 1
        self.count += 1
        now = time.perf_counter()
        if self.depth == 0:
            self.seconds += now - self.t0
        if now - self.last >= self.interval:  # also inside a kernel whose callees compile
            self.last = now
            so_far = self.seconds + (now - self.t0 if self.depth else 0.0)
            self.say(f"compiling kernels: {self.count}, {so_far:.0f} s of about "
                     f"{self.expected}" if self.short else
                     f"compiling the numerical kernels: {self.count} compiled, "
                     f"{so_far:.0f} s so far")

    def summary(self) -> str | None:
        if not self.count:
            return None
        return (f"compiled {self.count} numerical kernels in {self.seconds:.1f} s (cached: "
                "later runs skip this)")


class RunProgress:
    """Call `update(agent, row)` after each episode (row: an evaluation's metrics, if one
    was made) and `close(agent)` at the end."""

    def __init__(self, enabled: bool, max_training_time: float, max_episodes: int, label: str,
                 bar: bool | None = None, interval: float = LINE_INTERVAL,
                 compiling: str = COMPILE_DEFAULT) -> None:
        self.enabled = enabled
        self.max_training_time, self.max_episodes = max_training_time, max_episodes
        self.label, self.interval = label, interval
        self.last_return = float("nan")
        self.last_reached = False  # whether that greedy rollout reached the goal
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
        # `compiling`: how long the agent's kernels take to compile on a cold cache
        self.compiles = (CompileProgress(self._say, interval, expected=compiling)
                         if self.bar is None else
                         CompileProgress(self._say, 0.0, short=True, expected=compiling))
        numba_event.register("numba:compile", self.compiles)

    def _say(self, message: str) -> None:
        """A message between two episodes: the bar's status, else a plain line."""
        if self.bar is not None:
            self.bar.update(self.task, status=message)
        else:
            log.info("%s: %s", self.label, message)

    def fraction(self, agent) -> float:
        """How much of the budget is spent: whichever budget runs out first."""
        return min(1.0, max(agent.training_time / self.max_training_time,
                            agent.episode / self.max_episodes))

    def status(self, agent) -> str:
        nodes = agent.size()[0]
        # a return that misses the goal is cut off by the episode time: marked as such
        missed = "" if self.last_reached or self.last_return != self.last_return else \
            " (goal not reached)"
        return (f"episode {agent.episode}  training time {agent.training_time:7.1f} s  "
                f"return {self.last_return:8.4f}{missed}  nodes {nodes}")

    def update(self, agent, row: dict | None = None) -> None:
        if not self.enabled:
            return
        if row is not None:
            self.last_return = row["eval_return"]
            self.last_reached = bool(row.get("eval_reached_goal", False))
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
        numba_event.unregister("numba:compile", self.compiles)
        if self.bar is not None:
            self.bar.stop()
        compiled = self.compiles.summary()
        if compiled:  # before the last line, which says where the run ended
            log.info("%s: %s", self.label, compiled)
        if self.bar is None and agent is not None:
            self._line(agent, time.perf_counter())
        self.enabled = False  # closed once, also when an interrupt closes it first


# A command's progress lines on stderr wait this long: one that ends or fails sooner (bad
# input: its one `error:` line) prints none
QUIET = 1.0


class Lines:
    """Progress lines on stderr, silent for the first `quiet` seconds. The latest line of
    those is printed when they end (by a timer thread), so a slow stage announced early is
    seen while it runs; `close()` at the command's end drops it and stops the timer."""

    def __init__(self, quiet: float = QUIET) -> None:
        self.t0, self.quiet = time.perf_counter(), quiet
        self.pending: str | None = None
        self.timer: threading.Timer | None = None
        self.closed = False
        self.lock = threading.Lock()

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0

    def print(self, line: str) -> None:
        with self.lock:
            if self.closed:
                return
            wait = self.quiet - self.elapsed()
            if wait <= 0:
                self.pending = None
                print(line, file=sys.stderr, flush=True)
                return
            self.pending = line
            if self.timer is None:
                self.timer = threading.Timer(wait, self._flush)
                self.timer.daemon = True
                self.timer.start()

    def _flush(self) -> None:
        with self.lock:
            if self.pending is not None and not self.closed:
                print(self.pending, file=sys.stderr, flush=True)
            self.pending = None

    def close(self) -> None:
        with self.lock:
            self.closed = True
            if self.timer is not None:
                self.timer.cancel()


class Steps:
    """A command's progress over many items (runs) on stderr: a bar in a terminal; plain
    lines otherwise ("placement: run 3 of 40 ..."), the first, then at most one every
    `interval` seconds, and the last (none in the first `quiet` seconds, see `Lines`).
    `note` says something now (a slow step that is about to start)."""

    def __init__(self, label: str, total: int, noun: str = "run", bar: bool | None = None,
                 interval: float = LINE_INTERVAL, quiet: float = QUIET) -> None:
        self.label, self.total, self.noun, self.interval = label, total, noun, interval
        self.done = 0
        self.lines = Lines(quiet)
        self.last = -float("inf")
        self.bar = None
        if bar is None:
            bar = sys.stderr.isatty()
        if bar:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                Progress,
                TextColumn,
                TimeElapsedColumn,
            )

            self.bar = Progress(TextColumn(label), BarColumn(), MofNCompleteColumn(),
                                TimeElapsedColumn(), TextColumn("{task.fields[what]}"),
                                console=Console(stderr=True), transient=True)
            self.task = self.bar.add_task(label, total=total, what="")
            self.bar.start()

    def step(self, what: str = "") -> None:
        """Item `done + 1` starts (`what`: its name)."""
        self.done += 1
        if self.bar is not None:
            self.bar.update(self.task, completed=self.done - 1, what=what)
            return
        now = self.lines.elapsed()
        if self.done in (1, self.total) or now - self.last >= self.interval:
            self.last = now
            self.lines.print(f"{self.label}: {self.noun} {self.done} of {self.total}, "
                             f"{now:.0f} s" + (f": {what}" if what else ""))

    def over(self, items: Iterable[T]) -> Iterator[T]:
        """The items, each announced by `step`; closed after the last, or when the loop
        is left early (an error)."""
        try:
            for item in items:
                self.step(str(item))
                yield item
        finally:
            self.close()

    def note(self, message: str) -> None:
        if self.bar is not None:
            self.bar.console.print(f"{self.label}: {message}")
        else:
            self.lines.print(f"{self.label}: {message}")

    def close(self) -> None:
        self.lines.close()
        if self.bar is not None:
            self.bar.stop()
            self.bar = None

    def __enter__(self) -> Steps:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


class Notes:
    """`notes(message)` prints "label: message (at 12 s)" on stderr: a long command's
    stages (see `Lines`); `close()` at its end."""

    def __init__(self, label: str, quiet: float = QUIET) -> None:
        self.label, self.lines = label, Lines(quiet)

    def __call__(self, message: str) -> None:
        self.lines.print(f"{self.label}: {message} (at {self.lines.elapsed():.0f} s)")

    def close(self) -> None:
        self.lines.close()


def ticker(label: str, noun: str, interval: float = LINE_INTERVAL) -> Callable[[], None]:
    """`tick()` once per item of a loop of unknown length: "label: 120 runs, 7 s" on stderr
    every `interval` seconds (none when the loop is shorter)."""
    t0 = last = time.perf_counter()
    count = 0

    def tick() -> None:
        nonlocal last, count
        count += 1
        now = time.perf_counter()
        if now - last >= interval:
            last = now
            print(f"{label}: {count} {noun}, {now - t0:.0f} s", file=sys.stderr, flush=True)
    return tick
