"""A run's output folder, written as the run goes: either complete or visibly incomplete.

``sbl run`` checks its output paths before any work starts (:func:`check_output_folder`,
:func:`check_output_file`), then streams the log and the trace to disk as they are made, so that a
run of any length takes bounded memory: into ``.log.jsonl.partial`` and ``.trace.csv.partial``,
renamed to ``log.jsonl`` and ``trace.csv`` when the run is whole. While it runs, and whenever it
did not finish, the folder holds a file named ``INCOMPLETE``; it is removed last, after every
other file is written. A run that fails therefore never clobbers the files of an earlier one, and
its log so far stays readable in ``.log.jsonl.partial``. A new run into the folder first removes
the temporary files an interrupted one left (``.NAME.XXXX.tmp``).
"""

from __future__ import annotations

import csv
import math
import os
from array import array
from collections.abc import Iterator
from pathlib import Path
from typing import IO

from sbl.errors import ConfigError
from sbl.io import INCOMPLETE, atomic_write_text, named_os_error, remove_stale_temporaries
from sbl.runlog import LogEntry, LogWriter

__all__ = [
    "INCOMPLETE",
    "TRACE_COLUMNS",
    "RunFolder",
    "check_output_file",
    "check_output_folder",
]

TRACE_COLUMNS = ("trial", "x", "y", "heading")
"""``trace.csv``: one pose a line, the trial's start pose first (trials count from 1)."""


def _problem(exc: OSError) -> str:
    return exc.strerror or type(exc).__name__


def _folder_problem(folder: Path) -> str | None:
    # Why no file can be written into ``folder`` (made where need be), or None if one can.
    probe = folder
    while True:
        if probe.is_symlink() and not probe.exists():
            return f"{probe} is a dangling symbolic link"
        if probe.exists() or probe.parent == probe:
            break
        probe = probe.parent
    if not probe.is_dir():
        return "not a folder" if probe == folder else f"not a folder ({probe} is a file)"
    if not os.access(probe, os.W_OK | os.X_OK):
        return f"cannot write into {probe} (permission denied)"
    return None


def check_output_folder(out: str | os.PathLike[str], *, option: str = "--out") -> Path:
    """Make sure ``out`` is a folder this process can write into, or can be made one; return it.

    Nothing is created: the nearest folder that exists must be writable.

    Raises:
        ConfigError: ``option`` and the path, and why not.
    """
    text = os.fspath(out)
    if not text.strip():
        raise ConfigError(f"{option}: the path is empty; give a folder")
    folder = Path(text)
    problem = _folder_problem(folder)
    if problem is not None:
        raise ConfigError(f"{option} {folder}: {problem}")
    return folder


def check_output_file(path: str | os.PathLike[str], *, option: str) -> Path:
    """Make sure a file can be written at ``path`` (its folder made if need be); return it.

    Raises:
        ConfigError: ``option`` and the path, and why not.
    """
    text = os.fspath(path)
    if not text.strip():
        raise ConfigError(f"{option}: the path is empty; give a file")
    target = Path(text)
    if target.is_dir():
        raise ConfigError(f"{option} {target}: is a folder; give a file")
    if target.exists() and not target.is_file():
        raise ConfigError(f"{option} {target}: exists and is not a regular file")
    problem = _folder_problem(target.parent)
    if problem is not None:
        raise ConfigError(f"{option} {target}: cannot write the file there: {problem}")
    return target


