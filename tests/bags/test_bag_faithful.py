"""``sbl learn BAG`` learns what ``sbl learn LOG`` learns from the same arena run.

The run is recorded as a robot would record it (camera, laser, velocity commands, with the
timing of ``bag_recordings``) in ROS 2 MCAP and sqlite3 bags and a ROS 1 bag.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

pytest.importorskip("rosbags", reason="the bag tests need rosbags: pip install -e '.[ros]'")

from bag_recordings import (  # walk_fixture, walk_log_fixture: fixtures pytest finds here
    COLOURS,
    KINDS,
    STEPS,
    Kind,
    Step,
    background_option,
    learned,
    palette_option,
    record,
    run,
    walk_fixture,  # noqa: F401
    walk_log_fixture,  # noqa: F401
    write_walk_log,
)
from bag_recordings import walk as arena_walk

from sbl.arena.config import NAMED_COLOURS, ArenaConfig
from sbl.learner import Learner
from sbl.runlog import read_log


def bag_path(tmp_path: Path, kind: Kind) -> Path:
    return tmp_path / ("run.bag" if kind == "ros1" else f"run_{kind}")


def rules_of(result: dict[str, Any]) -> dict[str, Any]:
    return {key: result[key] for key in ("rules", "rejected", "surprises")}


@pytest.mark.parametrize("kind", KINDS)
def test_a_bag_teaches_exactly_the_rules_of_the_runs_own_log(
    kind: Kind,
    walk: list[Step],
    walk_log: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    expected = learned([str(walk_log)], capsys)
    bag = record(bag_path(tmp_path, kind), kind, walk)
    got = learned([str(bag), *COLOURS], capsys)
    assert rules_of(got) == expected
    assert len(expected["rules"]) > 20 and expected["surprises"] > 0  # something was learned
    report = got["bag"]
    assert report["topics"] == {"image": "/camera/image_raw", "cmd": "/cmd_vel", "range": "/scan"}
    assert report["frames"] == STEPS + 1 and report["actions"] == STEPS
    assert report["commands"] == 4 * STEPS  # three moving and one stop a step
    assert report["dropped"] == {
        "frames_with_no_command": 0,
        "frames_with_no_range": 0,
        "commands_with_no_frame": 0,
    }


def test_a_camera_faster_than_the_commands_teaches_the_same(
    walk: list[Step], walk_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # 30 frames a second, an action every half second: each action's scenes are the last frames
    # before it and before the next one; the 14 frames between are dropped, and counted.
    bag = record(bag_path(tmp_path, "mcap"), "mcap", walk, frames_per_step=15)
    got = learned([str(bag), *COLOURS], capsys)
    assert rules_of(got) == learned([str(walk_log)], capsys)
    assert got["bag"]["frames"] == 15 * (STEPS + 1) and got["bag"]["actions"] == STEPS
    assert got["bag"]["dropped"]["frames_with_no_command"] == 14 * (STEPS + 1)


def test_the_converted_log_replays_to_the_same_rules_and_holds_the_runs_scenes(
    walk: list[Step], walk_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(bag_path(tmp_path, "mcap"), "mcap", walk)
    converted = tmp_path / "converted.jsonl"
    from_bag = learned([str(bag), *COLOURS, "--log-out", str(converted)], capsys)
    assert rules_of(learned([str(converted)], capsys)) == rules_of(from_bag)
    entries, originals = read_log(converted), read_log(walk_log)
    assert [e.action for e in entries] == [e.action for e in originals]
    for entry, original in zip(entries, originals, strict=True):
        blobs = {name: p for name, p in entry.scene.items() if name != "range"}
        assert blobs == {name: p for name, p in original.scene.items() if name != "range"}
        # A laser scan holds float32 metres: the reading to float32's precision.
        assert entry.scene["range"].get("value") == pytest.approx(
            original.scene["range"].get("value"), rel=1e-6, abs=1e-7
        )


def test_text_output_ends_with_what_the_bag_held(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(bag_path(tmp_path, "ros1"), "ros1", walk)
    assert run(["learn", str(bag), *COLOURS]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[-2].endswith(f"{STEPS} steps")
    assert lines[-1] == (
        f"{bag}: {STEPS + 1} frames on /camera/image_raw, {4 * STEPS} commands on /cmd_vel -> "
        f"{STEPS} actions; dropped 0 frames with no command, 0 commands with no frame, "
        "0 frames with no range reading"
    )


@pytest.mark.parametrize(
    ("options", "argv"),
    [
        ({"encoding": "bgr8"}, []),
        ({"encoding": "rgba8"}, []),
        ({"encoding": "bgra8"}, []),
        ({"image_type": "png"}, []),
        ({"range_type": "range"}, []),
        ({"commands": "stamped"}, []),
        ({}, ["--range-sector", "1"]),
    ],
)
def test_every_image_encoding_range_and_command_type_teaches_the_same(
    options: dict[str, Any],
    argv: list[str],
    walk: list[Step],
    walk_log: Path,
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    bag = record(bag_path(tmp_path, "mcap"), "mcap", walk, **options)
    assert rules_of(learned([str(bag), *COLOURS, *argv], capsys)) == learned(
        [str(walk_log)], capsys
    )


def test_jpeg_frames_are_perceived_by_their_nearest_colours(
    walk: list[Step], walk_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(bag_path(tmp_path, "mcap"), "mcap", walk, image_type="jpeg")
    converted = tmp_path / "jpeg.jsonl"
    learned([str(bag), *COLOURS, "--log-out", str(converted)], capsys)
    for entry, original in zip(read_log(converted), read_log(walk_log), strict=True):
        # JPEG blurs the edges between colours: a sliver one pixel wide at the image's edge
        # may be lost, every wall or floor of 50 pixels or more is found, at much its size.
        assert set(entry.scene) <= set(original.scene)
        for name, percept in original.scene.items():
            size = percept.get("size")
            if name != "range" and size is not None and size >= 50:
                assert entry.scene[name].get("size") == pytest.approx(size, rel=0.1)


def test_mono8_frames_are_grey(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(bag_path(tmp_path, "sqlite3"), "sqlite3", walk, encoding="mono8")
    got = learned([str(bag)], capsys)
    # The red channel of the arena's colours, as grey levels, and only those.
    colours = {int(colour.lstrip("#")[:2], 16) for colour in got["bag"]["palette"].values()}
    reds = {rgb[0] for rgb in NAMED_COLOURS.values()} | {30}
    assert colours <= reds
    assert all(value[1:3] == value[3:5] == value[5:7] for value in got["bag"]["palette"].values())


def test_colour_classes_are_found_in_the_bags_own_images(
    walk: list[Step], walk_log: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(bag_path(tmp_path, "mcap"), "mcap", walk)
    got = learned([str(bag), "--background", background_option()], capsys)
    arena = {
        name: value.lower() for name, value in (p.split("=") for p in palette_option().split(","))
    }
    # The five colours of the arena, found by looking and named as the arena names them (its
    # red, (220, 40, 40), is Red, not #dc2828): the percepts are the log's own, so the bag
    # teaches exactly the rules the run's log teaches, with no --palette given.
    assert got["bag"]["palette"] == arena
    assert set(arena) == {"Red", "Green", "Blue", "Yellow", "White"}
    assert rules_of(got) == learned([str(walk_log)], capsys)


def test_another_arenas_colours_are_named_as_it_names_them(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = ArenaConfig.from_mapping(
        {"arena": {"walls": ["orange", "purple", "cyan", "magenta"], "floor": "grey"}}
    )
    steps = arena_walk(5, 30, config)
    bag = record(bag_path(tmp_path, "sqlite3"), "sqlite3", steps)
    got = learned([str(bag), "--background", background_option()], capsys)
    arena = {
        name: value.lower()
        for name, value in (p.split("=") for p in palette_option(config).split(","))
    }
    assert got["bag"]["palette"] == arena
    assert set(arena) == {"Orange", "Purple", "Cyan", "Magenta", "Grey"}
    log = write_walk_log(steps, tmp_path / "log.jsonl")
    assert rules_of(got) == learned([str(log)], capsys)


def test_jpeg_frames_keep_the_arenas_names(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # JPEG moves a flat colour by a level or two ((220, 40, 41) for the red) and blurs edges:
    # the classes found are still nearest the arena's own colours, and named as it names them.
    # (The blue wall, seldom seen in this walk, spreads over many values, none frequent enough
    # to be a class.)
    bag = record(bag_path(tmp_path, "mcap"), "mcap", walk, image_type="jpeg")
    got = learned([str(bag), "--background", background_option()], capsys)
    assert {"Red", "Green", "Yellow", "White"} <= set(got["bag"]["palette"])
    assert set(got["bag"]["palette"]) <= {"Red", "Green", "Blue", "Yellow", "White"}


def test_the_palette_option_still_names_the_classes(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(bag_path(tmp_path, "mcap"), "mcap", walk)
    given = "North=#dc2828,East=#28b446,South=#2846dc,West=#ebd728,Floor=#f5f5f5"
    got = learned([str(bag), "--palette", given, "--background", background_option()], capsys)
    assert got["bag"]["palette"] == dict(item.split("=") for item in given.split(","))
    rules = json.dumps(got["rules"])
    assert "North" in rules and "Floor" in rules and "Red" not in rules


def test_a_model_learned_from_a_bag_runs_in_the_arena(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(bag_path(tmp_path, "ros1"), "ros1", walk)
    model = tmp_path / "model.json"
    learned([str(bag), *COLOURS, "--model-out", str(model)], capsys)
    assert len(Learner.load(model).rules) > 20
    out = tmp_path / "run"
    argv = ["run", "--model-in", str(model), "--trials", "1", "--max-actions", "5", "--json"]
    assert run([*argv, "--out", str(out)]) == 0
    summary = json.loads(capsys.readouterr().out.splitlines()[-1])
    assert summary["trials"][0]["actions"] >= 1
    # The run went on from the bag's model: the model it saved has seen the bag's steps and its.
    assert Learner.load(out / "model.json").steps > STEPS
