"""Interrupts of a run: SIGINT and SIGTERM raise KeyboardInterrupt, so a run can write what
it has before it stops, and then raises `Interrupted` to say what it wrote."""

from __future__ import annotations

import contextlib
import signal
from collections.abc import Iterator

# the signals that stopped the run, last one last (empty: none yet, or a Ctrl-C that came
# before any handler was installed)
_LAST: list[int] = []


def exit_code() -> int:
    """The shell's convention for a process stopped by a signal: 128 + its number (130 for
    SIGINT, 143 for SIGTERM)."""
    return 128 + (_LAST[-1] if _LAST else signal.SIGINT)


def record(signum: int) -> None:
    _LAST.append(int(signum))


class Interrupted(KeyboardInterrupt):
    """A run stopped by SIGINT or SIGTERM, after writing what it had."""

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message


@contextlib.contextmanager
def interrupts() -> Iterator[None]:
    """SIGTERM (and SIGINT, also where a launcher ignores it) raise KeyboardInterrupt, so a
    run can write what it has before it stops."""
    def handler(signum, frame):
        record(signum)
        raise KeyboardInterrupt(signal.Signals(signum).name)

    try:
        old = {s: signal.signal(s, handler) for s in (signal.SIGINT, signal.SIGTERM)}
    except ValueError:  # not the main thread: nothing to install
        yield
        return
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)


@contextlib.contextmanager
def interrupt_unwrapped() -> Iterator[None]:
    """An interrupt that lands inside a compiled (numba) call surfaces as a SystemError
    ("... returned a result with an exception set") caused, perhaps through further
    SystemErrors, by the KeyboardInterrupt:
    re-raise the interrupt itself, so the run stops as interrupted, not as failed."""
    try:
        yield
    except SystemError as err:
        # the interrupt may sit several SystemErrors deep (a dispatcher wrapping numba's
        # own unpickle callback, which the signal landed in)
        cause: BaseException | None = err
        seen = 0
        while isinstance(cause, SystemError) and seen < 16:
            cause = cause.__cause__ or cause.__context__
            seen += 1
        if isinstance(cause, KeyboardInterrupt):
            raise KeyboardInterrupt(*cause.args) from None
        raise
