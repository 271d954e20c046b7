"""``sbl arena`` on a small run."""

import json
from pathlib import Path

import pytest

from sbl.cli import main
from sbl.percepts import Scene


def test_random_walk_writes_frames_and_pictures(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = tmp_path / "arena.toml"
    # A platform under the start makes the first frame a goal frame.
    config.write_text("[start]\nx = 1.0\ny = 1.0\n[platform]\nx = 1.0\ny = 1.0\nradius = 0.3\n")
    out = tmp_path / "run"
    main(["arena", "--config", str(config), "--seed", "3", "--steps", "25", "--out", str(out)])
    lines = (out / "frames.jsonl").read_text().splitlines()
    assert len(lines) == 26
    records = [json.loads(line) for line in lines]
    for record in records[:-1]:
        assert set(record) <= {"scene", "action", "goal"}
        assert record["action"] in {"forward", "backward", "left", "right"}
        Scene.from_json(record["scene"])
    assert "action" not in records[-1]
    assert records[0]["goal"] is True
    for name in ("camera.png", "topdown.png"):
        assert (out / name).read_bytes().startswith(b"\x89PNG")
    printed = capsys.readouterr().out
    assert str(out / "frames.jsonl") in printed
    assert str(out / "topdown.png") in printed


def test_same_seed_same_log(tmp_path: Path) -> None:
    for name in ("a", "b"):
        main(["arena", "--seed", "9", "--steps", "15", "--out", str(tmp_path / name)])
    first = (tmp_path / "a" / "frames.jsonl").read_text()
    assert first == (tmp_path / "b" / "frames.jsonl").read_text()


def test_bad_config_exits_2_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = tmp_path / "arena.toml"
    config.write_text('[camera]\nwidth = "abc"\n')
    with pytest.raises(SystemExit) as caught:
        main(["arena", "--config", str(config), "--out", str(tmp_path / "run")])
    assert caught.value.code == 2
    error = capsys.readouterr().err
    assert error.strip() == f"sbl: error: {config}: camera.width: expected an integer, got 'abc'"
    assert not (tmp_path / "run").exists()


@pytest.mark.parametrize("name", ["frames.jsonl", "camera.png", "topdown.png"])
@pytest.mark.parametrize("how", ["same", "dotdot", "symlink", "hardlink"])
def test_a_config_that_is_an_output_is_refused_before_any_work(
    tmp_path: Path, capsys: pytest.CaptureFixture[str], name: str, how: str
) -> None:
    # Issue 32: no input is ever an output, through `..`, symbolic or hard links.
    out = tmp_path / "walk"
    out.mkdir()
    original = tmp_path / "arena.toml"
    original.write_text("[robot]\nturn_deg = 30.0\n")
    config = {
        "same": out / name,
        "dotdot": out / "sub" / ".." / name,
        "symlink": out / name,
        "hardlink": out / name,
    }[how]
    if how == "same" or how == "dotdot":
        (out / name).write_text(original.read_text())
        (out / "sub").mkdir()
    elif how == "symlink":
        (out / name).symlink_to(original)
    else:
        (out / name).hardlink_to(original)
    before = {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()}
    with pytest.raises(SystemExit) as caught:
        main(["arena", "--config", str(config), "--out", str(out), "--steps", "3"])
    assert caught.value.code == 2
    error = capsys.readouterr().err
    assert error.count("\n") == 1
    assert "an output never replaces an input" in error and "--config" in error
    assert {p.name: p.read_bytes() for p in out.iterdir() if p.is_file()} == before
    assert original.read_text() == "[robot]\nturn_deg = 30.0\n"
