"""Run logs: validation errors name file and line; the streaming writer."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from sbl.errors import LogError
from sbl.percepts import Scene
from sbl.runlog import LogEntry, LogWriter, read_log, write_log

SCENE = {"Red": {"size": 10, "x": 1, "y": 2}}


def lines(path: Path, *objs: object) -> Path:
    path.write_text("".join(json.dumps(obj) + "\n" for obj in objs), encoding="utf-8")
    return path


def test_round_trip_with_goal(tmp_path: Path) -> None:
    entries = [
        LogEntry(Scene.from_json(SCENE), "forward"),
        LogEntry(Scene.from_json(SCENE), "left", goal=True),
        LogEntry(Scene.from_json(SCENE)),
    ]
    path = write_log(tmp_path / "log.jsonl", entries)
    assert read_log(path) == entries
    assert '"goal": true' in path.read_text(encoding="utf-8").splitlines()[1]


@pytest.mark.parametrize(
    ("bad", "message"),
    [
        ([1, 2], "expected an object"),
        ({"action": "forward"}, "missing 'scene'"),
        ({"scene": SCENE, "action": 3}, "'action': a name must be a string, got int"),
        ({"scene": SCENE, "action": ""}, "'action': a name must not be empty"),
        ({"scene": SCENE, "action": "go\nleft"}, "'action': a name must be printable"),
        ({"scene": SCENE, "goal": "yes"}, "'goal' must be true or false"),
        ({"scene": SCENE, "reward": 1}, "unknown key 'reward'"),
        ({"scene": {"Red": {"size": -1, "x": 0, "y": 0}}}, "must not be negative"),
    ],
)
def test_malformed_line_names_file_and_line(tmp_path: Path, bad: object, message: str) -> None:
    path = lines(tmp_path / "log.jsonl", {"scene": SCENE, "action": "left"}, bad)
    with pytest.raises(LogError, match=rf"^{re.escape(str(path))}:2: .*{message}"):
        read_log(path)


def test_bad_json_and_blank_lines(tmp_path: Path) -> None:
    path = tmp_path / "log.jsonl"
    path.write_text(json.dumps({"scene": SCENE}) + "\n\n{not json\n", encoding="utf-8")
    with pytest.raises(LogError, match=rf"^{re.escape(str(path))}:3: not valid JSON"):
        read_log(path)
    with pytest.raises(LogError, match="cannot read"):
        read_log(tmp_path / "missing.jsonl")


def test_streaming_writer_flushes_each_line(tmp_path: Path) -> None:
    path = tmp_path / "run" / "log.jsonl"
    writer = LogWriter(path)
    writer.write(Scene.from_json(SCENE), "forward")
    assert [entry.action for entry in read_log(path)] == ["forward"]  # readable mid-run
    writer.write(Scene.from_json(SCENE), goal=True)
    writer.close()
    writer.close()
    assert read_log(path)[-1] == LogEntry(Scene.from_json(SCENE), None, True)
    with pytest.raises(ValueError, match="closed"):
        writer.write(Scene.from_json(SCENE))
