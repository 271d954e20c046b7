"""Shared by the bag tests: one arena walk, its own log, and the CLI run in-process."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from sbl.cli import main

STEPS = 60  # a short walk keeps the folder fast; long enough to learn and to refine rules


def run(argv: list[str]) -> int:
    """``sbl ARGV``'s exit status."""
    with pytest.raises(SystemExit) as stop:
        main(argv)
        raise SystemExit(0)
    code = stop.value.code
    return code if isinstance(code, int) else 1


def learned(argv: list[str], capsys: pytest.CaptureFixture[str]) -> dict[str, Any]:
    """``sbl learn ARGV --json``'s object (the command must succeed)."""
    code = run(["learn", *argv, "--json"])
    captured = capsys.readouterr()
    assert code == 0, captured.err
    result: dict[str, Any] = json.loads(captured.out)
    return result


@pytest.fixture(scope="session")
def walk() -> list[Any]:
    pytest.importorskip("rosbags", reason="the bag tests need rosbags: pip install -e '.[ros]'")
    from bag_recordings import walk as arena_walk

    return arena_walk(seed=3, steps=STEPS)


@pytest.fixture(scope="session")
def walk_log(walk: list[Any], tmp_path_factory: pytest.TempPathFactory) -> Path:
    from bag_recordings import write_walk_log

    return write_walk_log(walk, tmp_path_factory.mktemp("walk") / "log.jsonl")
