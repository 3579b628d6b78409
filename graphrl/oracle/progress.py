"""The oracle's log lines: one per stage, and on long stages one every few seconds."""

from __future__ import annotations

import logging
import time

log = logging.getLogger("graphrl.oracle")

EVERY = 15.0  # seconds between the lines of one long stage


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
