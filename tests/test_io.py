"""Atomic writes: whole files or none, with the mode a plain ``open`` would give."""

import os
import stat
from collections.abc import Iterator
from pathlib import Path

import pytest

from sbl.io import Staging, atomic_write_bytes, atomic_write_json, atomic_write_text


@pytest.fixture
def umask_022() -> Iterator[None]:
    old = os.umask(0o022)
    try:
        yield
    finally:
        os.umask(old)


def mode(path: Path) -> int:
    return stat.S_IMODE(path.stat().st_mode)


def test_files_follow_the_umask(tmp_path: Path, umask_022: None) -> None:
    assert mode(atomic_write_bytes(tmp_path / "a.bin", b"\x00")) == 0o644
    assert mode(atomic_write_text(tmp_path / "sub" / "b.txt", "b")) == 0o644
    assert mode(atomic_write_json(tmp_path / "c.json", {"c": 1})) == 0o644
    os.umask(0o077)
    assert mode(atomic_write_text(tmp_path / "private.txt", "p")) == 0o600


def test_a_rewrite_replaces_the_file_and_leaves_no_temporary(tmp_path: Path) -> None:
    target = tmp_path / "out.json"
    atomic_write_json(target, {"n": 1})
    atomic_write_json(target, {"n": 2}, indent=None)
    assert target.read_text(encoding="utf-8") == '{"n": 2}\n'
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_a_failed_write_leaves_the_old_file_and_no_temporary(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    target = tmp_path / "out.json"
    atomic_write_text(target, "old\n")

    def crash(src: object, dst: object) -> None:
        raise OSError("disk gone")

    monkeypatch.setattr(os, "replace", crash)
    with pytest.raises(OSError, match="disk gone"):
        atomic_write_text(target, "new\n")
    assert target.read_text(encoding="utf-8") == "old\n"
    assert [p.name for p in tmp_path.iterdir()] == ["out.json"]


def test_staged_lines_are_written_as_they_come_and_put_in_place_on_commit(tmp_path: Path) -> None:
    # Issue 32: learning.csv (a line a step) was one list of every line, ~125 bytes a step.
    made: list[int] = []

    def lines() -> Iterator[str]:
        for k in range(10_000):
            made.append(k)
            yield f"{k},{k * k}"

    target = tmp_path / "curve.csv"
    with Staging() as stage:
        stage.write_lines(target, lines())
        assert not target.exists() and len(made) == 10_000  # staged, not yet in place
        stage.commit()
    assert target.read_text(encoding="utf-8") == "".join(f"{k},{k * k}\n" for k in range(10_000))
    with Staging() as stage:
        stage.write_lines(tmp_path / "empty.csv", iter(()))
        stage.commit()
    assert (tmp_path / "empty.csv").read_bytes() == b""
