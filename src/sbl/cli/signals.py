"""SIGTERM and SIGHUP as Ctrl-C: a command that is told to stop unwinds through its clean-up.

Python's default for SIGTERM and SIGHUP ends the process at once, leaving temporary files and
unmarked output folders behind. Inside :func:`sigterm_unwinds`, either signal raises
:class:`Terminated` instead, so every ``finally`` and ``except BaseException`` on the way runs; the
command then exits with 128 + the signal's number (143 for SIGTERM, 129 for SIGHUP, as a shell
reports a tool the signal ended). SIGHUP is what a command gets when its terminal closes (an ssh
session dropped): handled as SIGTERM, the run stops cleanly rather than half-written. A SIGHUP
that was ignored when the command started (``nohup sbl run ...``) stays ignored: the run goes on.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import ExitStack, contextmanager
from types import FrameType

__all__ = ["Terminated", "sigterm_unwinds"]

#: The signals that unwind a command: SIGTERM, and SIGHUP where the platform has it.
UNWINDING: tuple[signal.Signals, ...] = (signal.SIGTERM,) + (
    (signal.SIGHUP,) if hasattr(signal, "SIGHUP") else ()
)


class Terminated(BaseException):
    """SIGTERM (or SIGHUP) arrived: unwind the command, running every clean-up on the way."""

    def __init__(self, signum: int = signal.SIGTERM) -> None:
        super().__init__(signum)
        self.signum = int(signum)

    @property
    def name(self) -> str:
        """The signal's name, ``SIGTERM``."""
        return signal.Signals(self.signum).name

    @property
    def status(self) -> int:
        """The exit status: 128 + the signal's number."""
        return 128 + self.signum


def _on_signal(signum: int, frame: FrameType | None) -> None:
    raise Terminated(signum)


@contextmanager
def sigterm_unwinds() -> Iterator[None]:
    """While the block runs, SIGTERM and SIGHUP raise :class:`Terminated`; the previous after.

    A signal ignored on entry (SIGHUP under ``nohup``) stays ignored. Off the main thread, where
    no handler can be installed, the block runs as it is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    with ExitStack() as restore:
        for signum in UNWINDING:
            previous = signal.getsignal(signum)
            if signum != signal.SIGTERM and previous == signal.SIG_IGN:
                continue
            signal.signal(signum, _on_signal)
            restore.callback(signal.signal, signum, previous)
        yield
