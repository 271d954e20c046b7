"""The alignment rule of frames and commands (``sbl.bags.align``), on a jittery camera too."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags", reason="the bag tests need rosbags: pip install -e '.[ros]'")

from bag_recordings import (  # walk_fixture, walk_log_fixture: fixtures pytest finds here
    COLOURS,
    COMMAND_EVERY_NS,
    COMMANDS_PER_ACTION,
    STEPS,
    Step,
    command_start,
    frame_times,
    learned,
    record,
    walk_fixture,  # noqa: F401
    walk_log_fixture,  # noqa: F401
)

from sbl.bags import CommandThresholds, command_runs
from sbl.bags.align import Aligner, AlignmentCounts
from sbl.runlog import LogEntry, read_log, write_log

MS = 1_000_000


def jittery_times() -> list[int | None]:
    """Frame times off by up to 15 ms, frame 5 lost, frame 10 late, frame 15 early."""
    rng = np.random.default_rng(7)
    times: list[int | None] = [t + int(rng.integers(-15 * MS, 15 * MS)) for t in frame_times(STEPS)]
    times[5] = None  # dropped
    times[10] = frame_times(STEPS)[10] + 100 * MS  # after action 10's commands began
    times[15] = frame_times(STEPS)[15] - 200 * MS  # before action 14's stop
    return times


def rule(times: list[int | None], actions: list[str | None]) -> list[tuple[int, str | None]]:
    """The documented rule, written out plainly: log lines as (frame index, action)."""
    frames = [(t, i) for i, t in enumerate(times) if t is not None]

    def last(after: float, until: float) -> int | None:
        found = [i for t, i in frames if after < t <= until]
        return found[-1] if found else None

    stop = COMMANDS_PER_ACTION * COMMAND_EVERY_NS
    kept: list[tuple[int, str, int]] = []  # (frame before, action, frame after)
    for k, action in enumerate(actions):
        if action is None:
            continue
        start = command_start(k)
        previous = command_start(k - 1) + stop if k > 0 else -math.inf
        following = command_start(k + 1) if k + 1 < len(actions) and actions[k + 1] else math.inf
        before, after = last(previous, start), last(start, following)
        if before is not None and after is not None:
            kept.append((before, action, after))
    lines: list[tuple[int, str | None]] = []
    for n, (before, action, _) in enumerate(kept):
        if n > 0 and kept[n - 1][2] != before:
            lines.append((kept[n - 1][2], None))  # the stretch before ends without an action
        lines.append((before, action))
    lines.append((kept[-1][2], None))
    return lines


def test_a_jittery_camera_is_aligned_by_the_documented_rule(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    times = jittery_times()
    bag = record(tmp_path / "jitter", "mcap", walk, times=times)
    converted = tmp_path / "converted.jsonl"
    got = learned([str(bag), *COLOURS, "--log-out", str(converted)], capsys)
    expected = rule(times, [step.action for step in walk])
    entries = read_log(converted)
    assert [entry.action for entry in entries] == [action for _, action in expected]
    for entry, (i, _) in zip(entries, expected, strict=True):
        blobs = {name: p for name, p in entry.scene.items() if name != "range"}
        assert blobs == {name: p for name, p in walk[i].scene.items() if name != "range"}
    # Read by hand: action 4 has no frame after it (frame 5 was lost) and 5 none before it;
    # frame 10 came after action 10 began, so 9 has none after and 10 none before; frame 15
    # came before action 14 stopped: it is 14's scene after, and 15 has none before.
    assert got["bag"]["actions"] == STEPS - 5
    assert got["bag"]["dropped"] == {
        "frames_with_no_command": 1,  # frame 10
        "frames_with_no_range": 0,
        "commands_with_no_frame": 5,
    }
    frames = [i for i, _ in expected]
    ends = [i for i, action in expected if action is None]
    assert ends == [4, 9, 15, STEPS]
    assert 5 not in frames and 10 not in frames
    # The scenes are the frames' own: the rules are those of the walk cut as the rule cuts it.
    cut = write_log(tmp_path / "cut.jsonl", [LogEntry(walk[i].scene, a) for i, a in expected])
    expected_rules = learned([str(cut)], capsys)
    assert got["rules"] == expected_rules["rules"]


def test_runs_of_one_command_are_one_action_and_a_stop_ends_a_run() -> None:
    runs = command_runs(
        [(0, "forward"), (1, "forward"), (2, "forward"), (3, None), (4, "forward"), (5, "left")]
    )
    assert [(r.start, r.end, r.action) for r in runs] == [
        (0, 3, "forward"),
        (3, 4, None),
        (4, 5, "forward"),
        (5, 5, "left"),
    ]


def test_the_scene_after_waits_at_most_the_settle_time() -> None:
    second = 1_000_000_000
    runs = command_runs([(0, "forward"), (second, None), (10 * second, "left")])
    frames = [
        (-1, "a"),
        (second + second // 2, "b"),
        (9 * second, "c"),
        (10 * second + second // 20, "d"),
    ]

    def lines(settle: float | None) -> tuple[list[tuple[str, str | None]], AlignmentCounts]:
        aligner: Aligner[str] = Aligner(runs, settle)
        out = [line for t, scene in frames for line in aligner.frame(t, scene)]
        return out + aligner.finish(), aligner.counts

    assert lines(None) == (
        [("a", "forward"), ("c", "left"), ("d", None)],
        AlignmentCounts(frames=4, frames_used=3, actions=2, actions_dropped=0),
    )
    assert lines(1.0) == (
        [("a", "forward"), ("b", None), ("c", "left"), ("d", None)],
        AlignmentCounts(frames=4, frames_used=4, actions=2, actions_dropped=0),
    )
    # Settled before any new frame: forward has no scene after and is dropped.
    assert lines(0.1)[1] == AlignmentCounts(frames=4, frames_used=2, actions=1, actions_dropped=1)


def test_a_stop_can_be_an_action() -> None:
    thresholds = CommandThresholds(idle_action="stop")
    commands = [(t, thresholds.action(v, 0.0)) for t, v in ((0, 0.3), (10, 0.0), (20, 0.3))]
    runs = command_runs(commands)
    aligner: Aligner[str] = Aligner(runs, None)
    frames = [(-1, "a"), (5, "b"), (15, "c"), (25, "d")]
    out = [line for t, scene in frames for line in aligner.frame(t, scene)] + aligner.finish()
    assert out == [("a", "forward"), ("b", "stop"), ("c", "forward"), ("d", None)]


@pytest.mark.parametrize(
    ("linear", "angular", "action"),
    [
        (0.06, 0.0, "forward"),
        (-0.06, 0.0, "backward"),
        (0.0, 0.11, "left"),
        (0.0, -0.11, "right"),
        (0.049, 0.099, None),
        (0.1, 0.5, "left"),  # the turn is 5 times its threshold, the move twice
        (-0.5, 0.1, "backward"),
        (0.05, 0.0, "forward"),  # at the threshold
    ],
)
def test_commands_become_actions_by_the_thresholds(
    linear: float, angular: float, action: str | None
) -> None:
    assert CommandThresholds(linear=0.05, angular=0.1).action(linear, angular) == action


def test_thresholds_are_settable(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(tmp_path / "walk", "sqlite3", walk)
    # The walk turns at 0.5 rad/s and moves at 0.2 m/s: above these thresholds only moves count
    # (a turn below them is no action, and the scene after a move is the one before the next).
    got = learned([str(bag), *COLOURS, "--angular-threshold", "0.6"], capsys)
    moves = sum(step.action in {"forward", "backward"} for step in walk)
    assert got["bag"]["actions"] == moves
    assert {rule["action"] for rule in got["rules"]} <= {"forward", "backward"}


def test_settle_and_stop_on_the_command_line(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # A 30 Hz camera: a frame every 33 ms, the commands of a step from 20 ms to 320 ms.
    bag = record(tmp_path / "fast", "mcap", walk, frames_per_step=15)
    converted = tmp_path / "settled.jsonl"
    settled = learned([str(bag), *COLOURS, "--settle", "0.1", "--log-out", str(converted)], capsys)
    # Each action's scene after is the frame at 400 ms, not the next step's first frame: every
    # action is a stretch of its own, two frames a step are scenes.
    assert settled["bag"]["actions"] == STEPS
    assert settled["bag"]["dropped"]["frames_with_no_command"] == 15 * (STEPS + 1) - 2 * STEPS
    assert [entry.action is None for entry in read_log(converted)] == [False, True] * STEPS
    stopping = learned([str(bag), *COLOURS, "--idle", "stop"], capsys)
    # The stops are actions too: each move's scene after is the frame at 300 ms, the stop's
    # scene before; the stop's scene after is the next step's first frame.
    assert stopping["bag"]["actions"] == 2 * STEPS
    assert "stop" in {rule["action"] for rule in stopping["rules"]}
