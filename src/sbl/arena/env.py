"""The arena as a Gymnasium environment, and the lossless observation <-> :class:`Scene` mapping.

:class:`ArenaEnv` is the world (``_World``: the room, the camera, perception, the range sensor and
the platform) wrapped in the fault wrappers of :mod:`sbl.wrappers` that its ``faults`` name.
"""

from __future__ import annotations

import math
import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Final, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from sbl.arena.camera import Camera
from sbl.arena.config import ArenaConfig, PlatformConfig
from sbl.arena.faults import Fault, apply_faults, parse_faults
from sbl.arena.goal import goal_pose
from sbl.arena.perception import Perceiver, misclassify
from sbl.arena.topdown import topdown_image
from sbl.arena.world import (
    Motion,
    Pose,
    action_motion,
    apply_motion,
    distance_ahead,
    on_platform,
)
from sbl.errors import ConfigError, SceneError
from sbl.percepts import Blob, Percept, Scene, Sensor
from sbl.wrappers import ImageTransform

__all__ = [
    "ENV_ID",
    "MAX_EPISODE_STEPS",
    "ArenaEnv",
    "arena_config",
    "observation_space_for",
    "observation_to_scene",
    "scene_to_observation",
]

ENV_ID: Final = "sbl/Arena-v0"
#: The registered id's episode limit: the action cap of an ``sbl run`` trial.
MAX_EPISODE_STEPS: Final = 300
RANGE_PERCEPT: Final = "range"

# Each value is a percept's dict of arrays; Any because spaces.Dict is typed Space[dict[str, Any]].
Observation = dict[str, Any]
# What an absent blob's entry reads (made once: a blob validates its values when made).
_ABSENT_BLOB: Final = Blob(0.0, 0.0, 0.0)
# The values of "present" (numpy scalars are immutable, so every observation can share them).
_PRESENT: Final = np.int64(1)
_ABSENT: Final = np.int64(0)


def _box(high: float, low: float = 0.0) -> spaces.Box:
    return spaces.Box(low=low, high=high, shape=(1,), dtype=np.float64)


def _world_space(config: ArenaConfig) -> spaces.Dict:
    blob = spaces.Dict(
        {
            "present": spaces.Discrete(2),
            "size": _box(float(config.camera.width * config.camera.height)),
            "x": _box(float(config.camera.width)),
            "y": _box(float(config.camera.height)),
        }
    )
    percepts: dict[str, spaces.Space[Any]] = dict.fromkeys(config.colour_names, blob)
    percepts[RANGE_PERCEPT] = spaces.Dict(
        {"present": spaces.Discrete(2), "value": _box(config.range_sensor.max_range)}
    )
    return spaces.Dict(percepts)


def observation_space_for(config: ArenaConfig, faults: Sequence[Fault] = ()) -> spaces.Dict:
    """The observation space of an arena with these faults: one sub-space per possible percept.

    A blob percept is ``{"present", "size", "x", "y"}``, a sensor ``{"present", "value"}``;
    ``present`` is ``Discrete(2)``, the rest are float64 ``Box`` es of shape ``(1,)`` (float64
    holds a Python float exactly, so the observation converts to a :class:`Scene` losslessly).
    Sensor faults add sensor percepts; a turned camera lets ``x`` and ``y`` reach the longer side.
    """
    space = ArenaEnv(config, faults).observation_space
    assert isinstance(space, spaces.Dict)
    return space


def arena_config(
    config: ArenaConfig | Mapping[str, Any] | str | os.PathLike[str] | None,
) -> ArenaConfig:
    """An :class:`ArenaConfig` from itself, a mapping (a config file's tables) or a file's path.

    A path names a ``.toml`` or ``.json`` file; ``None`` is the default arena.

    Raises:
        ConfigError: the config is not one of these, or is invalid.
    """
    if config is None:
        return ArenaConfig()
    if isinstance(config, ArenaConfig):
        return config
    if isinstance(config, Mapping):
        return ArenaConfig.from_mapping(config)
    if isinstance(config, str | os.PathLike):
        return ArenaConfig.from_file(Path(os.fspath(config)))
    raise ConfigError(
        f"config: expected an ArenaConfig, a mapping or a path to a .toml or .json file, "
        f"got {type(config).__name__}"
    )


