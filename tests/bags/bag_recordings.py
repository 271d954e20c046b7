"""Arena runs recorded as ROS bags, written with rosbags' own writers (the tests' only bags).

A walk is a real arena run: :class:`~sbl.arena.ArenaEnv` with random actions, each step's scene,
camera image and action kept, its log the project's JSON lines. :func:`record` writes it as a bag
the way a robot records one: each frame on ``/camera/image_raw`` (``sensor_msgs/Image``, or
``CompressedImage`` PNG) and a ``LaserScan`` on ``/scan`` stamped when it was taken and received
5 ms later; each action as ``Twist`` commands on ``/cmd_vel`` at 10 Hz from 20 ms after its frame
for 0.3 s, then one zero ``Twist`` (stop); a step every 0.5 s from 1,700,000,000 s.
"""

from __future__ import annotations

import functools
import io
import json
import math
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Final, Literal

import numpy as np
import pytest
from numpy.typing import NDArray

pytest.importorskip("rosbags", reason="the bag tests need rosbags: pip install -e '.[ros]'")

from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_typestore

from sbl.arena import ArenaEnv
from sbl.arena.config import ArenaConfig
from sbl.cli import main
from sbl.percepts import Scene
from sbl.runlog import LogEntry, write_log

STEPS: Final = 60  # a short walk keeps the folder fast; long enough to learn and refine rules

Kind = Literal["mcap", "sqlite3", "ros1"]
KINDS: Final[tuple[Kind, ...]] = ("mcap", "sqlite3", "ros1")

START_NS: Final = 1_700_000_000 * 10**9
PERIOD_NS: Final = 500_000_000
COMMAND_DELAY_NS: Final = 20_000_000
COMMANDS_PER_ACTION: Final = 3
COMMAND_EVERY_NS: Final = 100_000_000
LATENCY_NS: Final = 5_000_000
#: Velocities of the arena's actions as a robot would command them.
TWISTS: Final[dict[str, tuple[float, float]]] = {
    "forward": (0.2, 0.0),
    "backward": (-0.2, 0.0),
    "left": (0.0, 0.5),
    "right": (0.0, -0.5),
}
SCAN_BEAMS: Final = 31  # -15° to 15°, 1° apart; the middle one is the arena's range sensor


@dataclass(frozen=True)
class Step:
    """One step of a walk: what was seen, and the action then taken (``None`` last)."""

    scene: Scene
    image: NDArray[np.uint8]
    action: str | None


def walk(seed: int, steps: int, config: ArenaConfig | None = None) -> list[Step]:
    """A random walk of ``steps`` actions in the arena (``steps + 1`` scenes)."""
    env = ArenaEnv(config)
    rng = np.random.default_rng(seed)
    _, info = env.reset(seed=seed)
    recorded: list[Step] = []
    for _ in range(steps):
        action = int(rng.integers(len(env.action_names)))
        recorded.append(Step(info["scene"], env.camera_image(), env.action_names[action]))
        _, _, _, _, info = env.step(action)
    recorded.append(Step(info["scene"], env.camera_image(), None))
    return recorded


def write_walk_log(steps: Sequence[Step], path: Path) -> Path:
    """The walk's own log, as ``sbl run`` and ``sbl arena`` write them."""
    return write_log(path, [LogEntry(step.scene, step.action) for step in steps])


def frame_times(steps: int) -> list[int]:
    """When each frame of a walk of ``steps`` actions is taken, without jitter."""
    return [START_NS + i * PERIOD_NS for i in range(steps + 1)]


def command_start(step: int) -> int:
    """When the commands of step ``step``'s action begin."""
    return START_NS + step * PERIOD_NS + COMMAND_DELAY_NS


def palette_option(config: ArenaConfig | None = None) -> str:
    """``--palette`` naming the arena's colours as the arena does."""
    from sbl.arena.camera import Camera

    camera = Camera(config or ArenaConfig())
    return ",".join(
        f"{name}=#{int(r):02x}{int(g):02x}{int(b):02x}"
        for name, (r, g, b) in zip(camera.class_names[1:], camera.palette[1:], strict=True)
    )


def background_option() -> str:
    from sbl.arena.config import BACKGROUND_RGB

    return "#{:02x}{:02x}{:02x}".format(*BACKGROUND_RGB)


