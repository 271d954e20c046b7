"""A sweep's progress in actions: done of planned, reported from wherever a job runs.

A sweep plans ``Experiment.actions_planned(params)`` actions a job (its trials times their cap);
the bar counts actions done of all planned, so it moves every second from the first, and its
ETA comes with it. A trial that ends before its cap counts its whole cap once the next trial
starts, and a finished job counts its whole plan.

Inside a job, the experiment's ``run`` passes :func:`counting` as ``on_step`` to the runner; it
reports the job's count, at most every :data:`REPORT_INTERVAL_S` seconds, to the sink of the job
(:func:`reporting`): a function in this process (``--jobs 1``), a small file the command reads
(joblib's workers: :class:`FileSink`), or a Ray actor (:class:`RaySink`'s handle). Outside a
sweep :func:`counting` hands back what it was given and costs nothing.
"""

from __future__ import annotations

import contextlib
import contextvars
import os
import sys
import time
from collections.abc import Callable, Iterator
from pathlib import Path

from sbl.runner import StepRecord

__all__ = [
    "REPORT_INTERVAL_S",
    "FileSink",
    "SweepBar",
    "counting",
    "read_file_sinks",
    "reporting",
]

#: Seconds between two reports of one job (a job's last count is always reported).
REPORT_INTERVAL_S = 0.5

#: ``done -> None``: where the current job's count of actions goes.
Sink = Callable[[int], None]

_SINK: contextvars.ContextVar[Sink | None] = contextvars.ContextVar("sbl_progress", default=None)


@contextlib.contextmanager
def reporting(sink: Sink | None) -> Iterator[None]:
    """Report the actions of the job run inside the block to ``sink`` (None: nowhere)."""
    token = _SINK.set(sink)
    try:
        yield
    finally:
        _SINK.reset(token)


class _Counter:
    """``on_step`` for the runner: counts a job's actions, each trial at most ``cap``."""

    def __init__(self, sink: Sink, cap: int, inner: Callable[[StepRecord], None] | None) -> None:
        self.sink = sink
        self.cap = cap
        self.inner = inner
        self.trials_done = 0
        self.last_index = 0
        self.reported_at = time.monotonic()

    def __call__(self, step: StepRecord) -> None:
        if self.inner is not None:
            self.inner(step)
        if step.dwelling:
            return
        if step.index <= self.last_index:  # a new trial began: the last one used its cap
            self.trials_done += 1
        self.last_index = step.index
        now = time.monotonic()
        if now - self.reported_at >= REPORT_INTERVAL_S:
            self.reported_at = now
            self.sink(self.trials_done * self.cap + min(step.index, self.cap))


def counting(
    cap: int, inner: Callable[[StepRecord], None] | None = None
) -> Callable[[StepRecord], None] | None:
    """The ``on_step`` of a job whose trials are capped at ``cap`` actions.

    It calls ``inner`` (the experiment's own ``on_step``, if any) and reports the job's actions
    to the current sink; with no sink (outside a sweep) it is ``inner`` itself.
    """
    sink = _SINK.get()
    if sink is None:
        return inner
    return _Counter(sink, cap, inner)


class FileSink:
    """A job's count as a small file (joblib's workers share a folder with the command).

    The file holds the count as decimal text, replaced whole on each report, so a reader sees
    the last count or the one before, never half of one.
    """

    def __init__(self, path: str) -> None:
        self.path = path

    def __call__(self, done: int) -> None:
        """Write ``done``, the job's actions so far."""
        temporary = f"{self.path}.{os.getpid()}.tmp"
        try:
            with open(temporary, "w", encoding="ascii") as handle:
                handle.write(str(done))
            os.replace(temporary, self.path)
        except OSError:
            pass  # progress is a courtesy: a full disk is reported by the job's own store


def read_file_sinks(folder: Path) -> dict[int, int]:
    """``job index -> actions done`` from the files of :class:`FileSink` in ``folder``.

    The files are named by the job's index; one being replaced or unreadable is skipped.
    """
    counts: dict[int, int] = {}
    try:
        names = os.listdir(folder)
    except OSError:
        return counts
    for name in names:
        if not name.isdigit():
            continue
        try:
            counts[int(name)] = int((folder / name).read_text(encoding="ascii"))
        except (OSError, ValueError):
            continue
    return counts


class SweepBar:
    """The command's progress bar: actions done of planned over a sweep's jobs, and runs done.

    ``planned`` is each job's plan of actions, by the job's index. :meth:`report` takes a job's
    count so far (from any thread), :meth:`finish` a finished job (its whole plan). The bar is
    drawn on standard error by tqdm, which estimates the time left from the rate so far.
    """

    def __init__(self, name: str, planned: list[int], *, enabled: bool) -> None:
        import threading

        from tqdm import tqdm

        self.planned = planned
        self.partial: dict[int, int] = {}
        self.finished = 0
        self.finished_runs = 0
        self.shown = 0
        self._lock = threading.Lock()
        self.bar = tqdm(
            total=sum(planned),
            desc=name,
            unit=" actions",
            unit_scale=True,
            file=sys.stderr,
            disable=not enabled,
            dynamic_ncols=True,
            postfix=f"runs 0/{len(planned)}",
        )

    def report(self, index: int, done: int) -> None:
        """Job ``index`` has done ``done`` actions of its plan (a stale count is ignored)."""
        with self._lock:
            before = self.partial.get(index, 0)
            if before < 0:  # finished: counted whole already
                return
            self.partial[index] = min(max(done, before), self.planned[index])
            self._draw()

    def finish(self, index: int) -> None:
        """Job ``index`` is done: it counts its whole plan."""
        with self._lock:
            self.partial[index] = -1  # no later report of a finished job counts
            self.finished += self.planned[index]
            self.finished_runs += 1
            runs = f"runs {self.finished_runs}/{len(self.planned)}"
            self.bar.set_postfix_str(runs, refresh=False)
            self._draw()

    @property
    def done(self) -> int:
        """Actions done so far, over every job."""
        return self.finished + sum(v for v in self.partial.values() if v > 0)

    def _draw(self) -> None:
        done = self.done
        if done > self.shown:
            self.bar.update(done - self.shown)
            self.shown = done

    def close(self) -> None:
        """Close the bar (its last line stays on the terminal)."""
        self.bar.close()
