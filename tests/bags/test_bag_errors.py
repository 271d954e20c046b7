"""Bad bags: exit 2, one line naming the file (and the topic), nothing written."""

from __future__ import annotations

import json
import os
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("rosbags", reason="the bag tests need rosbags: pip install -e '.[ros]'")

from bag_recordings import (  # walk_fixture, walk_log_fixture: fixtures pytest finds here
    COLOURS,
    STEPS,
    Kind,
    Step,
    frame_times,
    record,
    run,
    walk_fixture,  # noqa: F401
    walk_log_fixture,  # noqa: F401
)
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_typestore

from sbl.bags.topics import bag_files
from sbl.percepts import Scene, Sensor


def refused(bag: Path, argv: list[str], tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> str:
    """Run ``sbl learn BAG ARGV`` with every output; check it failed cleanly; its error line."""
    out = tmp_path / "out"
    out.mkdir(exist_ok=True)
    outputs = ["--log-out", str(out / "log.jsonl"), "--model-out", str(out / "model.json")]
    code = run(["learn", str(bag), *COLOURS, *argv, *outputs])
    captured = capsys.readouterr()
    assert code == 2, captured
    lines = captured.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("sbl: error: "), captured.err
    assert "Traceback" not in captured.err and captured.out == ""
    assert list(out.iterdir()) == []  # nothing written, no temporary file left
    return lines[0]


def test_a_file_that_is_no_bag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    fake = tmp_path / "notes.bag"
    fake.write_text("these are my notes, not a bag\n", encoding="utf-8")
    line = refused(fake, [], tmp_path, capsys)
    assert str(fake) in line and "not a readable ROS bag" in line


def test_a_folder_that_is_no_bag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    folder = tmp_path / "photos"
    folder.mkdir()
    (folder / "a.txt").write_text("x", encoding="utf-8")
    line = refused(folder, [], tmp_path, capsys)
    assert (
        line == f"sbl: error: {folder}: not a ROS bag (a folder with metadata.yaml, .mcap or .db3)"
    )


@pytest.mark.parametrize("kind", ["mcap", "sqlite3", "ros1"])
def test_a_truncated_bag(
    kind: Kind, walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(tmp_path / ("cut.bag" if kind == "ros1" else "cut"), kind, walk)
    storage = bag if kind == "ros1" else next(p for p in bag.iterdir() if p.suffix != ".yaml")
    data = storage.read_bytes()
    storage.write_bytes(data[: len(data) // 2])
    line = refused(bag, [], tmp_path, capsys)
    assert str(bag) in line


def test_a_missing_topic_lists_the_bags_topics(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(tmp_path / "walk", "mcap", walk)
    line = refused(bag, ["--image-topic", "/front/image"], tmp_path, capsys)
    assert line == (
        f"sbl: error: {bag}: --image-topic /front/image: no such topic "
        "(topics: /camera/image_raw, /cmd_vel, /scan)"
    )


def test_an_ambiguous_topic_lists_the_candidates(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(tmp_path / "walk", "sqlite3", walk, also_on="/rear/image_raw")
    line = refused(bag, [], tmp_path, capsys)
    assert line == (
        f"sbl: error: {bag}: 2 image topics, pick one with --image-topic: "
        "/camera/image_raw (sensor_msgs/Image), /rear/image_raw (sensor_msgs/Image)"
    )
    # Named, the choice is made.
    assert run(["learn", str(bag), *COLOURS, "--image-topic", "/rear/image_raw"]) == 0


def test_a_topic_of_the_wrong_type(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(tmp_path / "walk.bag", "ros1", walk)
    line = refused(bag, ["--image-topic", "/scan"], tmp_path, capsys)
    assert line == (
        f"sbl: error: {bag}: /scan: unsupported message type sensor_msgs/LaserScan for the image "
        "topic (expected sensor_msgs/CompressedImage or sensor_msgs/Image)"
    )


def test_no_command_topic(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    still = [type(step)(step.scene, step.image, None) for step in walk]
    bag = record(tmp_path / "still", "mcap", still)
    line = refused(bag, [], tmp_path, capsys)
    assert line.startswith(f"sbl: error: {bag}: no command topic (")
    assert "/camera/image_raw (sensor_msgs/Image)" in line


def test_an_unsupported_encoding(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(tmp_path / "yuv", "mcap", walk, encoding="yuv422")
    line = refused(bag, [], tmp_path, capsys)
    assert line.startswith(
        f"sbl: error: {bag}: /camera/image_raw: message 1: unsupported image encoding 'yuv422'"
    )


def test_a_compressed_image_that_is_not_jpeg_or_png(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = record(tmp_path / "jpeg", "mcap", walk, image_type="jpeg")
    # Corrupt every compressed frame's bytes in place (same length, so the bag stays whole).
    storage = next(p for p in bag.iterdir() if p.suffix == ".mcap")
    data = storage.read_bytes().replace(b"\xff\xd8\xff", b"GIF")
    storage.write_bytes(data)
    line = refused(bag, [], tmp_path, capsys)
    assert line == (
        f"sbl: error: {bag}: /camera/image_raw: message 1: cannot decode the compressed image "
        "(format 'jpeg'; read: JPEG, PNG)"
    )


def test_compressed_images_without_pillow_say_how_to_install_it(
    walk: list[Step],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    # Issue 30: every import an option triggers is one line with its install command.
    bag = record(tmp_path / "png", "mcap", walk, image_type="png")
    monkeypatch.setitem(sys.modules, "PIL", None)  # `from PIL import ...` fails, as if absent
    line = refused(bag, [], tmp_path, capsys)
    assert line == (
        f"sbl: error: {bag}: /camera/image_raw: message 1: decoding compressed images needs "
        "Pillow: pip install 'sbl[ros]'"
    )


def test_a_16_bit_png_is_refused_not_read_as_white(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Issue 32: a depth camera's 16-bit PNGs became all white (0 rules, exit 0).
    bag = record(tmp_path / "depth", "mcap", walk, image_type="png16")
    line = refused(bag, [], tmp_path, capsys)
    assert line == (
        f"sbl: error: {bag}: /camera/image_raw: message 1: a 16-bit PNG (a depth camera's?): "
        "only 8-bit images are read"
    )


def test_a_camera_that_changes_resolution_mid_bag_is_refused(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # From frame 31 on, every image twice as large each way (a camera reconfigured mid-run).
    doubled = [
        replace(step, image=np.repeat(np.repeat(step.image, 2, axis=0), 2, axis=1))
        if k >= 30
        else step
        for k, step in enumerate(walk)
    ]
    height, width = walk[0].image.shape[:2]
    bag = record(tmp_path / "zoom", "mcap", doubled)
    line = refused(bag, [], tmp_path, capsys)
    assert line == (
        f"sbl: error: {bag}: /camera/image_raw: message 31: a frame of {2 * width}×{2 * height} "
        f"pixels after frames of {width}×{height}: a camera that changes resolution mid-bag is "
        "not one camera to learn from; split the bag where it changes"
    )


def test_a_range_reading_that_is_no_distance_names_the_bag_and_topic(
    walk: list[Step],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    # Issue 32: range errors from a bag named neither the bag nor the topic.
    broken = list(walk)
    broken[10] = replace(walk[10], scene=Scene({**walk[10].scene, "range": Sensor(-2.5)}))
    bag = record(tmp_path / "sonar", "mcap", broken, range_type="range")
    line = refused(bag, [], tmp_path, capsys)
    assert line == (
        f"sbl: error: {bag}: /scan: message 11: a range reading of -2.5 m (a distance from 0 "
        "to 1e+12 m is read)"
    )


def test_an_empty_bag(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    store = get_typestore(Stores.ROS2_HUMBLE)
    bag = tmp_path / "empty"
    with Writer(bag, version=9, storage_plugin=StoragePlugin.MCAP) as writer:
        writer.add_connection("/camera/image_raw", "sensor_msgs/msg/Image", typestore=store)
    line = refused(bag, [], tmp_path, capsys)
    assert line == f"sbl: error: {bag}: the bag is empty (no messages)"


def test_timestamps_going_backwards(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    stamps = frame_times(STEPS)
    stamps[20] = stamps[18]  # the camera's clock jumped back one second at frame 20
    bag = record(tmp_path / "clock.bag", "ros1", walk, stamps=stamps)
    line = refused(bag, [], tmp_path, capsys)
    assert line.startswith(f"sbl: error: {bag}: /camera/image_raw: message 21: timestamps go back")


def test_bag_options_on_a_log_are_refused(
    walk_log: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    assert run(["learn", str(walk_log), "--image-topic", "/camera"]) == 2
    assert capsys.readouterr().err == (
        f"sbl: error: --image-topic: only for a ROS bag, and {walk_log} is none\n"
    )


@pytest.mark.parametrize(
    ("argv", "problem"),
    [
        (["--palette", "Red"], "palette: 'Red': expected NAME=#rrggbb"),
        (["--background", "grey"], "--background: expected a colour as #rrggbb, got 'grey'"),
        (["--range-sector", "0"], "--range-sector"),
        (["--linear-threshold", "-1"], "--linear-threshold"),
    ],
)
def test_bad_option_values(
    argv: list[str],
    problem: str,
    walk: list[Step],
    tmp_path: Path,
    capsys: pytest.CaptureFixture[str],
) -> None:
    bag = record(tmp_path / "walk", "mcap", walk)
    assert problem in refused(bag, argv, tmp_path, capsys)


def test_a_metadata_naming_files_outside_its_folder_reads_only_the_folder(
    walk: list[Step], tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    # Issue 32's weak case, decided: rosbags finds a storage file by its name in the bag folder,
    # so a metadata.yaml naming ../../elsewhere/x.mcap reads the folder's x.mcap and nothing
    # outside; a FIFO planted at the outside path is never opened (it would hang).
    bag = record(tmp_path / "walk", "mcap", walk)
    (storage,) = (p for p in bag.iterdir() if p.suffix == ".mcap")
    outside = tmp_path / "elsewhere"
    outside.mkdir()
    os.mkfifo(outside / storage.name)
    metadata = bag / "metadata.yaml"
    text = metadata.read_text(encoding="utf-8")
    assert f"- {storage.name}" in text
    metadata.write_text(text.replace(f"- {storage.name}", f"- ../elsewhere/{storage.name}"))
    assert outside / storage.name not in bag_files(bag)
    assert storage in bag_files(bag)
    out = tmp_path / "out"
    assert run(["learn", str(bag), *COLOURS, "--model-out", str(out / "model.json")]) == 0
    capsys.readouterr()
    assert json.loads((out / "model.json").read_text(encoding="utf-8"))["rules"]
