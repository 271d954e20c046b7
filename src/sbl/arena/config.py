"""The arena's configuration: one frozen :class:`ArenaConfig`, from Python, TOML or JSON.

Every value the world uses is a named field here. A file has one
table a sub-config (``[arena]``, ``[camera]``, ``[robot]``, ``[noise]``, ``[range_sensor]``,
``[start]``, ``[platform]``) plus a top-level ``actions`` list; keys left out keep their defaults.
Every mistake is one :class:`~sbl.errors.ConfigError` line naming the file and the key.

A config is held to stated limits (``MIN_ARENA_SIZE`` … ``MAX_CAMERA_PIXELS`` below), so that every
world that validates can be run: no arena too small for a second trial's start, no camera too
large to render, no search grid of the oracle beyond memory. Files are read by
:mod:`sbl.arena.config_files`.

>>> config = ArenaConfig.from_mapping({"camera": {"width": 32, "height": 24}})
>>> config.camera.width, config.arena.size, config.actions
(32, 2.0, ('forward', 'backward', 'left', 'right'))
>>> ArenaConfig.from_mapping({"camera": {"width": "abc"}}, source="arena.toml")
Traceback (most recent call last):
...
sbl.errors.ConfigError: arena.toml: camera.width: expected an integer, got 'abc'
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Final

from sbl.arena.config_files import config_from_file, config_from_mapping
from sbl.arena.values import describe, parse_value
from sbl.errors import ConfigError

__all__ = [
    "ACTION_NAMES",
    "BACKGROUND_RGB",
    "DEFAULT_ACTIONS",
    "MAX_ANGLE_DEG",
    "MAX_ARENA_SIZE",
    "MAX_CAMERA_PIXELS",
    "MAX_CAMERA_SIDE",
    "MAX_LENGTH",
    "MAX_SLIP",
    "MIN_ARENA_RADII",
    "MIN_ARENA_SIZE",
    "NAMED_COLOURS",
    "ArenaConfig",
    "ArenaGeometry",
    "CameraConfig",
    "NoiseConfig",
    "PlatformConfig",
    "RangeSensorConfig",
    "RobotConfig",
    "StartConfig",
    "percept_name",
]

#: Colours a wall or the floor may have; the percept of a colour is its capitalised name.
NAMED_COLOURS: Final[Mapping[str, tuple[int, int, int]]] = {
    "red": (220, 40, 40),
    "green": (40, 180, 70),
    "blue": (40, 70, 220),
    "yellow": (235, 215, 40),
    "white": (245, 245, 245),
    "orange": (245, 140, 30),
    "purple": (140, 60, 190),
    "cyan": (40, 200, 210),
    "magenta": (220, 50, 180),
    "grey": (150, 150, 150),
}
#: The ceiling and everything above the walls: dark, and no colour class of its own.
BACKGROUND_RGB: Final[tuple[int, int, int]] = (30, 30, 38)

#: Every action the robot knows; ``actions`` in the config picks a subset, in order.
ACTION_NAMES: Final[tuple[str, ...]] = (
    "forward",
    "backward",
    "left",
    "right",
    "left-big",
    "right-big",
    "forward-big",
    "stay",
)
DEFAULT_ACTIONS: Final[tuple[str, ...]] = ("forward", "backward", "left", "right")

# -- the limits a config is held to (every world that validates can be run) ----------------------

MIN_ARENA_SIZE: Final = 0.1
"""Smallest side of the arena, metres."""
MAX_ARENA_SIZE: Final = 10.0
"""Largest side of the arena, metres: the oracle's search grid over it stays under 100 MB."""
MIN_ARENA_RADII: Final = 4.0
"""The arena's side is at least this many robot radii: later trials start two radii off a wall."""
MAX_LENGTH: Final = MAX_ARENA_SIZE
"""Largest of every other length (wall height, step, range, range noise, platform radius)."""
MAX_ANGLE_DEG: Final = 360.0
"""Largest turn and largest magnitude of a start heading, degrees."""
MAX_SLIP: Final = 1.0
"""Largest slip: a standard deviation of the whole move."""
MAX_CAMERA_SIDE: Final = 4096
"""Widest and tallest camera image, pixels."""
MAX_CAMERA_PIXELS: Final = 1 << 20
"""Most pixels of a camera image (1,048,576, such as 1280×720 or 1024×1024); every step
renders and perceives one, through arrays of a few dozen bytes a pixel."""


