"""The arena as a Gymnasium environment, and the lossless observation <-> :class:`Scene` mapping."""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from typing import Any, Final, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from sbl.arena.camera import Camera
from sbl.arena.config import ArenaConfig, PlatformConfig
from sbl.arena.faults import (
    ConstantSensors,
    Fault,
    RandomSensors,
    RotateCamera,
    SwapLeftRight,
    constant_sensor_names,
    random_sensor_names,
)
from sbl.arena.perception import Perceiver, misclassify
from sbl.arena.topdown import topdown_image
from sbl.arena.world import (
    Motion,
    Pose,
    action_motion,
    apply_motion,
    distance_ahead,
    on_platform,
    swapped_action,
)
from sbl.errors import ConfigError, SceneError
from sbl.percepts import Blob, Percept, Scene, Sensor

__all__ = [
    "ENV_ID",
    "ArenaEnv",
    "observation_space_for",
    "observation_to_scene",
    "scene_to_observation",
]

ENV_ID: Final = "sbl/Arena-v0"
RANGE_PERCEPT: Final = "range"

# Each value is a percept's dict of arrays; Any because spaces.Dict is typed Space[dict[str, Any]].
Observation = dict[str, Any]


def _box(high: float, low: float = 0.0) -> spaces.Box:
    return spaces.Box(low=low, high=high, shape=(1,), dtype=np.float64)


def observation_space_for(config: ArenaConfig, faults: Sequence[Fault] = ()) -> spaces.Dict:
    """The observation space of an arena with these faults: one sub-space per possible percept.

    A blob percept is ``{"present", "size", "x", "y"}``, a sensor ``{"present", "value"}``;
    ``present`` is ``Discrete(2)``, the rest are float64 ``Box`` es of shape ``(1,)`` (float64
    holds a Python float exactly, so the observation converts to a :class:`Scene` losslessly).
    """
    width, height = config.camera.width, config.camera.height
    if any(isinstance(f, RotateCamera) for f in faults):
        # A quarter-turned image is H wide and W tall.
        width = height = max(width, height)
    blob = spaces.Dict(
        {
            "present": spaces.Discrete(2),
            "size": _box(float(config.camera.width * config.camera.height)),
            "x": _box(float(width)),
            "y": _box(float(height)),
        }
    )
    percepts: dict[str, spaces.Space[Any]] = dict.fromkeys(config.colour_names, blob)
    percepts[RANGE_PERCEPT] = spaces.Dict(
        {"present": spaces.Discrete(2), "value": _box(config.range_sensor.max_range)}
    )
    constants = constant_sensor_names(tuple(faults))
    for name, _ in constants:
        percepts[name] = spaces.Dict(
            {"present": spaces.Discrete(2), "value": _box(float(len(constants)))}
        )
    for name, _ in random_sensor_names(tuple(faults)):
        percepts[name] = spaces.Dict({"present": spaces.Discrete(2), "value": _box(1.0)})
    return spaces.Dict(percepts)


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
        entry: dict[str, Any] = {"present": np.int64(percept is not None)}
        if is_sensor:
            value = percept.value if isinstance(percept, Sensor) else 0.0
            entry["value"] = np.array([value], dtype=np.float64)
        else:
            blob = percept if isinstance(percept, Blob) else Blob(0.0, 0.0, 0.0)
            entry["size"] = np.array([blob.size], dtype=np.float64)
            entry["x"] = np.array([blob.x], dtype=np.float64)
            entry["y"] = np.array([blob.y], dtype=np.float64)
        observation[name] = entry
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


