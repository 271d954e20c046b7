"""A sweep's progress in the units it planned, reported from wherever a job runs.

A sweep plans ``Experiment.actions_planned(params)`` actions a job (its trials times their cap),
or one run a job where an experiment does not say; the bar counts units done of all planned, so
it moves every second from the first. A trial that ends before its cap counts its whole cap once
the next trial starts, and a finished job counts its whole plan. The rate is averaged over the
whole run so far (units done over time since the start, not the last few units), and there is no
ETA until :data:`SETTLED_RUNS` runs or :data:`SETTLED_SHARE` of the plan are done: in a run of
``fig6a --seeds 5`` an ETA from the last few reports swung from 00:50 to 8:56:49.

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
from typing import TextIO

from sbl.runner import StepRecord

__all__ = [
    "REPORT_INTERVAL_S",
    "SETTLED_RUNS",
    "SETTLED_SHARE",
    "FileSink",
    "SweepBar",
    "clock_text",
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


#: The ETA is shown once this many runs are done, or :data:`SETTLED_SHARE` of the plan.
SETTLED_RUNS = 3
#: The share of the planned units after which the ETA is shown, if fewer runs are done.
SETTLED_SHARE = 0.1


def clock_text(seconds: float) -> str:
    """``seconds`` as ``MM:SS``, or ``H:MM:SS`` from an hour.

    >>> clock_text(59.6), clock_text(3 * 3600 + 61)
    ('01:00', '3:01:01')
    """
    whole = round(seconds)
    hours, rest = divmod(whole, 3600)
    minutes, secs = divmod(rest, 60)
    return f"{hours}:{minutes:02d}:{secs:02d}" if hours else f"{minutes:02d}:{secs:02d}"


#: tqdm's line without its own rate and ETA (from the last few updates): this bar's follow.
_BAR_FORMAT = "{desc}: {percentage:3.0f}%|{bar}| {n_fmt}/{total_fmt}{unit} [{elapsed}{postfix}]"


class SweepBar:
    """The command's progress bar: units done of planned over a sweep's jobs, and runs done.

    ``planned`` is each job's plan of units (actions, or 1 a job where ``unit`` is
    ``"runs"``), by the job's index. :meth:`report` takes a job's count so far (from any
    thread), :meth:`finish` a finished job (its whole plan). The bar is drawn on ``file``
    (standard error) by tqdm; its rate and ETA are this bar's own (:meth:`eta`): the units done
    over the time since the bar was made, so a burst of reports or a slow job does not swing
    them, and no ETA until :data:`SETTLED_RUNS` runs or :data:`SETTLED_SHARE` of the plan are
    done. ``clock`` (seconds, :func:`time.monotonic`) is for tests.
    """

    def __init__(
        self,
        name: str,
        planned: list[int],
        *,
        enabled: bool,
        unit: str = "actions",
        clock: Callable[[], float] = time.monotonic,
        file: TextIO | None = None,
    ) -> None:
        import threading

        from tqdm import tqdm

        self.planned = planned
        self.unit = unit
        self.partial: dict[int, int] = {}
        self.finished = 0
        self.finished_runs = 0
        self.shown = 0
        self._clock = clock
        self.started = clock()
        self._lock = threading.Lock()
        self.bar = tqdm(
            total=sum(planned),
            desc=name,
            unit=f" {unit}",
            unit_scale=True,
            file=sys.stderr if file is None else file,
            disable=not enabled,
            dynamic_ncols=True,
            bar_format=_BAR_FORMAT,
            postfix=self.postfix(),
        )

    def report(self, index: int, done: int) -> None:
        """Job ``index`` has done ``done`` units of its plan (a stale count is ignored)."""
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
            self._draw()

    @property
    def done(self) -> int:
        """Units done so far, over every job."""
        return self.finished + sum(v for v in self.partial.values() if v > 0)

    @property
    def settled(self) -> bool:
        """Whether enough is done for a rate to mean something (see the class docstring)."""
        total = sum(self.planned)
        return self.finished_runs >= min(SETTLED_RUNS, len(self.planned)) or (
            total > 0 and self.done >= SETTLED_SHARE * total
        )

    def rate(self) -> float | None:
        """Units a second over the run so far (None before the first unit)."""
        elapsed = self._clock() - self.started
        done = self.done
        if done <= 0 or elapsed <= 0:
            return None
        return done / elapsed

    def eta(self) -> float | None:
        """Seconds left at :meth:`rate`, or None while unsettled (or nothing is left)."""
        rate = self.rate()
        left = sum(self.planned) - self.done
        if rate is None or not self.settled or left <= 0:
            return None
        return left / rate

    def postfix(self) -> str:
        """What the bar shows after its count and the time so far: runs done, rate and ETA."""
        parts = [f"runs {self.finished_runs}/{len(self.planned)}"]
        rate = self.rate()
        eta = self.eta()
        if rate is not None and self.settled:
            per = f"{rate:.3g} {self.unit}/s" if rate >= 1 else f"{rate * 60:.3g} {self.unit}/min"
            parts.append(per)
        if eta is not None:
            parts.append(f"ETA {clock_text(eta)}")
        elif self.done < sum(self.planned):
            parts.append("ETA settling")
        return ", ".join(parts)

    def _draw(self) -> None:
        done = self.done
        self.bar.set_postfix_str(self.postfix(), refresh=False)
        if done > self.shown:
            self.bar.update(done - self.shown)
            self.shown = done

    def close(self) -> None:
        """Close the bar (its last line stays on the terminal)."""
        with self._lock:
            self.bar.set_postfix_str(self.postfix(), refresh=False)
        self.bar.close()