def percept_name(colour: str) -> str:
    """The percept name of a colour class: ``"red"`` -> ``"Red"``."""
    return colour.capitalize()


@dataclass(frozen=True, slots=True)
class ArenaGeometry:
    """The square room."""

    size: float = 2.0
    """Side of the square arena, metres; the floor spans ``[0, size]`` in x and y."""
    walls: tuple[str, ...] = ("red", "green", "blue", "yellow")
    """Wall colours in the order north (y = size), east (x = size), south (y = 0), west (x = 0)."""
    floor: str = "white"
    """Floor colour."""
    wall_height: float = 0.3
    """Height of the walls, metres (how tall a wall band looks from a distance)."""


@dataclass(frozen=True, slots=True)
class CameraConfig:
    """The onboard camera and the perception step that turns its image into blobs."""

    width: int = 64
    """Image width, pixels."""
    height: int = 48
    """Image height, pixels."""
    fov_deg: float = 60.0
    """Horizontal field of view, degrees."""
    mount_height: float = 0.1
    """Height of the lens above the floor, metres; must be below the wall height."""
    min_blob_pixels: int = 4
    """Connected regions smaller than this many pixels are specks, not percepts."""


@dataclass(frozen=True, slots=True)
class RobotConfig:
    """The robot's body and its actions' nominal sizes."""

    radius: float = 0.1
    """Body radius, metres: the centre stays this far from every wall."""
    step: float = 0.2
    """Distance of ``forward`` and ``backward``, metres (``forward-big`` goes twice as far)."""
    turn_deg: float = 30.0
    """Angle of ``left`` and ``right``, degrees (the ``-big`` turns are twice this)."""


@dataclass(frozen=True, slots=True)
class NoiseConfig:
    """Noise levels; all of it is drawn from the environment's own generator."""

    slip: float = 0.05
    """Relative standard deviation of every move's distance and every turn's angle."""
    range: float = 0.01
    """Standard deviation of the range sensor's reading, metres."""
    misclassify: float = 0.0
    """Fraction of camera pixels perceived as a wrong colour class."""


@dataclass(frozen=True, slots=True)
class RangeSensorConfig:
    """The short-range distance sensor looking straight ahead from the front of the body."""

    max_range: float = 1.0
    """Readings are clipped at this distance, metres."""


@dataclass(frozen=True, slots=True)
class StartConfig:
    """The pose each episode starts from, unless ``reset(options={"start": ...})`` moves it."""

    x: float = 0.5
    """Start position east of the west wall, metres."""
    y: float = 0.5
    """Start position north of the south wall, metres."""
    heading_deg: float = 45.0
    """Heading in degrees, counter-clockwise from the +x axis (east)."""


@dataclass(frozen=True, slots=True)
class PlatformConfig:
    """The hidden platform: a disk sensed only when the robot's centre is on it."""

    x: float = 1.5
    """Centre east of the west wall, metres."""
    y: float = 1.5
    """Centre north of the south wall, metres."""
    radius: float = 0.15
    """Radius, metres: the signal is on while the robot's centre is within it."""


#: The tables of a config file and the class of each (shared with :mod:`sbl.arena.config_files`).
SECTIONS: Final[dict[str, type]] = {
    "arena": ArenaGeometry,
    "camera": CameraConfig,
    "robot": RobotConfig,
    "noise": NoiseConfig,
    "range_sensor": RangeSensorConfig,
    "start": StartConfig,
    "platform": PlatformConfig,
}