class RunFolder:
    """The output folder of one run, and the :class:`~sbl.runner.TrialRecorder` that fills it.

    Opening it marks the folder ``INCOMPLETE`` and starts ``log.jsonl`` and ``trace.csv``; each
    log entry and pose is written (and flushed) when it is recorded; the learner's counts stay in
    compact arrays (12 bytes a step) for the summary and the learning curve. :meth:`complete`
    removes the marker; a run that fails or is killed leaves it.
    """

    def __init__(self, out: str | os.PathLike[str]) -> None:
        self.path = check_output_folder(out)
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ConfigError(
                f"--out {self.path}: cannot make the folder ({_problem(exc)})"
            ) from None
        remove_stale_temporaries(self.path)
        atomic_write_text(
            self.path / INCOMPLETE,
            "This run is being written, or it stopped before it finished: the files here are "
            "not all there, or not up to date. Its log so far is in .log.jsonl.partial.\n",
        )
        self.log_path = self.path / "log.jsonl"
        self.trace_path = self.path / "trace.csv"
        self._partial_log = self.path / ".log.jsonl.partial"
        self._partial_trace = self.path / ".trace.csv.partial"
        self._log = LogWriter(self._partial_log)
        self._trace: IO[str] | None = self._partial_trace.open("w", encoding="utf-8", newline="")
        self._trace_rows = csv.writer(self._trace, lineterminator="\n")
        self._trace_rows.writerow(TRACE_COLUMNS)
        self.trial = 1
        self.poses_per_trial: list[int] = [0]
        # Four bytes a count (a C int): 12 bytes a step in all.
        self.rules: array[int] = array("i")
        self.rejected: array[int] = array("i")
        self.surprises: array[int] = array("i")

    # -- TrialRecorder -------------------------------------------------------------------------

    def entry(self, entry: LogEntry) -> None:
        """Write one log line; the trial's last line (no action) ends the trial."""
        self._log.write_entry(entry)
        if entry.action is None:
            self.trial += 1
            self.poses_per_trial.append(0)

    def pose(self, pose: tuple[float, float, float]) -> None:
        """Write one pose of the trace."""
        assert self._trace is not None, "the run folder is closed"
        try:
            self._trace_rows.writerow((self.trial, *(repr(float(v)) for v in pose)))
        except OSError as exc:
            raise named_os_error(exc, str(self._partial_trace)) from None
        self.poses_per_trial[-1] += 1

    def counts(self, rules: int, rejected: int, surprises: int) -> None:
        """Keep the learner's counts after one step."""
        self.rules.append(rules)
        self.rejected.append(rejected)
        self.surprises.append(surprises)

    # -- reading back and finishing ------------------------------------------------------------

    def traces(self, *, most: int = 20_000) -> list[list[tuple[float, float]]]:
        """Each trial's trace as ``(x, y)`` points, thinned to at most ``most`` points a trial."""
        self._flush()
        trials = len(self.poses_per_trial) - 1 if self.poses_per_trial[-1] == 0 else None
        counts = self.poses_per_trial[:trials]
        every = [max(1, math.ceil(n / most)) for n in counts]
        traces: list[list[tuple[float, float]]] = [[] for _ in counts]
        seen = [0] * len(counts)
        for trial, x, y in self._read_trace():
            k = trial - 1
            if k < len(counts):
                if seen[k] % every[k] == 0 or seen[k] == counts[k] - 1:
                    traces[k].append((x, y))
                seen[k] += 1
        return traces

    def _read_trace(self) -> Iterator[tuple[int, float, float]]:
        with self._partial_trace.open(encoding="utf-8", newline="") as handle:
            rows = csv.reader(handle)
            next(rows)
            for row in rows:
                yield int(row[0]), float(row[1]), float(row[2])

    def _flush(self) -> None:
        if self._trace is not None:
            self._trace.flush()

    def close(self) -> None:
        """Close the streamed files (idempotent); the folder stays marked incomplete."""
        self._log.close()
        if self._trace is not None:
            self._trace.close()
            self._trace = None

    def complete(self, *, trace: bool = True) -> None:
        """Put the log (and the trace, if ``trace``) in place and remove the ``INCOMPLETE`` marker.

        The folder is then whole.
        """
        self.close()
        os.replace(self._partial_log, self.log_path)
        if trace:
            os.replace(self._partial_trace, self.trace_path)
        else:
            self._partial_trace.unlink(missing_ok=True)
        (self.path / INCOMPLETE).unlink(missing_ok=True)
