"""A bag as the project's log: frames become scenes, commands become actions, aligned in time.

:class:`BagConversion` reads a bag in two passes. The first reads the command topic and the range
topic (small messages): the commands become runs (:func:`~sbl.bags.align.command_runs`), the
readings a time series. The second streams the camera: each frame is checked (encoding, depth, size:
that of the first frame) and handed to the :class:`~sbl.bags.align.Aligner`, which gives back log
lines as they complete; only a frame that is some action's scene is decoded and perceived, with the
project's own perception (:class:`~sbl.arena.perception.Perceiver`; ``range`` is the latest reading
at or before the frame). A camera faster than the commands change costs little more than reading its
frames. At most three frames are held at a time, so memory does not grow with the bag.

The colour classes are the user's (``--palette``), or found in the bag's first frames
(:data:`PALETTE_FRAMES` of them) as ``sbl run --env`` finds them in an environment's images
(:func:`~sbl.adapters.palette_from_counts`). A ``background`` colour (the sky, a ceiling) is a
class with no percept: pixels nearest to it belong to no blob.
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

import numpy as np

from sbl.adapters import RGB, count_colours, palette_from_counts
from sbl.arena.observation import RANGE_PERCEPT
from sbl.arena.perception import Perceiver
from sbl.bags.align import Aligner, AlignmentCounts, command_runs
from sbl.bags.decode import (
    CommandThresholds,
    check_image,
    command_velocities,
    decode_image,
    message_time,
    range_reading,
)
from sbl.bags.errors import BagError
from sbl.bags.topics import COMMAND, IMAGE, RANGE, choose_topic, open_bag, read_errors, reason
from sbl.percepts import Percept, Scene, Sensor
from sbl.runlog import LogEntry

__all__ = ["PALETTE_FRAMES", "BagConversion", "BagReport", "BagSettings"]

#: Frames looked at to find the colour classes when no palette is given.
PALETTE_FRAMES: Final = 300
# A found colour this close (RGB distance) to the background is the background.
_BACKGROUND_DISTANCE: Final = 40.0


@dataclass(frozen=True, slots=True)
class BagSettings:
    """How a bag is read; every field is an option of ``sbl learn BAG``.

    Attributes:
        image_topic: the camera topic; ``None``: the bag's only image topic.
        cmd_topic: the velocity command topic; ``None``: the bag's only one.
        range_topic: the range topic; ``None``: the bag's only one, if it has one.
        range_sector_deg: a laser scan's frontal sector, degrees, whose nearest return is read.
        palette: colour classes, percept name → RGB; ``None``: found in the bag's images.
        background: a colour class that makes no percept; ``None``: none.
        min_pixels: a colour region smaller than this is a speck, not a percept.
        thresholds: how commands become actions.
        settle: seconds after a command ends by which its scene after is taken; ``None``: the
            last frame before the next action begins.
    """

    image_topic: str | None = None
    cmd_topic: str | None = None
    range_topic: str | None = None
    range_sector_deg: float = 10.0
    palette: Mapping[str, RGB] | None = None
    background: RGB | None = None
    min_pixels: int = 4
    thresholds: CommandThresholds = field(default_factory=CommandThresholds)
    settle: float | None = None


@dataclass(frozen=True, slots=True)
class BagReport:
    """What a conversion read, kept and dropped (``sbl learn BAG`` prints it).

    Attributes:
        bag: the bag.
        image_topic: the camera topic read.
        cmd_topic: the command topic read.
        range_topic: the range topic read, if any.
        palette: the colour classes used, percept name → RGB.
        commands: command messages read.
        alignment: frames and actions kept and dropped.
        frames_without_range: frames before the first range reading (dropped).
    """

    bag: str
    image_topic: str
    cmd_topic: str
    range_topic: str | None
    palette: dict[str, RGB]
    commands: int
    alignment: AlignmentCounts
    frames_without_range: int

    def to_json(self) -> dict[str, Any]:
        """The report as JSON (``"bag"`` of ``sbl learn BAG --json``)."""
        counts = self.alignment
        return {
            "path": self.bag,
            "topics": {"image": self.image_topic, "cmd": self.cmd_topic, "range": self.range_topic},
            "palette": {
                name: "#{:02x}{:02x}{:02x}".format(*rgb) for name, rgb in self.palette.items()
            },
            "frames": counts.frames + self.frames_without_range,
            "commands": self.commands,
            "actions": counts.actions,
            "dropped": {
                "frames_with_no_command": counts.frames_dropped,
                "frames_with_no_range": self.frames_without_range,
                "commands_with_no_frame": counts.actions_dropped,
            },
        }

    def line(self) -> str:
        """One line for people."""
        counts = self.alignment
        frames = counts.frames + self.frames_without_range
        dropped = (
            f"dropped {counts.frames_dropped} frames with no command, "
            f"{counts.actions_dropped} commands with no frame"
        )
        if self.range_topic is not None:
            dropped += f", {self.frames_without_range} frames with no range reading"
        return (
            f"{self.bag}: {frames} frames on {self.image_topic}, {self.commands} commands on "
            f"{self.cmd_topic} -> {counts.actions} actions; {dropped}"
        )


class BagConversion:
    """The log lines of one bag, read as the settings say; :attr:`report` once they are read.

    Args:
        path: a ROS 1 ``.bag``, a ROS 2 bag folder, or a ROS 2 ``.mcap``/``.db3`` file.
        settings: how to read it.
    """

    def __init__(self, path: Path, settings: BagSettings) -> None:
        self.path = path
        self.settings = settings
        self.report: BagReport | None = None

    def entries(self) -> Iterator[LogEntry]:
        """The converted run, line by line, as :mod:`sbl.runlog` lines.

        Raises:
            BagError: the bag cannot be read or has nothing to learn from (see
                :mod:`sbl.bags`).
        """
        settings, name = self.settings, str(self.path)
        with open_bag(self.path) as reader:
            topics = {topic: info.msgtype for topic, info in reader.topics.items()}
            if not topics or reader.message_count == 0:
                raise BagError(f"{name}: the bag is empty (no messages)")
            image_topic = choose_topic(name, topics, IMAGE, settings.image_topic)
            cmd_topic = choose_topic(name, topics, COMMAND, settings.cmd_topic)
            range_topic = choose_topic(name, topics, RANGE, settings.range_topic)
            assert image_topic is not None and cmd_topic is not None
            commands, range_times, range_values = self._read_small(reader, cmd_topic, range_topic)
            palette = dict(settings.palette or {}) or self._find_palette(reader, image_topic)
            perceiver = _perceiver(name, palette, settings.background, settings.min_pixels)
            aligner: Aligner[_Frame] = Aligner(command_runs(commands), settings.settle)
            without_range = 0
            for time, frame in self._frames(reader, image_topic, perceiver):
                if range_topic is not None:
                    at = int(np.searchsorted(range_times, time, side="right")) - 1
                    if at < 0:
                        without_range += 1
                        continue
                    frame.range = float(range_values[at])
                for done, action in aligner.frame(time, frame):
                    yield LogEntry(done.scene(), action)
            if aligner.counts.frames + without_range == 0:
                raise BagError(f"{name}: {image_topic}: no frames")
            lines = aligner.finish()
            if aligner.counts.actions == 0:
                raise BagError(
                    f"{name}: {cmd_topic}: no action could be aligned with a frame of "
                    f"{image_topic} ({aligner.counts.actions_dropped} commands with no frame)"
                )
            yield from (LogEntry(done.scene(), action) for done, action in lines)
            self.report = BagReport(
                name,
                image_topic,
                cmd_topic,
                range_topic,
                palette,
                len(commands),
                aligner.counts,
                without_range,
            )

    def _read_small(
        self, reader: Any, cmd_topic: str, range_topic: str | None
    ) -> tuple[list[tuple[int, str | None]], np.ndarray, np.ndarray]:
        # Pass 1: every command as (time, action), every range reading as (time, metres).
        settings, name = self.settings, str(self.path)
        wanted = {cmd_topic} | ({range_topic} if range_topic else set())
        commands: list[tuple[int, str | None]] = []
        times: list[int] = []
        values: list[float] = []
        last: dict[str, int] = {}
        for topic, msgtype, time, message, where in _messages(reader, name, wanted, last):
            if topic == cmd_topic:
                linear, angular = command_velocities(message, msgtype, where)
                commands.append((time, settings.thresholds.action(linear, angular)))
            else:
                value = range_reading(message, msgtype, settings.range_sector_deg, where)
                if value is not None:
                    times.append(time)
                    values.append(value)
        if not commands:
            raise BagError(f"{name}: {cmd_topic}: no commands")
        if range_topic is not None and not times:
            raise BagError(f"{name}: {range_topic}: no range readings")
        return commands, np.array(times, dtype=np.int64), np.array(values, dtype=np.float64)

    def _frames(
        self, reader: Any, image_topic: str, perceiver: Perceiver
    ) -> Iterator[tuple[int, _Frame]]:
        # Pass 2: the camera's frames, checked, to be decoded and perceived if they are used.
        name = str(self.path)
        first: tuple[int, int] | None = None
        for _, msgtype, time, message, where in _messages(reader, name, {image_topic}, {}):
            size = check_image(message, msgtype, where)
            if first is None:
                first = size
            elif size != first:
                # Blob sizes and places in pixels mean something else at another resolution.
                raise BagError(
                    f"{where}: a frame of {size[0]}×{size[1]} pixels after frames of "
                    f"{first[0]}×{first[1]}: a camera that changes resolution mid-bag is not "
                    "one camera to learn from; split the bag where it changes"
                )
            yield time, _Frame(message, msgtype, where, perceiver)

    def _find_palette(self, reader: Any, image_topic: str) -> dict[str, RGB]:
        counts: dict[int, int] = {}
        frames = _messages(reader, str(self.path), {image_topic}, {})
        for seen, (_, msgtype, _, message, where) in enumerate(frames):
            if seen == PALETTE_FRAMES:
                break
            count_colours(decode_image(message, msgtype, where), counts)
        found = palette_from_counts(counts)
        background = self.settings.background
        if background is not None:
            found = {
                colour_name: rgb
                for colour_name, rgb in found.items()
                if math.dist(rgb, background) >= _BACKGROUND_DISTANCE
            }
        if not found:
            raise BagError(f"{self.path}: {image_topic}: no colour classes found in the images")
        return found


class _Frame:
    """A frame the alignment may use: decoded and perceived only if it is (most are not)."""

    __slots__ = ("_message", "_msgtype", "_perceiver", "_scene", "_where", "range")

    def __init__(self, message: Any, msgtype: str, where: str, perceiver: Perceiver) -> None:
        self._message, self._msgtype, self._where = message, msgtype, where
        self._perceiver = perceiver
        self._scene: Scene | None = None
        #: The range reading at the frame, if the bag has a range topic.
        self.range: float | None = None

    def scene(self) -> Scene:
        """The frame's scene: its blobs, and the range reading."""
        if self._scene is None:
            image = decode_image(self._message, self._msgtype, self._where)
            percepts: dict[str, Percept] = dict(self._perceiver.perceive(image))
            if self.range is not None:
                percepts[RANGE_PERCEPT] = Sensor(self.range)
            self._scene = Scene(percepts)
            self._message = None  # the image is no longer needed
        return self._scene