@dataclass(frozen=True, slots=True)
class ArenaConfig:
    """Everything about the simulated world; validated on construction.

    ``platform=None`` means no platform: reward 0 and no episode ever terminates.
    """

    arena: ArenaGeometry = field(default_factory=ArenaGeometry)
    camera: CameraConfig = field(default_factory=CameraConfig)
    robot: RobotConfig = field(default_factory=RobotConfig)
    noise: NoiseConfig = field(default_factory=NoiseConfig)
    range_sensor: RangeSensorConfig = field(default_factory=RangeSensorConfig)
    start: StartConfig = field(default_factory=StartConfig)
    platform: PlatformConfig | None = field(default_factory=PlatformConfig)
    actions: tuple[str, ...] = DEFAULT_ACTIONS

    def __post_init__(self) -> None:
        _validate(self)

    @property
    def colour_names(self) -> tuple[str, ...]:
        """The percept names of the colour classes: the four walls, then the floor."""
        return (*(percept_name(c) for c in self.arena.walls), percept_name(self.arena.floor))

    @property
    def platform_radius(self) -> float:
        """The platform's radius; the default platform's where there is none (for relocations)."""
        return (self.platform or PlatformConfig()).radius

    @classmethod
    def from_mapping(cls, raw: Mapping[str, Any], *, source: str = "config") -> ArenaConfig:
        """Build a config from parsed TOML/JSON; errors read ``source: section.key: problem``.

        Raises:
            ConfigError: a key is unknown, a value of the wrong type or out of range, or the
                mapping nests deeper than :data:`sbl.io.MAX_DEPTH`.
        """
        return config_from_mapping(raw, source, build=cls, sections=SECTIONS)

    @classmethod
    def from_file(cls, path: str | Path) -> ArenaConfig:
        """Read a ``.toml`` or ``.json`` file.

        Raises:
            ConfigError: naming the file (and the key, where there is one): it cannot be read,
                is not UTF-8, is not valid TOML or JSON, nests deeper than
                :data:`sbl.io.MAX_DEPTH`, holds an integer of more than
                :data:`sbl.io.MAX_INT_DIGITS` digits or a number beyond
                :data:`sbl.io.MAX_MAGNITUDE`, or is not a valid config.
        """
        return config_from_file(path, build=cls, sections=SECTIONS)


def _positive(value: float, key: str, high: float = MAX_LENGTH) -> None:
    if not value > 0:
        raise ConfigError(f"{key}: must be positive, got {value}")
    if not value <= high:
        raise ConfigError(f"{key}: must be at most {high:g}, got {value:g}")


def _non_negative(value: float, key: str, high: float = MAX_LENGTH) -> None:
    if not value >= 0:
        raise ConfigError(f"{key}: must not be negative, got {value}")
    if not value <= high:
        raise ConfigError(f"{key}: must be at most {high:g}, got {value:g}")


def _check_camera(camera: CameraConfig, wall_height: float) -> None:
    for key, side in (("camera.width", camera.width), ("camera.height", camera.height)):
        if not 2 <= side <= MAX_CAMERA_SIDE:
            raise ConfigError(f"{key}: must be 2 to {MAX_CAMERA_SIDE} pixels, got {describe(side)}")
    pixels = camera.width * camera.height
    if pixels > MAX_CAMERA_PIXELS:
        raise ConfigError(
            f"camera.width: a {camera.width}×{camera.height} image has {pixels:,} pixels "
            f"(at most {MAX_CAMERA_PIXELS:,})"
        )
    if not 0 < camera.fov_deg < 180:
        raise ConfigError(f"camera.fov_deg: must be between 0 and 180, got {camera.fov_deg}")
    if not 0 < camera.mount_height < wall_height:
        raise ConfigError(
            f"camera.mount_height: must be above 0 and below arena.wall_height, "
            f"got {camera.mount_height}"
        )
    if not 1 <= camera.min_blob_pixels <= pixels:
        raise ConfigError(
            f"camera.min_blob_pixels: must be 1 to the image's {pixels} pixels, "
            f"got {describe(camera.min_blob_pixels)}"
        )


