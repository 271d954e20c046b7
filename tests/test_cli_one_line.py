"""Issue 22: one line, always, on the real command line.

Paths with a newline or an escape sequence are escaped in ``sbl run``, ``sbl learn`` and ``sbl
arena``; a full standard output is named as such (a closed pipe ends quietly, issue 30);
MemoryError is one line; a model of actions the agent lacks is one warning line; ``sbl arena
--steps`` has a limit.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path
from typing import IO

import pytest

from sbl.cli import CLOSED_PIPE_STATUS, main
from sbl.learner import Learner
from sbl.percepts import Scene

LOG = (
    '{"scene": {"Red": {"size": 9, "x": 3, "y": 1}}, "action": "forward"}\n'
    '{"scene": {"Red": {"size": 12, "x": 3, "y": 1}}}\n'
)
NASTY = "evil\nsbl: ok\x1b[2J\u2028name"


def _sbl(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "sbl", *args], capture_output=True, text=True, timeout=300
    )


def _learn_into(tmp_path: Path, stdout: int | IO[str]) -> subprocess.CompletedProcess[str]:
    # `sbl learn` of LOG (written under tmp_path) with its standard output going to ``stdout``.
    log = tmp_path / "run.jsonl"
    log.write_text(LOG)
    return subprocess.run(
        [sys.executable, "-m", "sbl", "learn", str(log)],
        stdout=stdout,
        stderr=subprocess.PIPE,
        text=True,
        timeout=300,
    )


def _one_escaped_line(done: subprocess.CompletedProcess[str]) -> str:
    assert done.returncode == 2, done.stderr
    lines = done.stderr.strip().split("\n")
    assert len(lines) == 1, done.stderr
    assert "\x1b" not in done.stderr and "\u2028" not in done.stderr
    assert "Traceback" not in done.stderr
    return lines[0]


def test_paths_with_a_newline_or_an_escape_are_one_escaped_line(tmp_path: Path) -> None:
    bad = tmp_path / (NASTY + ".jsonl")
    bad.write_text('{"scene": 1}\n')
    line = _one_escaped_line(_sbl("learn", str(bad)))
    assert "evil\\nsbl: ok\\x1b[2J\\u2028name.jsonl:1" in line
    config = tmp_path / (NASTY + ".toml")
    config.write_text("[arena]\nsize = -1\n")
    for command in (["run", "--out", str(tmp_path / "o")], ["arena", "--out", str(tmp_path / "a")]):
        line = _one_escaped_line(_sbl(*command, "--config", str(config)))
        assert "evil\\nsbl: ok" in line
    folder = tmp_path / ("out" + NASTY)
    folder.write_text("a file, not a folder")
    line = _one_escaped_line(_sbl("run", "--out", str(folder)))
    assert "out" + "evil\\nsbl: ok" in line
    model = tmp_path / (NASTY + ".json")
    model.write_text('{"format": "sbl-model", "version": 1}')
    log = tmp_path / "ok.jsonl"
    log.write_text(LOG)
    _one_escaped_line(_sbl("learn", str(log), "--model-in", str(model)))


def test_a_closed_pipe_ends_quietly_with_status_141(tmp_path: Path) -> None:
    # The reader of the pipe is gone before the first line is written (`sbl learn | head -0`):
    # as a Unix tool, no word of it, and the status a shell gives a tool SIGPIPE ended (issue 30).
    read_end, write_end = os.pipe()
    os.close(read_end)
    try:
        done = _learn_into(tmp_path, write_end)
    finally:
        os.close(write_end)
    assert done.returncode == CLOSED_PIPE_STATUS == 141
    assert done.stderr == ""


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full")
def test_a_full_standard_output_is_named(tmp_path: Path) -> None:
    with open("/dev/full", "w") as full:
        done = _learn_into(tmp_path, full)
    line = _one_escaped_line(done)
    assert line.startswith("sbl: error: standard output") and "No space left" in line


def test_memory_error_is_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    def exhausted(*args: object, **kwargs: object) -> object:
        raise MemoryError

    monkeypatch.setattr(Learner, "observe", exhausted)
    log = tmp_path / "run.jsonl"
    log.write_text(LOG)
    with pytest.raises(SystemExit) as info:
        main(["learn", str(log)])
    err = capsys.readouterr().err.strip().splitlines()
    assert info.value.code == 2 and len(err) == 1
    assert err[0].startswith("sbl: error: out of memory")


def test_a_model_of_actions_the_agent_lacks_is_one_warning_line(tmp_path: Path) -> None:
    learner = Learner()
    red = [Scene.from_json({"Red": {"size": s, "x": 32, "y": 10}}) for s in (100, 150)]
    learner.observe(red[0], "jump", red[1])
    model = tmp_path / "model.json"
    learner.save(model)
    done = _sbl(
        "run", "--model-in", str(model), "--trials", "1", "--max-actions", "3",
        "--out", str(tmp_path / "out"),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    warnings = [line for line in done.stderr.splitlines() if "warning" in line]
    assert len(warnings) == 1, done.stderr
    assert warnings[0].startswith("sbl: warning: ") and "'jump'" in warnings[0]


def test_arena_steps_has_a_limit(tmp_path: Path) -> None:
    line = _one_escaped_line(_sbl("arena", "--steps", "10000000", "--out", str(tmp_path / "a")))
    assert "--steps" in line and "1000000" in line
    assert not (tmp_path / "a").exists()


def test_arena_streams_its_frames_and_writes_them_all(tmp_path: Path) -> None:
    out = tmp_path / "walk"
    done = _sbl("arena", "--steps", "30", "--out", str(out))
    assert done.returncode == 0, done.stderr
    lines = (out / "frames.jsonl").read_text().splitlines()
    assert len(lines) == 31 and "action" not in json.loads(lines[-1])
    assert sorted(p.name for p in out.iterdir()) == ["camera.png", "frames.jsonl", "topdown.png"]
