"""Frames and commands on one time line, as the steps of a recorded run.

The rule (docs/bags.md states it too):

* Commands in a row that mean the same action (:class:`~sbl.bags.decode.CommandThresholds`) are
  one **run**; a run begins with its first command and ends where the next run begins. A run of
  commands below the thresholds is no action (unless the idle action is ``stop``), but it ends
  the run before it, so two ``forward`` commands with a stop between are two actions.
* The scene **before** an action is the last frame at or before its run begins, and it must have
  been taken after the run before began (an older frame would not show what that run did).
* The scene **after** is the last frame at or before the next action begins; with a settle time
  ``S``, at or before ``S`` after this run ends if that comes first. It must have been taken
  after the action began.
* An action without both frames is dropped (``commands with no frame``); a frame that is no
  action's scene before or after is dropped (``frames with no command``). Both are counted.

An action whose scene after is the next action's scene before continues the log; otherwise the
log line of its scene after ends a stretch (no action), and the next action starts a new one.

>>> runs = command_runs([(0, "forward"), (5, "forward"), (10, None), (20, "left")])
>>> [(run.start, run.action) for run in runs]
[(0, 'forward'), (10, None), (20, 'left')]
>>> frames = [(t, f"scene{t}") for t in (-1, 9, 19, 29)]
>>> aligned = Aligner(runs, settle=None)
>>> lines = [line for t, scene in frames for line in aligned.frame(t, scene)] + aligned.finish()
>>> lines
[('scene-1', 'forward'), ('scene19', 'left'), ('scene29', None)]
>>> aligned.counts
AlignmentCounts(frames=4, frames_used=3, actions=2, actions_dropped=0)
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable
from dataclasses import dataclass
from typing import Generic, TypeVar

__all__ = ["Aligner", "AlignmentCounts", "CommandRun", "command_runs"]

Scene = TypeVar("Scene")


@dataclass(frozen=True, slots=True)
class CommandRun:
    """Commands in a row that mean one action.

    Attributes:
        start: the time of its first command, ns.
        end: when the next run begins, ns (the time of its last command for the bag's last run).
        action: the action, ``None`` below the thresholds (no action).
    """

    start: int
    end: int
    action: str | None


def command_runs(commands: Iterable[tuple[int, str | None]]) -> list[CommandRun]:
    """The runs of ``(time, action)`` commands given in time order."""
    starts: list[tuple[int, str | None]] = []
    last_time: int | None = None
    for time, action in commands:
        if not starts or starts[-1][1] != action:
            starts.append((time, action))
        last_time = time
    runs: list[CommandRun] = []
    for index, (start, action) in enumerate(starts):
        end = starts[index + 1][0] if index + 1 < len(starts) else last_time
        assert end is not None
        runs.append(CommandRun(start, end, action))
    return runs


@dataclass(frozen=True, slots=True)
class AlignmentCounts:
    """What the alignment kept and dropped.

    Attributes:
        frames: frames seen.
        frames_used: frames that are some action's scene before or after.
        actions: actions kept (each has its scene before and after).
        actions_dropped: actions dropped for want of a frame before or after.
    """

    frames: int
    frames_used: int
    actions: int
    actions_dropped: int

    @property
    def frames_dropped(self) -> int:
        """Frames with no command."""
        return self.frames - self.frames_used


@dataclass(frozen=True, slots=True)
class _Query:
    # "The last frame at or before `until`, taken after `after`", for action `run`.
    until: float
    after: float
    run: int
    is_before: bool


class Aligner(Generic[Scene]):
    """Turns frames, given one at a time in time order, into log lines ``(scene, action)``.

    The commands are known in advance (they are small); frames stream through, and only the
    latest frame and the current action's scene before are held, whatever the bag's length.

    Args:
        runs: the command runs, in time order.
        settle: seconds after a run ends by which its scene after is taken; ``None``: none.
    """

    def __init__(self, runs: list[CommandRun], settle: float | None) -> None:
        self._actions: list[str] = []
        queries: list[_Query] = []
        action_runs = [i for i, run in enumerate(runs) if run.action is not None]
        for k, i in enumerate(action_runs):
            run = runs[i]
            assert run.action is not None
            self._actions.append(run.action)
            previous_start = runs[i - 1].start if i > 0 else -math.inf
            following = runs[action_runs[k + 1]].start if k + 1 < len(action_runs) else math.inf
            cut = following if settle is None else min(following, run.end + settle * 1e9)
            queries.append(_Query(run.start, previous_start, k, is_before=True))
            queries.append(_Query(cut, run.start, k, is_before=False))
        self._queries = deque(queries)
        self._latest: tuple[int, int, Scene] | None = None  # (index, time, scene)
        self._before: tuple[int, Scene] | None = None
        self._open: tuple[int, Scene] | None = None  # the last line's scene after, pending
        self._frames = 0
        self._last_used = -1
        self._used = 0
        self._kept = 0
        self._dropped = 0

    @property
    def counts(self) -> AlignmentCounts:
        """What was kept and dropped so far."""
        return AlignmentCounts(self._frames, self._used, self._kept, self._dropped)

    def frame(self, time: int, scene: Scene) -> list[tuple[Scene, str | None]]:
        """Take the next frame (times never decrease); return the log lines it completes."""
        lines: list[tuple[Scene, str | None]] = []
        while self._queries and self._queries[0].until < time:
            self._answer(self._queries.popleft(), lines)
        self._latest = (self._frames, time, scene)
        self._frames += 1
        return lines

    def finish(self) -> list[tuple[Scene, str | None]]:
        """After the last frame: the remaining lines, the last one without an action."""
        lines: list[tuple[Scene, str | None]] = []
        while self._queries:
            self._answer(self._queries.popleft(), lines)
        self._close(lines)
        return lines

    def _answer(self, query: _Query, lines: list[tuple[Scene, str | None]]) -> None:
        latest = self._latest
        found = latest if latest is not None and latest[1] > query.after else None
        if query.is_before:
            self._before = None if found is None else (found[0], found[2])
            return
        before, self._before = self._before, None
        if before is None or found is None:
            self._dropped += 1
            return
        if self._open is None or self._open[0] != before[0]:
            self._close(lines)
            self._use(before[0])
        lines.append((before[1], self._actions[query.run]))
        self._open = (found[0], found[2])
        self._use(found[0])
        self._kept += 1

    def _close(self, lines: list[tuple[Scene, str | None]]) -> None:
        if self._open is not None:
            lines.append((self._open[1], None))
            self._open = None

    def _use(self, index: int) -> None:
        if index != self._last_used:
            self._used += 1
            self._last_used = index
