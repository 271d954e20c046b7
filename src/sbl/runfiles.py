"""A run's output folder, written as the run goes: either complete or visibly incomplete.

``sbl run`` checks its output paths before any work starts (:func:`check_output_folder`,
:func:`check_output_file`), then takes the folder's lock (:mod:`sbl.folderlock`: one writer a
folder) and streams the log and the trace to disk as they are made, so that a run of any length
takes bounded memory: into ``.log.jsonl.XXXXXXXXXXXX.partial`` and
``.trace.csv.XXXXXXXXXXXX.partial``, names of 48 random bits made exclusively, never through a
symbolic link. Every other output is staged under a temporary name too (:class:`sbl.io.Staging`,
:attr:`RunFolder.stage`); :meth:`RunFolder.complete` renames them all into place only once the last
is written. While the run goes, and whenever it did not finish, the folder holds a file named
``INCOMPLETE``; it is removed last. A run that fails therefore leaves every file of an earlier one
byte for byte, and its log so far stays readable in its ``.log.jsonl.*.partial``. A new run into
the folder first removes the temporary files and partial logs an interrupted one left.
"""

from __future__ import annotations

import csv
import math
import os
from array import array
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import IO

from sbl.errors import ConfigError
from sbl.folderlock import lock_folder
from sbl.io import (
    INCOMPLETE,
    Staging,
    atomic_write_text,
    create_temporary,
    named_os_error,
    remove_stale_temporaries,
    shown,
)
from sbl.runlog import LogEntry, LogWriter

__all__ = [
    "INCOMPLETE",
    "TRACE_COLUMNS",
    "RunFolder",
    "check_output_file",
    "check_output_folder",
    "check_outputs_apart",
    "run_outputs",
    "same_file",
]

RUN_OUTPUTS = (
    "rules.txt",
    "model.json",
    "log.jsonl",
    "summary.json",
    "trace.png",
    "learning.png",
    "learning.csv",
    "trace.csv",
    INCOMPLETE,
)
"""The files ``sbl run`` writes into its folder."""

_PARTIALS = ("log.jsonl", "trace.csv")


def run_outputs(out: str | os.PathLike[str]) -> list[Path]:
    """The paths of the files a run writes into the folder ``out``."""
    return [Path(out) / name for name in RUN_OUTPUTS]


def _remove_stale_partials(folder: Path) -> None:
    # The partial logs and traces of runs that did not finish (regular files only).
    for stem in _PARTIALS:
        for path in [*folder.glob(f".{stem}.*.partial"), folder / f".{stem}.partial"]:
            if path.is_file() and not path.is_symlink():
                path.unlink(missing_ok=True)


TRACE_COLUMNS = ("trial", "x", "y", "heading", "decision")
"""``trace.csv``: one pose a line, the trial's start pose first (trials count from 1), and how
the action that led to it was chosen (the agent's word: ``homing``, ``plan``, ``explore``,
``random``; empty for a start pose or an agent that says none)."""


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
        raise ConfigError(f"{option} {shown(text)}: {shown(problem)}")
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
        raise ConfigError(f"{option} {shown(text)}: is a folder; give a file")
    if target.exists() and not target.is_file():
        raise ConfigError(f"{option} {shown(text)}: exists and is not a regular file")
    problem = _folder_problem(target.parent)
    if problem is not None:
        raise ConfigError(f"{option} {shown(text)}: cannot write the file there: {shown(problem)}")
    return target


def same_file(a: str | os.PathLike[str], b: str | os.PathLike[str]) -> bool:
    """Whether ``a`` and ``b`` name one file.

    They do when they are one path once ``..`` and symbolic links are resolved (whether or not
    the file exists yet), or when both exist and are one file (a hard link: the same device and
    inode).
    """
    if os.path.realpath(a) == os.path.realpath(b):
        return True
    try:
        return os.path.samefile(a, b)
    except (OSError, ValueError):  # one of them does not exist (or cannot be looked at)
        return False


def check_outputs_apart(
    outputs: Sequence[tuple[str, str | os.PathLike[str]]],
    inputs: Sequence[tuple[str, str | os.PathLike[str]]] = (),
) -> None:
    """Refuse an output that is one of the command's inputs, or another of its outputs.

    Args:
        outputs: ``(option, path)`` of each output, ``("--model-out", "m.json")``.
        inputs: ``(what, path)`` of each input file, ``("the input log", "run.jsonl")``.

    Raises:
        ConfigError: one line naming the output's option and path and the file it would replace.
    """
    for k, (option, path) in enumerate(outputs):
        for what, source in inputs:
            if same_file(path, source):
                spelled = os.fspath(source)
                also = "" if os.fspath(path) == spelled else f" ({shown(spelled)})"
                raise ConfigError(
                    f"{option} {shown(os.fspath(path))}: is {what}{also}; an output never "
                    "replaces an input, give another file"
                )
        for other, other_path in outputs[k + 1 :]:
            if same_file(path, other_path):
                raise ConfigError(
                    f"{option} {shown(os.fspath(path))}: is also {other} "
                    f"{shown(os.fspath(other_path))}; give each output its own file"
                )