def scene_to_observation(scene: Scene, space: spaces.Dict) -> Observation:
    """The observation of ``scene`` in ``space``; percepts the scene lacks read as absent."""
    unknown = [name for name in scene if name not in space.spaces]
    if unknown:
        raise SceneError(f"scene: percept {unknown[0]!r} has no place in the observation space")
    observation: Observation = {}
    for name, sub in space.spaces.items():
        assert isinstance(sub, spaces.Dict)
        percept = scene.get(name)
        is_sensor = "value" in sub.spaces
        if percept is not None and isinstance(percept, Sensor) != is_sensor:
            kind = "sensor" if is_sensor else "blob"
            raise SceneError(f"scene: percept {name!r} should be a {kind}, got {percept!r}")
        present = _PRESENT if percept is not None else _ABSENT
        # np.array of a list of floats is float64: one fresh array per value.
        if is_sensor:
            value = percept.value if isinstance(percept, Sensor) else 0.0
            observation[name] = {"present": present, "value": np.array([value])}
        else:
            blob = percept if isinstance(percept, Blob) else _ABSENT_BLOB
            observation[name] = {
                "present": present,
                "size": np.array([blob.size]),
                "x": np.array([blob.x]),
                "y": np.array([blob.y]),
            }
    return observation


def observation_to_scene(observation: Mapping[str, Mapping[str, Any]]) -> Scene:
    """The :class:`Scene` of an observation: every present percept, values exactly as observed."""
    percepts: dict[str, Percept] = {}
    for name, entry in observation.items():
        if int(entry["present"]) != 1:
            continue
        if "value" in entry:
            percepts[name] = Sensor(float(entry["value"][0]))
        else:
            percepts[name] = Blob(
                float(entry["size"][0]), float(entry["x"][0]), float(entry["y"][0])
            )
    return Scene(percepts)


def _pose_option(raw: object, config: ArenaConfig) -> Pose:
    if not isinstance(raw, Sequence) or len(raw) != 3:
        raise ConfigError(f"reset options: start: expected (x, y, heading_rad), got {raw!r}")
    x, y, heading = (float(v) for v in raw)
    low, high = config.robot.radius, config.arena.size - config.robot.radius
    if not (low <= x <= high and low <= y <= high) or not math.isfinite(heading):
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
    if not isinstance(raw, Sequence) or len(raw) not in (2, 3):
        raise ConfigError(
            f"reset options: platform: expected (x, y), (x, y, radius) or None, got {raw!r}"
        )
    x, y = float(raw[0]), float(raw[1])
    if len(raw) == 3:
        radius = float(raw[2])
    size = config.arena.size
    if not (0 <= x <= size and 0 <= y <= size):
        raise ConfigError(f"reset options: platform: ({x:g}, {y:g}) is outside the arena")
    if not radius > 0:
        raise ConfigError(f"reset options: platform: the radius must be positive, got {radius}")
    return x, y, radius