def _perceiver(
    bag: str, palette: Mapping[str, RGB], background: RGB | None, min_pixels: int
) -> Perceiver:
    names = tuple(palette)
    colours = [palette[colour_name] for colour_name in names]
    if background is not None:
        names, colours = ("", *names), [background, *colours]
    if len(colours) > 256:
        raise BagError(f"{bag}: at most 256 colour classes, got {len(colours)}")
    return Perceiver(np.array(colours, dtype=np.uint8), names, min_pixels)


def _messages(
    reader: Any, bag: str, topics: set[str], last: dict[str, int]
) -> Iterator[tuple[str, str, int, Any, str]]:
    """``(topic, msgtype, time, message, where)`` of the topics' messages, in the bag's order.

    Raises:
        BagError: a message cannot be read or decoded (a truncated bag), or a topic's times go
            backwards.
    """
    errors = read_errors()
    connections = [c for c in reader.connections if c.topic in topics]
    numbers = dict.fromkeys(topics, 0)
    stream = reader.messages(connections=connections)
    while True:
        topic = "/".join(sorted(topics))
        try:
            connection, received, raw = next(stream)
            topic = connection.topic
            message = reader.deserialize(raw, connection.msgtype)
        except StopIteration:
            return
        except errors as exc:
            raise BagError(f"{bag}: {topic}: cannot read a message ({reason(exc)})") from None
        numbers[topic] += 1
        where = f"{bag}: {topic}: message {numbers[topic]}"
        time = message_time(message, received)
        previous = last.get(topic)
        if previous is not None and time < previous:
            raise BagError(
                f"{where}: timestamps go backwards "
                f"({time / 1e9:.9f} s after {previous / 1e9:.9f} s)"
            )
        last[topic] = time
        yield topic, connection.msgtype, time, message, where
