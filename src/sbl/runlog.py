"""Recorded runs as JSON lines: one ``{"scene": …, "action": "forward"}`` object a line.

Line ``i`` holds the scene perceived before action ``i``; the last line has no action. A line may
carry ``"goal": true`` when the hidden-goal signal was on in its scene. ``sbl learn`` replays a log
with ``observe(scene_i, action_i, scene_{i+1})`` for every line that has an action.

>>> import tempfile, pathlib
>>> from sbl.percepts import Scene, name_problem
>>> path = pathlib.Path(tempfile.mkdtemp()) / "run.jsonl"
>>> entries = [LogEntry(Scene.from_json({"range": {"value": 1}}), "forward", False),
...            LogEntry(Scene.from_json({"range": {"value": 0.5}}), None, True)]
>>> _ = write_log(path, entries)
>>> read_log(path) == entries
True
"""

from __future__ import annotations

import json
import os
from collections.abc import Iterable, Iterator, Mapping
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, Any

from sbl.errors import LogError, SceneError
from sbl.io import MAX_TEXT_BYTES, atomic_write_text, iter_lines, loads_json, named_os_error, shown
from sbl.percepts import Scene, name_problem

__all__ = [
    "MAX_LINE_BYTES",
    "LogEntry",
    "LogWriter",
    "entry_from_json",
    "iter_log",
    "read_log",
    "write_log",
]

MAX_LINE_BYTES = MAX_TEXT_BYTES
"""Longest line of a log ``sbl`` reads (1 MiB); a log may have any number of lines."""

_KEYS = frozenset({"scene", "action", "goal"})


@dataclass(frozen=True, slots=True)
class LogEntry:
    """One line of a recorded run.

    Attributes:
        scene: What was perceived.
        action: The action executed next, ``None`` on the last line.
        goal: Whether the goal signal was on in this scene.
    """

    scene: Scene
    action: str | None = None
    goal: bool = False

    def to_json(self) -> dict[str, Any]:
        """The line's JSON object (``action`` and ``goal`` only when there is one / it is on)."""
        obj: dict[str, Any] = {"scene": self.scene.to_json()}
        if self.action is not None:
            obj["action"] = self.action
        if self.goal:
            obj["goal"] = True
        return obj

    def dumps(self) -> str:
        """The line's text, without the newline."""
        return json.dumps(self.to_json(), allow_nan=False, ensure_ascii=False)


def entry_from_json(raw: Any, *, where: str) -> LogEntry:
    """Validate one line's object; :class:`LogError` naming ``where`` (``file:line``)."""
    if not isinstance(raw, Mapping):
        raise LogError(f"{where}: expected an object with 'scene', got {type(raw).__name__}")
    unknown = sorted(set(raw) - _KEYS)
    if unknown:
        raise LogError(f"{where}: unknown key {unknown[0]!r} (known: action, goal, scene)")
    if "scene" not in raw:
        raise LogError(f"{where}: missing 'scene'")
    try:
        scene = Scene.from_json(raw["scene"], where=where)
    except SceneError as exc:
        raise LogError(str(exc)) from None
    action = raw.get("action")
    problem = None if action is None else name_problem(action)
    if problem is not None:
        raise LogError(f"{where}: 'action': {problem}, got {action!r}")
    goal = raw.get("goal", False)
    if not isinstance(goal, bool):
        raise LogError(f"{where}: 'goal' must be true or false, got {goal!r}")
    return LogEntry(scene, action, goal)


def iter_log(path: str | os.PathLike[str]) -> Iterator[LogEntry]:
    """Read and validate a log one line at a time; blank lines are skipped.

    Memory does not grow with the log: each line is read, validated and handed on. Lines end at
    a newline only, so a U+2028 inside a name is no line break; a UTF-8 byte order mark is dropped.
    Only a regular file is read, each line at most :data:`MAX_LINE_BYTES`.

    Raises:
        LogError: ``file:line: what`` for the first malformed line, or an unreadable file.
    """
    for number, line in iter_lines(path, what="log", error=LogError, limit=MAX_LINE_BYTES):
        if not line.strip():
            continue
        where = f"{shown(os.fspath(path))}:{number}"
        raw = loads_json(line, where=where, error=LogError)
        yield entry_from_json(raw, where=where)


def read_log(path: str | os.PathLike[str]) -> list[LogEntry]:
    """Read and validate a whole log (:func:`iter_log`'s entries as a list).

    Raises:
        LogError: ``file:line: what`` for the first malformed line, or an unreadable file.
    """
    return list(iter_log(path))


def write_log(path: str | os.PathLike[str], entries: Iterable[LogEntry]) -> Path:
    """Write a whole log atomically."""
    return atomic_write_text(path, "".join(entry.dumps() + "\n" for entry in entries))


class LogWriter:
    """Append entries one at a time as a run goes on; each line is flushed when written.

    A crash leaves every complete line readable (the last one may carry an action whose outcome
    was never seen; :func:`read_log` accepts it, and replays ignore it).

    >>> import tempfile, pathlib
    >>> path = pathlib.Path(tempfile.mkdtemp()) / "run.jsonl"
    >>> with LogWriter(path) as log:
    ...     log.write(Scene.from_json({"range": {"value": 1}}), "forward")
    ...     log.write(Scene.from_json({"range": {"value": 0.5}}))
    >>> [entry.action for entry in read_log(path)]
    ['forward', None]
    """

    def __init__(self, path: str | os.PathLike[str], *, handle: IO[str] | None = None) -> None:
        """Start the log at ``path``, or write it through ``handle`` (a file opened at ``path``)."""
        self.path = Path(path)
        if handle is None:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            handle = self.path.open("w", encoding="utf-8")
        self._handle: IO[str] | None = handle

    def write(self, scene: Scene, action: str | None = None, *, goal: bool = False) -> None:
        """Append one line."""
        self.write_entry(LogEntry(scene, action, goal))

    def write_entry(self, entry: LogEntry) -> None:
        """Append one entry."""
        if self._handle is None:
            raise LogError(f"{self.path}: the log writer is closed")
        try:
            self._handle.write(entry.dumps() + "\n")
            self._handle.flush()
        except OSError as exc:
            raise named_os_error(exc, str(self.path)) from None

    def close(self) -> None:
        """Close the file (idempotent)."""
        if self._handle is not None:
            self._handle.close()
            self._handle = None

    def __enter__(self) -> LogWriter:
        return self

    def __exit__(
        self,
        exc_type: type[BaseException] | None,
        exc: BaseException | None,
        tb: TracebackType | None,
    ) -> None:
        self.close()