def _check_types(config: ArenaConfig) -> None:
    # from_mapping checks types as it reads; this catches the same mistakes made from Python.
    for name, cls in SECTIONS.items():
        section = getattr(config, name)
        if section is None and name == "platform":
            continue
        if not isinstance(section, cls):
            raise ConfigError(f"{name}: expected a {cls.__name__}, got {describe(section)}")
        for item in dataclasses.fields(cls):
            parse_value(getattr(section, item.name), str(item.type), f"{name}.{item.name}")
    if not isinstance(config.actions, tuple):
        raise ConfigError(f"actions: expected a tuple of names, got {describe(config.actions)}")
    parse_value(config.actions, "tuple[str, ...]", "actions")


def _validate(config: ArenaConfig) -> None:
    _check_types(config)
    arena, robot = config.arena, config.robot
    if not MIN_ARENA_SIZE <= arena.size <= MAX_ARENA_SIZE:
        raise ConfigError(
            f"arena.size: must be {MIN_ARENA_SIZE:g} to {MAX_ARENA_SIZE:g} metres, "
            f"got {arena.size:g}"
        )
    _positive(arena.wall_height, "arena.wall_height")
    if len(arena.walls) != 4:
        raise ConfigError(f"arena.walls: expected 4 colours (N, E, S, W), got {len(arena.walls)}")
    for key, colour in [*(("arena.walls", c) for c in arena.walls), ("arena.floor", arena.floor)]:
        if colour not in NAMED_COLOURS:
            raise ConfigError(
                f"{key}: unknown colour {colour!r} (known: {', '.join(sorted(NAMED_COLOURS))})"
            )
    for index, colour in enumerate(arena.walls):
        if colour in arena.walls[:index]:
            raise ConfigError(f"arena.walls: two walls have the colour {colour!r}")
    if arena.floor in arena.walls:
        raise ConfigError(f"arena.floor: the floor has the colour of a wall ({arena.floor!r})")
    _check_camera(config.camera, arena.wall_height)
    _positive(robot.radius, "robot.radius")
    if not robot.radius * MIN_ARENA_RADII <= arena.size:
        raise ConfigError(
            f"robot.radius: must be at most arena.size / {MIN_ARENA_RADII:g} "
            f"({arena.size / MIN_ARENA_RADII:g}), got {robot.radius:g}"
        )
    _positive(robot.step, "robot.step")
    _positive(robot.turn_deg, "robot.turn_deg", MAX_ANGLE_DEG)
    _non_negative(config.noise.slip, "noise.slip", MAX_SLIP)
    _non_negative(config.noise.range, "noise.range")
    if not 0 <= config.noise.misclassify <= 1:
        raise ConfigError(
            f"noise.misclassify: must be a fraction in [0, 1], got {config.noise.misclassify}"
        )
    _positive(config.range_sensor.max_range, "range_sensor.max_range")
    low, high = robot.radius, arena.size - robot.radius
    start = config.start
    if not abs(start.heading_deg) <= MAX_ANGLE_DEG:
        raise ConfigError(
            f"start.heading_deg: must be in [-{MAX_ANGLE_DEG:g}, {MAX_ANGLE_DEG:g}], "
            f"got {start.heading_deg:g}"
        )
    for key, value in (("start.x", start.x), ("start.y", start.y)):
        if not low <= value <= high:
            raise ConfigError(
                f"{key}: the robot does not fit there (must be in [{low:g}, {high:g}]), got {value}"
            )
    platform = config.platform
    if platform is not None:
        _positive(platform.radius, "platform.radius")
        for key, value in (("platform.x", platform.x), ("platform.y", platform.y)):
            if not 0 <= value <= arena.size:
                raise ConfigError(
                    f"{key}: the platform is outside the arena (must be in [0, {arena.size:g}]), "
                    f"got {value}"
                )
    if not config.actions:
        raise ConfigError("actions: expected at least one action")
    for action in config.actions:
        if action not in ACTION_NAMES:
            raise ConfigError(
                f"actions: unknown action {action!r} (known: {', '.join(ACTION_NAMES)})"
            )
    for index, action in enumerate(config.actions):
        if action in config.actions[:index]:
            raise ConfigError(f"actions: {action!r} is listed twice")