@dataclass
class _Message:
    received: int
    topic: str
    msgtype: str
    message: Any


def record(
    path: Path,
    kind: Kind,
    steps: Sequence[Step],
    *,
    times: Sequence[int | None] | None = None,
    image_type: Literal["raw", "png", "png16", "jpeg"] = "raw",
    encoding: str = "rgb8",
    range_type: Literal["scan", "range"] | None = "scan",
    commands: Literal["twist", "stamped"] = "twist",
    stamps: Sequence[int] | None = None,
    also_on: str | None = None,
    frames_per_step: int = 1,
) -> Path:
    """Write the walk as a bag at ``path`` (a folder for ROS 2, a ``.bag`` file for ROS 1).

    Args:
        path: where.
        kind: ROS 2 with MCAP or sqlite3 storage, or ROS 1.
        steps: the walk.
        times: each frame's time (ns), ``None`` for a frame dropped; default :func:`frame_times`.
        image_type: raw ``Image`` (in ``encoding``) or ``CompressedImage`` (``png16``: a
            16-bit grey PNG of the image's red channel, as a depth camera's).
        encoding: a raw image's encoding.
        range_type: the range as a ``LaserScan``, a ``Range``, or not recorded.
        commands: ``Twist`` or ``TwistStamped``.
        stamps: each frame's header stamp, where it is not its time (a clock gone wrong).
        also_on: a second image topic carrying the same frames.
        frames_per_step: frames a step, evenly spaced (a faster camera); the first is the
            step's, the others repeat it.
    """
    store = get_typestore(Stores.ROS1_NOETIC if kind == "ros1" else Stores.ROS2_HUMBLE)
    types = store.types
    times = list(times) if times is not None else list(frame_times(len(steps) - 1))
    messages: list[_Message] = []

    def header(stamp: int, frame: str) -> Any:
        time = types["builtin_interfaces/msg/Time"](sec=stamp // 10**9, nanosec=stamp % 10**9)
        if kind == "ros1":
            return types["std_msgs/msg/Header"](seq=0, stamp=time, frame_id=frame)
        return types["std_msgs/msg/Header"](stamp=time, frame_id=frame)

    image_msgtype = "sensor_msgs/msg/" + ("Image" if image_type == "raw" else "CompressedImage")
    for index, step in enumerate(steps):
        stamp = times[index]
        for extra in range(frames_per_step if stamp is not None else 0):
            assert stamp is not None
            at = stamp + extra * PERIOD_NS // frames_per_step
            stamped = at if stamps is None or extra else stamps[index]
            image = _image(types, header(stamped, "camera"), step.image, image_type, encoding)
            for topic in ("/camera/image_raw", *([also_on] if also_on else [])):
                messages.append(_Message(at + LATENCY_NS, topic, image_msgtype, image))
            value = float(step.scene["range"].get("value") or 0.0)
            if range_type is not None:
                scan = _range(types, header(at, "laser"), value, range_type)
                messages.append(_Message(at + LATENCY_NS, "/scan", *scan))
        if step.action is not None:
            start = command_start(index)
            linear, angular = TWISTS[step.action]
            for k in range(COMMANDS_PER_ACTION + 1):
                at = start + k * COMMAND_EVERY_NS
                moving = k < COMMANDS_PER_ACTION
                twist = _twist(types, linear if moving else 0.0, angular if moving else 0.0)
                if commands == "stamped":
                    twist = types["geometry_msgs/msg/TwistStamped"](
                        header=header(at, "base"), twist=twist
                    )
                messages.append(
                    _Message(
                        at,
                        "/cmd_vel",
                        "geometry_msgs/msg/" + ("Twist" if commands == "twist" else "TwistStamped"),
                        twist,
                    )
                )
    messages.sort(key=lambda m: m.received)
    return write_bag(path, kind, store, messages)


def write_bag(path: Path, kind: Kind, store: Any, messages: Sequence[Any]) -> Path:
    """Write ``_Message``-like records (``received``, ``topic``, ``msgtype``, ``message``)."""
    writer: Any
    if kind == "ros1":
        writer = Writer1(path)
    else:
        storage = StoragePlugin.MCAP if kind == "mcap" else StoragePlugin.SQLITE3
        writer = Writer2(path, version=9, storage_plugin=storage)
    serialize = store.serialize_ros1 if kind == "ros1" else store.serialize_cdr
    with writer:
        connections: dict[str, Any] = {}
        for item in messages:
            if item.topic not in connections:
                connections[item.topic] = writer.add_connection(
                    item.topic, item.msgtype, typestore=store
                )
            writer.write(
                connections[item.topic], item.received, serialize(item.message, item.msgtype)
            )
    return path


def _twist(types: Any, linear: float, angular: float) -> Any:
    vector = types["geometry_msgs/msg/Vector3"]
    return types["geometry_msgs/msg/Twist"](
        linear=vector(x=linear, y=0.0, z=0.0), angular=vector(x=0.0, y=0.0, z=angular)
    )


def _image(types: Any, head: Any, rgb: NDArray[np.uint8], image_type: str, encoding: str) -> Any:
    if image_type != "raw":
        from PIL import Image

        buffer = io.BytesIO()
        picture = rgb if image_type != "png16" else rgb[:, :, 0].astype(np.uint16) * 257
        Image.fromarray(picture).save(
            buffer, format="JPEG" if image_type == "jpeg" else "PNG", quality=95
        )
        data = np.frombuffer(buffer.getvalue(), dtype=np.uint8)
        shown = "png" if image_type == "png16" else image_type
        return types["sensor_msgs/msg/CompressedImage"](header=head, format=shown, data=data)
    pixels = {
        "rgb8": rgb,
        "bgr8": rgb[:, :, ::-1],
        "rgba8": np.dstack([rgb, np.full(rgb.shape[:2], 255, np.uint8)]),
        "bgra8": np.dstack([rgb[:, :, ::-1], np.full(rgb.shape[:2], 255, np.uint8)]),
        "mono8": rgb[:, :, :1],
    }.get(encoding, rgb)  # any other encoding: the RGB bytes under its name
    height, width, channels = pixels.shape
    return types["sensor_msgs/msg/Image"](
        header=head,
        height=height,
        width=width,
        encoding=encoding,
        is_bigendian=0,
        step=width * channels,
        data=np.ascontiguousarray(pixels).reshape(-1),
    )


def _range(types: Any, head: Any, value: float, range_type: str) -> tuple[str, Any]:
    if range_type == "range":
        message = types["sensor_msgs/msg/Range"](
            header=head,
            radiation_type=1,
            field_of_view=0.05,
            min_range=0.0,
            max_range=1.0,
            range=value,
        )
        return "sensor_msgs/msg/Range", message
    half = SCAN_BEAMS // 2
    # The sensor's reading straight ahead; the beams beside it see the wall further away.
    ranges = np.array(
        [
            value / math.cos(math.radians(i - half)) + 0.01 * abs(i - half)
            for i in range(SCAN_BEAMS)
        ],
        dtype=np.float32,
    )
    ranges[half] = value
    message = types["sensor_msgs/msg/LaserScan"](
        header=head,
        angle_min=math.radians(-half),
        angle_max=math.radians(half),
        angle_increment=math.radians(1),
        time_increment=0.0,
        scan_time=0.1,
        range_min=0.0,
        range_max=1.0,
        ranges=ranges,
        intensities=np.zeros(0, dtype=np.float32),
    )
    return "sensor_msgs/msg/LaserScan", message


@functools.cache
def shared_walk() -> tuple[Step, ...]:
    """The walk most tests record (made once: a walk is deterministic)."""
    return tuple(walk(seed=3, steps=STEPS))


#: The colour options of ``sbl learn BAG`` that read these recordings as the arena drew them.
COLOURS: Final = ["--palette", palette_option(), "--background", background_option()]


@pytest.fixture(name="walk")
def walk_fixture() -> list[Step]:
    """The shared walk's steps, a fresh list for each test (a test module imports the fixture)."""
    return list(shared_walk())


@pytest.fixture(name="walk_log")
def walk_log_fixture(tmp_path: Path) -> Path:
    """The shared walk written as the project's JSON lines (a test module imports the fixture)."""
    return write_walk_log(shared_walk(), tmp_path / "log.jsonl")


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
