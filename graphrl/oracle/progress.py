"""The oracle's log lines: one per stage, and on long stages one every few seconds; while
`clock` runs, each says how long the oracle has taken and how long it is expected to take.

The expectation is a model of this machine's measured times (the oracle runs on one
core, one BLAS thread), fitted to first uses of `graphrl oracle task=... oracle.cache_dir=<an
empty directory>` on a core of its own:
  * a fast-marching grid costs its nodes times a rate per node: evaluating the cost rate,
    the goal and the obstacles at every node, then the march (finer grids march only a
    band). puddle's 501/1001/2001 grids (5.3 M nodes) took 3.7 s, puddle_maze's 5.4 s (more
    puddles to evaluate); arm3's 161/241/321 joint grids (32.5 M nodes, the obstacle test
    is the arm's kinematics) 36.6 s, its corridor grids (15.6 M nodes) 24.9 s;
  * a task with obstacles also refines (9.5 s) and optimises (64 s) its path; its corridor
    box is known only then (arm3's stands in for it; the corridor stage logs its own
    expectation when it starts).
Expected against measured: puddle 4.7 s / 3.7 s, puddle_maze 4.7 s / 5.4 s, arm3 2.3 min /
2.25 min (4.4 min while another job shared the two cores).
"""

from __future__ import annotations

import contextlib
import logging
import time
from collections.abc import Iterator, Sequence
from typing import Any

import numpy as np

from graphrl.oracle.fmm import grid_shape_for_resolution

log = logging.getLogger("graphrl.oracle")

EVERY = 15.0  # seconds between the lines of one long stage

NODE_SECONDS = 0.9e-6            # per grid node, a task without obstacles
NODE_SECONDS_OBSTACLES = 1.3e-6  # per grid node, with obstacles
PATH_SECONDS = 75.0              # path refinement and optimisation, with obstacles
CORRIDOR_NODES = 15.6e6          # the corridor grids' nodes, until their box is known
# a first use expected to take this long or longer is announced on stderr before it starts
# (graphrl.app.run); a quicker one only logs its stages
ANNOUNCE_SECONDS = 1.0


class Every:
    """`log.info` at most once per `seconds` (the first call waits a full period)."""

    def __init__(self, seconds: float = EVERY) -> None:
        self.seconds = float(seconds)
        self._last = time.perf_counter()

    def __call__(self, message: str, *args: object) -> None:
        now = time.perf_counter()
        if now - self._last >= self.seconds:
            self._last = now
            log.info(message, *args)


def node_seconds(task: Any) -> float:
    return NODE_SECONDS if task.blocked is None else NODE_SECONDS_OBSTACLES


def expected_seconds(task: Any, resolutions: Sequence[int]) -> float | None:
    """The oracle's expected time on a free core (the module's model); None if the grids
    are not valid (the oracle itself says why)."""
    try:
        nodes = sum(int(np.prod(grid_shape_for_resolution(task.prior.lo, task.prior.hi, r)))
                    for r in resolutions)
    except ValueError:
        return None
    seconds = nodes * node_seconds(task)
    if task.blocked is not None:
        seconds += PATH_SECONDS
        if getattr(task, "oracle_corridor", None):
            seconds += CORRIDOR_NODES * NODE_SECONDS_OBSTACLES
    return seconds


def duration(seconds: float) -> str:
    """A duration as one reads it: "0.4 s", "40 s", "2.5 min"."""
    if seconds < 10:
        return f"{max(seconds, 0.1):.1f} s"  # "about 0.0 s" reads as a mistake
    if seconds < 90:
        return f"{seconds:.0f} s"
    return f"{seconds / 60:.1f} min"


class _Elapsed(logging.Filter):
    """Appends "[elapsed ... of about ...]" to each oracle line."""

    def __init__(self, expected: float | None) -> None:
        super().__init__()
        self.expected, self.t0 = expected, time.perf_counter()

    def filter(self, record: logging.LogRecord) -> bool:
        of = f" of about {duration(self.expected)}" if self.expected else ""
        record.msg = f"{record.getMessage()}  [elapsed {duration(self.elapsed())}{of}]"
        record.args = ()
        return True

    def elapsed(self) -> float:
        return time.perf_counter() - self.t0


@contextlib.contextmanager
def clock(expected: float | None) -> Iterator[None]:
    """While the oracle computes: its lines say the time taken and the time expected."""
    stamp = _Elapsed(expected)
    log.addFilter(stamp)
    try:
        yield
    finally:
        log.removeFilter(stamp)
