"""The world: the arena without faults as a Gymnasium env (:class:`World`); checks of input.

The world is the room, the camera, perception, the range sensor and the platform; the robot's
poses and motions are :mod:`sbl.arena.motion`'s.

:class:`~sbl.arena.env.ArenaEnv` wraps a :class:`World` in the fault wrappers of
:mod:`sbl.wrappers`; use that. What a caller passes is checked here, each mistake one
:class:`~sbl.errors.ConfigError` naming the argument: an action (:func:`action_index`: an ``int``
or numpy integer in range; ``bool``, floats and strings are refused, not truncated), the
``reset`` options ``start`` and ``platform`` and the pose of ``scene_at``.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from numbers import Real
from typing import Any, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from sbl.arena.camera import Camera
from sbl.arena.config import ArenaConfig
from sbl.arena.motion import (
    Motion,
    Pose,
    action_motion,
    apply_motion,
    distance_ahead,
    on_platform,
)
from sbl.arena.observation import (
    RANGE_PERCEPT,
    Observation,
    scene_to_observation,
    world_space,
)
from sbl.arena.perception import Perceiver, misclassify
from sbl.arena.topdown import topdown_image
from sbl.errors import ConfigError
from sbl.percepts import Percept, Scene, Sensor
from sbl.wrappers import ImageTransform

__all__ = ["MAX_TRACE_POSES", "Trace", "World", "action_index"]

MAX_TRACE_POSES = 100_000
"""The episode's trace (for the top-down view) keeps at most this many of its latest poses, so a
long episode takes bounded memory."""


class Trace:
    """The latest :data:`MAX_TRACE_POSES` positions of an episode, 16 bytes each.

    A ring of ``float64`` pairs that grows by doubling up to its capacity, then overwrites its
    oldest: 1.6 MB for a full one, where a deque of tuples took about 110 bytes a pose.

    >>> trace = Trace(0.0, 0.0, capacity=3)
    >>> for k in range(1, 5):
    ...     trace.append(float(k), 0.5)
    >>> trace.points()
    [(2.0, 0.5), (3.0, 0.5), (4.0, 0.5)]
    """

    __slots__ = ("_capacity", "_count", "_points")

    def __init__(self, x: float, y: float, *, capacity: int = MAX_TRACE_POSES) -> None:
        self._capacity = capacity
        self._points = np.empty((min(64, capacity), 2), dtype=np.float64)
        self._count = 0
        self.append(x, y)

    def append(self, x: float, y: float) -> None:
        """Add a position (the oldest goes once the trace is full)."""
        if self._count == len(self._points) and self._count < self._capacity:
            grown = np.empty((min(2 * self._count, self._capacity), 2), dtype=np.float64)
            grown[: self._count] = self._points
            self._points = grown
        row = self._points[self._count % self._capacity]
        row[0], row[1] = x, y
        self._count += 1

    def __len__(self) -> int:
        return min(self._count, self._capacity)

    def points(self) -> list[tuple[float, float]]:
        """The positions kept, the oldest first."""
        if self._count <= self._capacity:
            kept = self._points[: self._count]
        else:
            start = self._count % self._capacity
            kept = np.concatenate((self._points[start:], self._points[:start]))
        return [(x, y) for x, y in kept.tolist()]


def _short(value: object) -> str:
    try:
        text = repr(value)
    except (ValueError, RecursionError):
        return f"a {type(value).__name__}"
    return text if len(text) <= 60 else text[:57] + "..."


def action_index(action: object, n: int) -> int:
    """``action`` as an index into ``n`` actions, ``0`` to ``n - 1``.

    An ``int`` or a numpy integer, or a 0-d integer array (what a policy's ``predict`` returns).

    Raises:
        ConfigError: ``action`` is of another type (``bool``, a float, a string: never
            truncated) or out of range.
    """
    if type(action) is int:
        index = action
    elif isinstance(action, np.integer) or (
        isinstance(action, np.ndarray)
        and action.shape == ()
        and np.issubdtype(action.dtype, np.integer)
    ):
        index = int(action)
    else:
        raise ConfigError(
            f"action: expected an integer 0 to {n - 1}, got {_short(action)} "
            f"(a {type(action).__name__}; an action is an index, never rounded)"
        )
    if not 0 <= index < n:
        raise ConfigError(f"action: {index} is not in 0 to {n - 1}")
    return index


def _number(raw: object, where: str) -> float:
    # A real, finite number: not a bool, not a string of digits.
    if isinstance(raw, bool | np.bool_) or not isinstance(raw, Real | np.integer | np.floating):
        raise ConfigError(f"{where}: expected a number, got {_short(raw)}")
    value = float(raw)
    if not math.isfinite(value):
        raise ConfigError(f"{where}: expected a finite number, got {value}")
    return value


def _numbers(raw: object, where: str, lengths: tuple[int, ...], form: str) -> list[float]:
    if isinstance(raw, str | bytes) or not isinstance(raw, Sequence | np.ndarray):
        raise ConfigError(f"{where}: expected {form}, got {_short(raw)}")
    items = list(raw)
    if len(items) not in lengths:
        raise ConfigError(f"{where}: expected {form}, got {len(items)} values")
    return [_number(item, where) for item in items]


def _pose(raw: object, where: str, low: float, high: float) -> Pose:
    x, y, heading = _numbers(raw, where, (3,), "(x, y, heading_rad)")
    if not (low <= x <= high and low <= y <= high):
        raise ConfigError(
            f"{where}: ({x:g}, {y:g}) is outside the arena (x and y must be in [{low:g}, {high:g}])"
        )
    return Pose(x, y, heading)


def _pose_option(raw: object, config: ArenaConfig) -> Pose:
    low, high = config.robot.radius, config.arena.size - config.robot.radius
    x, y, heading = _numbers(raw, "reset options: start", (3,), "(x, y, heading_rad)")
    if not (low <= x <= high and low <= y <= high):
        raise ConfigError(
            f"reset options: start: the robot does not fit at ({x:g}, {y:g}) "
            f"(x and y must be in [{low:g}, {high:g}])"
        )
    return Pose(x, y, heading % (2 * math.pi))


def _platform_option(
    raw: object, config: ArenaConfig, radius: float
) -> tuple[float, float, float] | None:
    if raw is None:
        return None
    values = _numbers(raw, "reset options: platform", (2, 3), "(x, y), (x, y, radius) or None")
    x, y = values[0], values[1]
    if len(values) == 3:
        radius = values[2]
    size = config.arena.size
    if not (0 <= x <= size and 0 <= y <= size):
        raise ConfigError(f"reset options: platform: ({x:g}, {y:g}) is outside the arena")
    if not radius > 0:
        raise ConfigError(f"reset options: platform: the radius must be positive, got {radius}")
    return x, y, radius


class World(gym.Env[Observation, np.int64]):
    """The arena without faults: what :class:`~sbl.arena.env.ArenaEnv` wraps in fault wrappers.

    A camera env (:class:`sbl.wrappers.CameraEnv`): a turned camera hands it its image transform.
    Its ``reset`` options and ``step`` actions are those of ``ArenaEnv`` (see its docstring).
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 4}  # noqa: RUF012

    def __init__(self, config: ArenaConfig, render_mode: str | None = None) -> None:
        self.config = config
        self.render_mode = render_mode
        self.action_names: tuple[str, ...] = self.config.actions
        self.action_space: spaces.Discrete = spaces.Discrete(len(self.action_names))
        self._observation_dict = world_space(self.config)
        self.observation_space = self._observation_dict
        self._motions: dict[str, Motion] = {
            name: action_motion(name, self.config) for name in self.action_names
        }
        self._camera = Camera(self.config)
        self._perceiver = Perceiver(
            self._camera.palette, self._camera.class_names, self.config.camera.min_blob_pixels
        )
        self._image_transforms: list[ImageTransform] = []
        self._started = False
        self._steps = 0
        start = self.config.start
        self._start = Pose(start.x, start.y, math.radians(start.heading_deg) % (2 * math.pi))
        platform = self.config.platform
        self._platform: tuple[float, float, float] | None = (
            None if platform is None else (platform.x, platform.y, platform.radius)
        )
        self._pose = self._start
        self._trace = Trace(self._pose.x, self._pose.y)
        self._image: NDArray[np.uint8] | None = None

    # -- the Gymnasium API -------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        """Put the robot at the start; see the class docstring for ``seed`` and ``options``."""
        super().reset(seed=seed)
        if seed is not None:
            self._steps = 0
        if seed is not None or not self._started:
            # One draw set aside at the start of every run: it once seeded the random fault
            # sensors, and keeping it keeps every seed's slips and noise what they always were.
            self.np_random.integers(2**63)
            self._started = True
        options = {} if options is None else options
        if not isinstance(options, Mapping):
            raise ConfigError(f"reset options: expected a dict, got {_short(options)}")
        unknown = sorted(map(str, set(options) - {"start", "platform"}))
        if unknown:
            raise ConfigError(
                f"reset options: unknown option {unknown[0]!r} (known: platform, start)"
            )
        if "start" in options:
            self._start = _pose_option(options["start"], self.config)
        if "platform" in options:
            # A platform moved keeps its radius; the config's, or the default without one.
            radius = self.config.platform_radius if self._platform is None else self._platform[2]
            self._platform = _platform_option(options["platform"], self.config, radius)
        self._pose = self._start
        self._trace = Trace(self._pose.x, self._pose.y)
        scene = self._perceive(self._pose, noise=True, faults=True)
        return scene_to_observation(scene, self._observation_dict), self._info(scene)

    def step(
        self, action: int | np.integer[Any] | NDArray[np.integer[Any]]
    ) -> tuple[Observation, SupportsFloat, bool, bool, dict[str, Any]]:
        """Run one action (an index into :attr:`action_names`)."""
        motion = self._motions[self.action_names[action_index(action, len(self.action_names))]]
        scale = 1.0
        if motion.kind != "stay" and self.config.noise.slip > 0:
            scale = 1.0 + self.config.noise.slip * float(self.np_random.standard_normal())
        self._pose = apply_motion(self._pose, motion, self.config, scale)
        self._trace.append(self._pose.x, self._pose.y)
        # The action ran at time `steps`; what the robot sees now, it sees at `steps + 1`.
        self._steps += 1
        scene = self._perceive(self._pose, noise=True, faults=True)
        info = self._info(scene)
        reward = 1.0 if info["on_platform"] else 0.0
        observation = scene_to_observation(scene, self._observation_dict)
        return observation, reward, bool(info["on_platform"]), False, info

    def render(self) -> NDArray[np.uint8] | None:
        """The top-down view (RGB) with ``render_mode="rgb_array"``; ``None`` otherwise."""
        if self.render_mode != "rgb_array":
            return None
        return topdown_image(self.config, self._pose, self._trace.points(), self._platform)

    # -- beyond the Gymnasium API ------------------------------------------------------------

    @property
    def pose(self) -> Pose:
        """The robot's true pose (privileged: not for the learner)."""
        return self._pose

    @property
    def platform(self) -> tuple[float, float, float] | None:
        """The current platform ``(x, y, radius)``, or ``None``."""
        return self._platform

    @property
    def global_step(self) -> int:
        """Steps taken since the last seeded reset (what fault start steps count)."""
        return self._steps

    @property
    def trace(self) -> list[tuple[float, float]]:
        """The robot's positions in this episode, start first (the latest 100,000 of a long one)."""
        return self._trace.points()

    def camera_image(self) -> NDArray[np.uint8]:
        """A copy of the last camera image (H×W×3, uint8), rotated if the camera is."""
        if self._image is None:
            self._perceive(self._pose, noise=False, faults=True)
        assert self._image is not None
        return self._image.copy()

    def add_image_transform(self, transform: ImageTransform) -> None:
        """Apply ``transform`` to every camera image, before perception (a turned camera)."""
        self._image_transforms.append(transform)

    def scene_at(self, pose: Sequence[float], noise: bool = False, faults: bool = False) -> Scene:
        """The scene perceived from ``pose`` ``(x, y, heading_rad)``, without moving the robot.

        Args:
            pose: where to look from: inside the arena, ``x`` and ``y`` in ``[0, size]``.
            noise: add the sensor noise (drawn from the env's generator).
            faults: apply the camera faults active now.

        Raises:
            ConfigError: the pose is not three finite numbers, or is outside the arena.
        """
        look = _pose(pose, "scene_at: pose", 0.0, self.config.arena.size)
        last_image = self._image
        scene = self._perceive(look, noise=noise, faults=faults)
        self._image = last_image
        return scene

    # -- inside ------------------------------------------------------------------------------

    def _perceive(self, pose: Pose, *, noise: bool, faults: bool) -> Scene:
        labels = self._camera.render_labels(pose)
        image = self._camera.colourise(labels)
        if faults:
            for transform in self._image_transforms:
                image = transform(image, self._steps)
        self._image = image
        classes = self._perceiver.classify(image)
        if noise and self.config.noise.misclassify > 0:
            classes = misclassify(
                classes, self.config.noise.misclassify, len(self._camera.palette), self.np_random
            )
        percepts: dict[str, Percept] = dict(self._perceiver.blobs_from_labels(classes))
        distance = distance_ahead(pose, self.config)
        if noise and self.config.noise.range > 0:
            distance += self.config.noise.range * float(self.np_random.standard_normal())
        percepts[RANGE_PERCEPT] = Sensor(
            min(self.config.range_sensor.max_range, max(0.0, distance))
        )
        return Scene(percepts)

    def _info(self, scene: Scene) -> dict[str, Any]:
        return {
            "pose": self._pose,  # a Pose is an immutable tuple: no copy needed
            "on_platform": on_platform(self._pose.x, self._pose.y, self._platform),
            "step": self._steps,
            "scene": scene,
        }