class _World(gym.Env[Observation, np.int64]):
    """The arena without faults: what :class:`ArenaEnv` wraps in the fault wrappers.

    A camera env (:class:`sbl.wrappers.CameraEnv`): a turned camera hands it its image transform.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 4}  # noqa: RUF012

    def __init__(self, config: ArenaConfig, render_mode: str | None = None) -> None:
        self.config = config
        self.render_mode = render_mode
        self.action_names: tuple[str, ...] = self.config.actions
        self.action_space = spaces.Discrete(len(self.action_names))
        self._observation_dict = _world_space(self.config)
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
        self._trace: list[tuple[float, float]] = [(self._pose.x, self._pose.y)]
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
        options = options or {}
        unknown = sorted(set(options) - {"start", "platform"})
        if unknown:
            raise ConfigError(
                f"reset options: unknown option {unknown[0]!r} (known: platform, start)"
            )
        if "start" in options:
            self._start = _pose_option(options["start"], self.config)
        if "platform" in options:
            # A platform moved keeps its radius; the config's, or the default without one.
            if self._platform is not None:
                radius = self._platform[2]
            elif self.config.platform is not None:
                radius = self.config.platform.radius
            else:
                radius = PlatformConfig().radius
            self._platform = _platform_option(options["platform"], self.config, radius)
        self._pose = self._start
        self._trace = [(self._pose.x, self._pose.y)]
        scene = self._perceive(self._pose, noise=True, faults=True)
        return scene_to_observation(scene, self._observation_dict), self._info(scene)

    def step(
        self, action: np.int64 | int
    ) -> tuple[Observation, SupportsFloat, bool, bool, dict[str, Any]]:
        """Run one action (an index into :attr:`action_names`)."""
        index = int(action)
        if not 0 <= index < len(self.action_names):
            raise ValueError(f"action {action!r} is not in {self.action_space}")
        motion = self._motions[self.action_names[index]]
        scale = 1.0
        if motion.kind != "stay" and self.config.noise.slip > 0:
            scale = 1.0 + self.config.noise.slip * float(self.np_random.standard_normal())
        self._pose = apply_motion(self._pose, motion, self.config, scale)
        self._trace.append((self._pose.x, self._pose.y))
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
        return topdown_image(self.config, self._pose, self._trace, self._platform)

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
        """The robot's positions in this episode, start first."""
        return list(self._trace)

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
            pose: where to look from.
            noise: add the sensor noise (drawn from the env's generator).
            faults: apply the camera faults active now.
        """
        x, y, heading = (float(v) for v in pose)
        last_image = self._image
        scene = self._perceive(Pose(x, y, heading), noise=noise, faults=faults)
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


class ArenaEnv(gym.Env[Observation, np.int64]):
    """A robot in a small square room with four coloured walls and a hidden platform.

    ## Description
    The surprise-based learning arena (Ranasinghe & Shen 2009, §III): a square room (default
    2 m) whose four walls have unique colours (default red N, green E, blue S, yellow W) and a
    white floor. The robot sees through a 64×48 camera (60° field of view) whose image becomes
    colour blobs, reads a short-range distance sensor, and moves with slip. A hidden platform is
    felt only when standing on it (the water-maze task). Faults (extra constant or random
    sensors, a rotated camera, swapped turns) switch on at chosen global steps; they are the
    wrappers of :mod:`sbl.wrappers`, which work on other environments too.

    ## Action Space
    ``Discrete(len(config.actions))``; :attr:`action_names` maps index to name. The default
    actions are ``forward``, ``backward`` (move ``robot.step``), ``left``, ``right`` (turn
    ``robot.turn_deg``); optional ones are ``left-big``, ``right-big`` (twice the turn),
    ``forward-big`` (twice the step) and ``stay``. Every move and turn is scaled by
    ``1 + noise.slip · N(0, 1)``; walls stop the body (radius ``robot.radius``) at contact.

    ## Observations
    A ``Dict`` with one entry per possible percept: the colour blobs ``Red``, ``Green``, ``Blue``,
    ``Yellow``, ``White`` (``present``, ``size`` in pixels, centroid ``x``, ``y`` in image
    coordinates, y down), the range sensor ``range`` (``present``, ``value`` in metres, clipped at
    ``range_sensor.max_range``) and the fault sensors ``const1``… and ``rand1``… (absent until
    their fault starts). :func:`observation_to_scene` turns it into a :class:`Scene` exactly;
    ``info["scene"]`` already holds that scene. :meth:`camera_image` returns the last image.

    ## Rewards
    1.0 on a step that ends on the platform, else 0.0 (always 0.0 without a platform).

    ## Termination
    ``terminated`` when the robot stands on the platform; never truncated (wrap the env in a
    ``TimeLimit`` for a step budget). ``info`` has ``pose`` (true ``(x, y, heading_rad)``, for
    traces, the oracle and privileged baselines only), ``on_platform``, ``step`` (the global
    step count) and ``scene``.

    A seeded ``reset(seed=...)`` starts a new run: the generator is reseeded and the global step
    counter, which schedules faults, goes back to 0. An unseeded ``reset()`` starts the next
    episode of the same run. ``reset(options={"start": (x, y, heading_rad), "platform": (x, y)})``
    moves the start and the platform for this and later episodes (``"platform": (x, y, radius)``
    also resizes it, ``"platform": None`` removes it).

    ## Registered Configurations
    * ``sbl/Arena-v0`` (registered by ``import sbl``): the defaults of
      :class:`~sbl.arena.config.ArenaConfig`, episodes cut at 300 steps (``TimeLimit``; the
      action cap of an ``sbl run`` trial). ``gymnasium.make`` passes on ``config=`` (an
      ``ArenaConfig``, a mapping of a config file's tables, or a path to a ``.toml``/``.json``
      file), ``faults=`` (fault objects or a spec such as ``"random-sensors=2@100"``) and
      ``render_mode="rgb_array"`` (the top-down view).

    Args:
        config: the arena; see :func:`arena_config` for the forms it may take.
        faults: the faults, as :func:`~sbl.arena.faults.parse_faults` objects or their spec.
        render_mode: ``None`` or ``"rgb_array"``.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 4}  # noqa: RUF012

    def __init__(
        self,
        config: ArenaConfig | Mapping[str, Any] | str | os.PathLike[str] | None = None,
        faults: Sequence[Fault] | str = (),
        render_mode: str | None = None,
    ) -> None:
        self.config = arena_config(config)
        self.faults: tuple[Fault, ...] = (
            parse_faults(faults) if isinstance(faults, str) else tuple(faults)
        )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self._world = _World(self.config, render_mode)
        self.action_names: tuple[str, ...] = self._world.action_names
        self._env = apply_faults(self._world, self.faults, self.action_names)
        self.action_space = self._world.action_space
        self.observation_space = self._env.observation_space

    # -- the Gymnasium API -------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        """Put the robot at the start; see the class docstring for ``seed`` and ``options``."""
        observation, info = self._env.reset(seed=seed, options=options)
        return observation, info

    def step(
        self, action: np.int64 | int
    ) -> tuple[Observation, SupportsFloat, bool, bool, dict[str, Any]]:
        """Run one action (an index into :attr:`action_names`)."""
        observation, reward, terminated, truncated, info = self._env.step(action)
        return observation, reward, terminated, truncated, info

    def render(self) -> NDArray[np.uint8] | None:
        """The top-down view (RGB) with ``render_mode="rgb_array"``; ``None`` otherwise."""
        return self._world.render()

    def close(self) -> None:
        """Close the world and its wrappers."""
        self._env.close()

    # The world beneath holds the generator that reset(seed=...) seeds; the checker reads it.
    @property
    def np_random(self) -> np.random.Generator:
        """The world's generator (slips, noise)."""
        return self._world.np_random

    @np_random.setter
    def np_random(self, value: np.random.Generator) -> None:
        self._world.np_random = value

    @property
    def np_random_seed(self) -> int:
        """The seed of the world's generator (``-1`` if it was set directly)."""
        return self._world.np_random_seed

    @property
    def _np_random(self) -> np.random.Generator | None:
        return self._world._np_random

    @_np_random.setter
    def _np_random(self, value: np.random.Generator | None) -> None:
        self._world._np_random = value

    # -- beyond the Gymnasium API ------------------------------------------------------------

    @property
    def pose(self) -> Pose:
        """The robot's true pose (privileged: not for the learner)."""
        return self._world.pose

    @property
    def platform(self) -> tuple[float, float, float] | None:
        """The current platform ``(x, y, radius)``, or ``None``."""
        return self._world.platform

    @property
    def global_step(self) -> int:
        """Steps taken since the last seeded reset (what fault start steps count)."""
        return self._world.global_step

    @property
    def trace(self) -> list[tuple[float, float]]:
        """The robot's positions in this episode, start first."""
        return self._world.trace

    def camera_image(self) -> NDArray[np.uint8]:
        """A copy of the last camera image (H×W×3, uint8), rotated if the camera is."""
        return self._world.camera_image()

    def add_image_transform(self, transform: ImageTransform) -> None:
        """Apply ``transform`` to every camera image, before perception (a turned camera)."""
        self._world.add_image_transform(transform)

    def scene_at(self, pose: Sequence[float], noise: bool = False, faults: bool = False) -> Scene:
        """The scene perceived from ``pose`` ``(x, y, heading_rad)``, without moving the robot.

        Args:
            pose: where to look from.
            noise: add the sensor noise (drawn from the env's generator) and random sensors.
            faults: apply the faults active now (camera rotation, extra sensors).
        """
        look: Callable[..., Scene] = self._env.get_wrapper_attr("scene_at")
        return look(pose, noise=noise, faults=faults)

    def goal_scene(self, heading: float | None = None) -> Scene | None:
        """What the visible goal looks like now; None without a platform.

        The noise-free view (with the faults active now) from the platform's centre, facing
        ``heading`` (radians), by default :func:`~sbl.arena.goal.goal_heading`: the nearest corner.
        """
        platform = self.platform
        if platform is None:
            return None
        centre = (platform[0], platform[1])
        pose = goal_pose(self.config, centre) if heading is None else (*centre, heading)
        return self.scene_at(pose, noise=False, faults=True)
