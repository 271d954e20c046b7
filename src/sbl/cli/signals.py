"""SIGTERM as Ctrl-C: a command that is told to stop unwinds through its clean-up.

Python's default for SIGTERM ends the process at once, leaving temporary files and unmarked
output folders behind. Inside :func:`sigterm_unwinds`, SIGTERM raises :class:`Terminated` instead,
so every ``finally`` and ``except BaseException`` on the way runs; the command then exits 143.
"""

from __future__ import annotations

import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from types import FrameType

__all__ = ["Terminated", "sigterm_unwinds"]


class Terminated(BaseException):
    """SIGTERM arrived: unwind the command, running every clean-up on the way."""


def _on_sigterm(signum: int, frame: FrameType | None) -> None:
    raise Terminated


@contextmanager
def sigterm_unwinds() -> Iterator[None]:
    """While the block runs, SIGTERM raises :class:`Terminated`; the previous handler after.

    Off the main thread, where no handler can be installed, the block runs as it is.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)