class RunFolder:
    """The output folder of one run, and the :class:`~sbl.runner.TrialRecorder` that fills it.

    Opening it takes the folder's lock (a second run into it ends at once, naming this one),
    marks the folder ``INCOMPLETE`` and starts ``log.jsonl`` and ``trace.csv``; each log entry and
    pose is written (and flushed) when it is recorded; the learner's counts stay in compact arrays
    (12 bytes a step) for the summary and the learning curve. The other outputs are staged in
    :attr:`stage`; :meth:`complete` puts every file in place and removes the marker, and
    :meth:`close` lets the lock go. A run that fails or is killed leaves the marker.
    """

    def __init__(self, out: str | os.PathLike[str]) -> None:
        self.path = check_output_folder(out)
        try:
            self.path.mkdir(parents=True, exist_ok=True)
        except OSError as exc:
            raise ConfigError(
                f"--out {shown(os.fspath(self.path))}: cannot make the folder ({_problem(exc)})"
            ) from None
        self._lock = lock_folder(self.path)
        self._trace: IO[str] | None = None
        self.stage = Staging()
        """The run's other outputs, staged until :meth:`complete` puts them all in place."""
        try:
            self._open()
        except BaseException:
            self.close()
            raise

    def _open(self) -> None:
        remove_stale_temporaries(self.path)
        _remove_stale_partials(self.path)
        atomic_write_text(
            self.path / INCOMPLETE,
            "This run is being written, or it stopped before it finished: the files here are "
            "not all there, or not up to date. Its log so far is in .log.jsonl.*.partial.\n",
        )
        self.log_path = self.path / "log.jsonl"
        self.trace_path = self.path / "trace.csv"
        log_fd, self._partial_log = create_temporary(self.path, "log.jsonl", ".partial")
        self._log = LogWriter(self._partial_log, handle=_text_handle(log_fd))
        trace_fd, self._partial_trace = create_temporary(self.path, "trace.csv", ".partial")
        self._trace = _text_handle(trace_fd)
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

    def pose(self, pose: tuple[float, float, float], decision: str = "") -> None:
        """Write one pose of the trace, and how the action that led to it was chosen."""
        assert self._trace is not None, "the run folder is closed"
        try:
            self._trace_rows.writerow((self.trial, *(repr(float(v)) for v in pose), decision))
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

    def steps_by(
        self, decision: str, *, most: int = 20_000
    ) -> list[list[tuple[float, float, float, float]]]:
        """Each trial's steps whose action was chosen by ``decision``, as ``(x0, y0, x1, y1)``.

        At most ``most`` a trial; ``decision`` is the agent's word (``trace.csv``'s column).
        """
        self._flush()
        steps: list[list[tuple[float, float, float, float]]] = [[] for _ in self.poses_per_trial]
        last: tuple[int, float, float] | None = None
        for trial, x, y, _, row_decision in self._read_rows():
            k = trial - 1
            follows = last is not None and last[0] == trial and k < len(steps)
            if row_decision == decision and follows and len(steps[k]) < most:
                assert last is not None
                steps[k].append((last[1], last[2], x, y))
            last = (trial, x, y)
        return steps

    def last_poses(self) -> list[tuple[float, float, float]]:
        """Each trial's last pose ``(x, y, heading)``: where it ended (a dwell starts there)."""
        self._flush()
        last: dict[int, tuple[float, float, float]] = {}
        for trial, x, y, heading, _ in self._read_rows():
            last[trial] = (x, y, heading)
        return [last[k] for k in sorted(last)]

    def _read_trace(self) -> Iterator[tuple[int, float, float]]:
        for trial, x, y, _, _ in self._read_rows():
            yield trial, x, y

    def _read_rows(self) -> Iterator[tuple[int, float, float, float, str]]:
        with self._partial_trace.open(encoding="utf-8", newline="") as handle:
            rows = csv.reader(handle)
            next(rows)
            for row in rows:
                decision = row[4] if len(row) > 4 else ""
                yield int(row[0]), float(row[1]), float(row[2]), float(row[3]), decision

    def _flush(self) -> None:
        if self._trace is not None:
            self._trace.flush()

    def end_streams(self) -> None:
        """Close the streamed log and trace (idempotent): they are complete."""
        log = getattr(self, "_log", None)
        if log is not None:
            log.close()
        if self._trace is not None:
            self._trace.close()
            self._trace = None

    def close(self) -> None:
        """Close the streamed files, drop what was staged and let the lock go (idempotent).

        The folder stays marked incomplete, with the log so far in its ``.partial`` file.
        """
        try:
            self.end_streams()
        finally:
            self.stage.discard()
            self._lock.release()

    def complete(self, *, trace: bool = True) -> None:
        """Put every staged file, the log (and the trace, if ``trace``) in place; mark it whole.

        The renames come only after every file is written; the ``INCOMPLETE`` marker goes last.
        """
        try:
            self.end_streams()
            self.stage.adopt(self._partial_log, self.log_path, keep=True)
            if trace:
                self.stage.adopt(self._partial_trace, self.trace_path)
            self.stage.commit()
            if not trace:
                self._partial_trace.unlink(missing_ok=True)
            (self.path / INCOMPLETE).unlink(missing_ok=True)
        finally:
            self.close()


def _text_handle(fd: int) -> IO[str]:
    return os.fdopen(fd, "w", encoding="utf-8", newline="")
