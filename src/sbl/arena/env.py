"""The arena as a Gymnasium environment: :class:`ArenaEnv`, registered as ``sbl/Arena-v0``.

:class:`ArenaEnv` is the world (:class:`~sbl.arena.world.World`: the room, the camera,
perception, the range sensor and the platform) wrapped in the fault wrappers of
:mod:`sbl.wrappers` that its ``faults`` name. The observations and their lossless mapping to and
from a :class:`~sbl.percepts.Scene` are :mod:`sbl.arena.observation`'s (importable from here too).
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Final, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from sbl.arena.config import ArenaConfig
from sbl.arena.faults import Fault, apply_faults, parse_faults
from sbl.arena.goal_view import goal_pose
from sbl.arena.motion import Pose
from sbl.arena.observation import (
    RANGE_PERCEPT,
    Observation,
    observation_to_scene,
    scene_to_observation,
)
from sbl.arena.world import World
from sbl.errors import ConfigError, SblError
from sbl.percepts import Scene
from sbl.wrappers import ImageTransform

__all__ = [
    "ENV_ID",
    "MAX_EPISODE_STEPS",
    "RANGE_PERCEPT",
    "ArenaEnv",
    "arena_config",
    "observation_space_for",
    "observation_to_scene",
    "scene_to_observation",
]

ENV_ID: Final = "sbl/Arena-v0"
#: The registered id's episode limit: the action cap of an ``sbl run`` trial.
MAX_EPISODE_STEPS: Final = 300


def observation_space_for(config: ArenaConfig, faults: Sequence[Fault] = ()) -> spaces.Dict:
    """The observation space of an arena with these faults: one sub-space per possible percept.

    A blob percept is ``{"present", "size", "x", "y"}``, a sensor ``{"present", "value"}``;
    ``present`` is ``Discrete(2)``, the rest are float64 ``Box`` es of shape ``(1,)`` (float64
    holds a Python float exactly, so the observation converts to a :class:`Scene` losslessly).
    Sensor faults add sensor percepts; a turned camera lets ``x`` and ``y`` reach the longer side.
    """
    return ArenaEnv(config, faults).observation_space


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


_MAX_SEED: Final = 2**63 - 1


def _checked_seed(seed: object) -> int | None:
    # Gymnasium takes any non-negative int (2**70 too) and raises its own error for the rest.
    if seed is None:
        return None
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise TypeError(f"reset: seed must be an integer or None, got {type(seed).__name__}")
    value = int(seed)
    if not 0 <= value <= _MAX_SEED:
        raise ConfigError(f"reset: seed must be between 0 and 2**63 - 1, got {value}")
    return value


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
    ``Discrete(len(config.actions))``; :attr:`action_names` maps index to name. ``step`` takes
    an ``int``, a numpy integer or a 0-d integer array; a ``bool``, a float or a string is a
    :class:`~sbl.errors.ConfigError`, never truncated to an index. The default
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
    also resizes it, ``"platform": None`` removes it). ``options={"dwell": N}`` lets this episode
    go on after the robot reaches the platform (the water maze's stay on it): ``terminated``
    comes N steps after arrival, or on the first step that leaves the platform, not on arrival.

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
    action_space: spaces.Discrete
    observation_space: spaces.Dict

    def __init__(
        self,
        config: ArenaConfig | Mapping[str, Any] | str | os.PathLike[str] | None = None,
        faults: Sequence[Fault] | str = (),
        render_mode: str | None = None,
    ) -> None:
        self.config = arena_config(config)
        if not isinstance(faults, str | Sequence):
            raise ConfigError(
                f"faults: expected a spec such as 'random-sensors=2' or a sequence of faults, "
                f"got {type(faults).__name__}"
            )
        self.faults: tuple[Fault, ...] = (
            parse_faults(faults) if isinstance(faults, str) else tuple(faults)
        )
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ConfigError(f"render_mode: expected None or 'rgb_array', got {render_mode!r}")
        self.render_mode = render_mode
        self._world = World(self.config, render_mode)
        self.action_names: tuple[str, ...] = self._world.action_names
        self._env = apply_faults(self._world, self.faults, self.action_names)
        self.action_space = self._world.action_space
        space = self._env.observation_space
        assert isinstance(space, spaces.Dict)  # the world's, with the faults' percepts added
        self.observation_space = space
        self._dwell = 0
        self._dwell_left: int | None = None  # steps of the dwell still to go, once arrived
        self._ready = False  # reset() comes first
        self._closed = False

    supports_dwell = True
    """``reset(options={"dwell": N})`` lets the episode go on for N steps after the goal signal."""

    # -- the Gymnasium API -------------------------------------------------------------------

    def reset(
        self, *, seed: int | np.integer[Any] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Observation, dict[str, Any]]:
        """Put the robot at the start; see the class docstring for ``seed`` and ``options``.

        ``seed`` is ``None``, an ``int`` or a numpy integer from 0 to 2**63 - 1 (as ``sbl run
        --seed``).

        Raises:
            TypeError: ``seed`` is not an integer (a float, a string, ``bool``).
            SblError: ``seed`` is out of range, or the env is closed.
        """
        if self._closed:
            raise SblError("ArenaEnv.reset: the env is closed")
        # The dwell is this wrapper's option; the world checks the rest (and a non-mapping).
        world_options: Any = options
        dwell: Any = 0
        if isinstance(options, Mapping) and "dwell" in options:
            world_options = {k: v for k, v in options.items() if k != "dwell"}
            dwell = options["dwell"]
        if isinstance(dwell, bool) or not isinstance(dwell, int | np.integer) or dwell < 0:
            raise ConfigError(f"reset options: dwell: expected a whole number >= 0, got {dwell!r}")
        observation, info = self._env.reset(seed=_checked_seed(seed), options=world_options)
        self._dwell = int(dwell)
        self._dwell_left = None
        self._ready = True
        return observation, info

    def step(
        self, action: int | np.integer[Any] | NDArray[np.integer[Any]]
    ) -> tuple[Observation, SupportsFloat, bool, bool, dict[str, Any]]:
        """Run one action: an index into :attr:`action_names`.

        An ``int``, a numpy integer or a 0-d integer array; ``bool``, floats and strings are
        refused (:func:`~sbl.arena.world.action_index`), never truncated.

        Raises:
            ConfigError: the action is not an index of one of the actions.
            SblError: the env was not reset yet, or is closed.
        """
        if not self._ready:
            raise SblError(
                "ArenaEnv.step: the env is closed"
                if self._closed
                else "ArenaEnv.step: call reset() before the first step"
            )
        observation, reward, terminated, truncated, info = self._env.step(action)
        if self._dwell_left is not None:  # dwelling: over after the last step, or once off
            self._dwell_left -= 1
            terminated = self._dwell_left <= 0 or not info["on_platform"]
        elif terminated and self._dwell > 0:  # arrived: the episode goes on for the dwell
            self._dwell_left = self._dwell
            terminated = False
        return observation, reward, terminated, truncated, info

    def render(self) -> NDArray[np.uint8] | None:
        """The top-down view (RGB) with ``render_mode="rgb_array"``; ``None`` otherwise."""
        return self._world.render()

    def close(self) -> None:
        """Close the world and its wrappers (stepping or resetting after it is an error)."""
        self._env.close()
        self._closed = True
        self._ready = False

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

    def goal_scene(self) -> Scene | None:
        """What the visible goal looks like now; None without a platform.

        The noise-free view (with the faults active now) from the platform's centre, facing
        :func:`~sbl.arena.goal_view.goal_heading`: the nearest corner.
        """
        platform = self.platform
        if platform is None:
            return None
        pose = goal_pose(self.config, (platform[0], platform[1]))
        return self.scene_at(pose, noise=False, faults=True)