class ArenaEnv(gym.Env[Observation, np.int64]):
    """A robot in a small square room with four coloured walls and a hidden platform.

    ## Description
    The surprise-based learning arena (Ranasinghe & Shen 2009, §III): a square room (default
    2 m) whose four walls have unique colours (default red N, green E, blue S, yellow W) and a
    white floor. The robot sees through a 64×48 camera (60° field of view) whose image becomes
    colour blobs, reads a short-range distance sensor, and moves with slip. A hidden platform is
    felt only when standing on it (the water-maze task). Faults (extra constant or random
    sensors, a rotated camera, swapped turns) switch on at chosen global steps.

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
    * ``sbl/Arena-v0``: the defaults of :class:`~sbl.arena.config.ArenaConfig`; pass ``config=``,
      ``faults=`` and ``render_mode="rgb_array"`` (the top-down view) to ``gymnasium.make``.
    """

    metadata: dict[str, Any] = {"render_modes": ["rgb_array"], "render_fps": 4}  # noqa: RUF012

    def __init__(
        self,
        config: ArenaConfig | None = None,
        faults: Sequence[Fault] = (),
        render_mode: str | None = None,
    ) -> None:
        self.config = config if config is not None else ArenaConfig()
        self.faults: tuple[Fault, ...] = tuple(faults)
        for fault in self.faults:
            if not isinstance(
                fault, ConstantSensors | RandomSensors | RotateCamera | SwapLeftRight
            ):
                raise ConfigError(f"faults: not a fault: {fault!r}")
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self.action_names: tuple[str, ...] = self.config.actions
        self.action_space = spaces.Discrete(len(self.action_names))
        self._observation_dict = observation_space_for(self.config, self.faults)
        self.observation_space = self._observation_dict
        self._motions: dict[str, Motion] = {
            name: action_motion(name, self.config) for name in self.action_names
        }
        self._camera = Camera(self.config)
        self._perceiver = Perceiver(
            self._camera.palette, self._camera.class_names, self.config.camera.min_blob_pixels
        )
        self._constants = constant_sensor_names(self.faults)
        self._randoms = random_sensor_names(self.faults)
        self._sensor_rng: np.random.Generator | None = None
        self._rotations = [f for f in self.faults if isinstance(f, RotateCamera)]
        self._swaps = [f for f in self.faults if isinstance(f, SwapLeftRight)]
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
        if seed is not None or self._sensor_rng is None:
            # The random fault sensors draw from a generator of their own, seeded from the
            # env's: with or without them, the same seed gives the same slips and noise.
            self._sensor_rng = np.random.default_rng(int(self.np_random.integers(2**63)))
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
        name = self.action_names[index]
        if self._active(self._swaps):
            name = swapped_action(name)
        motion = self._motions.get(name) or action_motion(name, self.config)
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

    def scene_at(self, pose: Sequence[float], noise: bool = False, faults: bool = False) -> Scene:
        """The scene perceived from ``pose`` ``(x, y, heading_rad)``, without moving the robot.

        Args:
            pose: where to look from.
            noise: add the sensor noise (drawn from the env's generator) and random sensors.
            faults: apply the faults active now (camera rotation, extra sensors).
        """
        x, y, heading = (float(v) for v in pose)
        last_image = self._image
        scene = self._perceive(Pose(x, y, heading), noise=noise, faults=faults)
        self._image = last_image
        return scene

    # -- inside ------------------------------------------------------------------------------

    def _active(self, faults: Sequence[Fault]) -> bool:
        return any(self._steps >= fault.start for fault in faults)

    def _perceive(self, pose: Pose, *, noise: bool, faults: bool) -> Scene:
        labels = self._camera.render_labels(pose)
        image = self._camera.colourise(labels)
        if faults:
            degrees = sum(f.degrees for f in self._rotations if self._steps >= f.start)
            if degrees % 360:
                image = np.ascontiguousarray(np.rot90(image, k=(degrees // 90) % 4))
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
        if faults:
            for number, (name, start) in enumerate(self._constants, start=1):
                if self._steps >= start:
                    percepts[name] = Sensor(float(number))
            if noise:
                for name, start in self._randoms:
                    if self._steps >= start:
                        assert self._sensor_rng is not None, "reset() first"
                        percepts[name] = Sensor(float(self._sensor_rng.random()))
        return Scene(percepts)

    def _info(self, scene: Scene) -> dict[str, Any]:
        return {
            "pose": Pose(self._pose.x, self._pose.y, self._pose.heading),
            "on_platform": on_platform(self._pose.x, self._pose.y, self._platform),
            "step": self._steps,
            "scene": scene,
        }
