"""The paper's faults as Gymnasium wrappers, for the arena and for any other environment.

Each fault switches on at ``start_step`` of the wrapper's own step counter: steps since the last
seeded ``reset(seed=...)``, running across episodes (an unseeded reset goes on counting). A sensor
fault or a camera fault changes every observation made after ``start_step`` steps (``0``: from the
first reset on); :class:`SwapActions` changes the ``(start_step + 1)``-th action on.

* :class:`ConstantSensors` adds ``n`` sensors that always read the same value (``constK`` reads
  ``K``), :class:`RandomSensors` adds ``n`` sensors reading uniform noise in ``[0, 1)`` from a
  generator of its own. The readings are new keys of a ``Dict`` observation, or values appended to
  a 1-D ``Box`` one; before ``start_step`` they read ``0``. Where the observation is a ``Dict`` of
  percepts (the arena's, :class:`~sbl.adapters.SceneAdapter`'s) each sensor is a percept
  ``{"present", "value"}``, absent before its start, and the sensors are added to
  ``info["scene"]`` as well.
* :class:`SwapActions` swaps two actions of a ``Discrete`` action space.
* :class:`RotateCamera` turns image observations (an ``H×W×C`` ``Box``, or a ``Dict`` holding one
  under ``"image"``) by 90, 180 or 270 degrees, counter-clockwise as :func:`numpy.rot90`. An
  environment that turns its own camera images into percepts (the arena, the adapter) offers
  :meth:`CameraEnv.add_image_transform` instead, and its percepts are made from the turned image.

Why one module of about 500 lines: the four wrappers are one job, the paper's faults, and share
one base (:class:`_Fault`'s start step and step count, :class:`_Sensors` for both kinds of
sensors) and the helpers that find a camera env down a wrapper chain; each wrapper is about 80
lines of that shared machinery's use, and apart they would import each other's privates.

They pass Gymnasium's ``check_env`` on the arena and on classic-control environments:

>>> import gymnasium as gym
>>> env = RandomSensors(ConstantSensors(gym.make("CartPole-v1"), 2), 1, seed=0)
>>> env.observation_space.shape
(7,)
>>> observation, _ = env.reset(seed=1)
>>> observation[4:6].tolist()
[1.0, 2.0]
"""

from __future__ import annotations

import contextlib
import re
from collections.abc import Callable, Iterator, Sequence
from typing import Any, Protocol, SupportsFloat, runtime_checkable

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from sbl.errors import ConfigError
from sbl.percepts import Scene, Sensor

__all__ = [
    "CameraEnv",
    "ConstantSensors",
    "ImageTransform",
    "RandomSensors",
    "RotateCamera",
    "SwapActions",
]

#: ``transform(image, step) -> image``: what a camera fault does to the image seen after ``step``
#: steps (steps since the last seeded reset).
ImageTransform = Callable[[NDArray[np.uint8], int], NDArray[np.uint8]]

Wrapper = gym.Wrapper[Any, Any, Any, Any]
StepResult = tuple[Any, SupportsFloat, bool, bool, dict[str, Any]]


@runtime_checkable
class CameraEnv(Protocol):
    """An environment that sees through a camera and makes its observation from the image itself.

    :class:`RotateCamera` hands such an environment its transform, so that the percepts are made
    from the turned image (the arena and :class:`~sbl.adapters.SceneAdapter` are camera envs).
    """

    def add_image_transform(self, transform: ImageTransform) -> None:
        """Apply ``transform`` to every camera image from now on, before perception."""


def _count(value: object, what: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer) or value < minimum:
        raise ConfigError(f"{what}: expected a whole number >= {minimum}, got {value!r}")
    return int(value)


def _beneath(env: gym.Env[Any, Any]) -> Iterator[gym.Env[Any, Any]]:
    while True:
        yield env
        if not isinstance(env, gym.Wrapper):
            return
        env = env.env


def _find(env: gym.Env[Any, Any], name: str) -> Any:
    """The first ``name`` down the wrapper chain, or None."""
    for layer in _beneath(env):
        if hasattr(layer, name):
            return getattr(layer, name)
    return None


def _is_percepts(space: spaces.Space[Any]) -> bool:
    return (
        isinstance(space, spaces.Dict)
        and len(space.spaces) > 0
        and all(
            isinstance(sub, spaces.Dict) and "present" in sub.spaces
            for sub in space.spaces.values()
        )
    )


class _Fault(Wrapper, gym.utils.RecordConstructorArgs):
    """A fault that starts at ``start_step`` of the steps since the last seeded reset.

    Its constructor arguments are recorded, so an environment's ``spec`` can make it again.
    """

    def __init__(self, env: gym.Env[Any, Any], start_step: int) -> None:
        super().__init__(env)
        self.start_step = _count(start_step, f"{type(self).__name__}: start_step", 0)
        self._steps = 0

    @property
    def fault_step(self) -> int:
        """Steps since the last seeded reset (what ``start_step`` counts)."""
        return self._steps

    @property
    def active(self) -> bool:
        """Whether the fault is on now."""
        return self._steps >= self.start_step

    def _restart(self, seed: int | None) -> None:
        if seed is not None:
            self._steps = 0


class _Sensors(_Fault):
    """Extra sensors: new percepts, ``Dict`` keys or ``Box`` values (see the module docstring)."""

    prefix = ""
    #: Whether the readings are noise (drawn only where ``scene_at`` is asked for noise).
    noisy = False

    def __init__(self, env: gym.Env[Any, Any], n: int, start_step: int) -> None:
        super().__init__(env, start_step)
        self.n = _count(n, f"{type(self).__name__}: n", 1)
        space = env.observation_space
        if isinstance(space, spaces.Dict):
            taken = [
                int(match.group(1))
                for key in space.spaces
                if (match := re.fullmatch(re.escape(self.prefix) + r"(\d+)", str(key)))
            ]
            first = max(taken, default=0) + 1
        elif isinstance(space, spaces.Box) and len(space.shape) == 1:
            if not np.issubdtype(space.dtype, np.floating):
                raise ConfigError(
                    f"{type(self).__name__}: a Box observation of {space.dtype} cannot hold "
                    "sensor readings (a floating-point Box is needed)"
                )
            earlier = [w for w in _beneath(env) if isinstance(w, type(self))]
            first = sum(w.n for w in earlier) + 1
        else:
            raise ConfigError(
                f"{type(self).__name__}: extra sensors go into a Dict observation or a 1-D Box, "
                f"not {space}"
            )
        #: The sensors' names, in order (``const1``…, ``rand1``…).
        self.names: tuple[str, ...] = tuple(f"{self.prefix}{k}" for k in range(first, first + n))
        self._numbers = tuple(range(first, first + n))
        high = self._high()
        if isinstance(space, spaces.Dict):
            self._percepts = _is_percepts(space)
            reading = spaces.Box(low=0.0, high=high, shape=(1,), dtype=np.float64)
            sub: spaces.Space[Any] = (
                spaces.Dict({"present": spaces.Discrete(2), "value": reading})
                if self._percepts
                else reading
            )
            self.observation_space = spaces.Dict({**space.spaces, **dict.fromkeys(self.names, sub)})
        else:
            assert isinstance(space, spaces.Box)
            self._percepts = False
            self.observation_space = spaces.Box(
                low=np.concatenate([space.low, np.zeros(n, dtype=space.dtype)]),
                high=np.concatenate([space.high, np.full(n, high, dtype=space.dtype)]),
                dtype=space.dtype,
            )

    # -- what each kind reads --------------------------------------------------------------------

    def _high(self) -> float:
        raise NotImplementedError

    def _readings(self) -> list[float]:
        raise NotImplementedError

    # -- the Gymnasium API -----------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Reset the environment (a seeded reset restarts the fault's step count)."""
        self._restart(seed)
        observation, info = self.env.reset(seed=seed, options=options)
        return self._add(observation, info)

    def step(self, action: Any) -> StepResult:
        """Step the environment and add the sensors to what it observes after the step."""
        observation, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        observation, info = self._add(observation, info)
        return observation, reward, terminated, truncated, info

    # -- the arena's extras ----------------------------------------------------------------------

    def scene_at(self, pose: Sequence[float], noise: bool = False, faults: bool = False) -> Scene:
        """The scene of the environment beneath from ``pose``, plus these sensors if ``faults``.

        For environments with a ``scene_at`` (the arena); random sensors need ``noise`` too.
        """
        inner = _find(self.env, "scene_at")
        if inner is None:
            raise AttributeError(f"{self.env} has no scene_at")
        scene: Scene = inner(pose, noise=noise, faults=faults)
        if faults and self.active and (noise or not self.noisy):
            scene = Scene({**scene, **self._sensor_percepts(self._readings())})
        return scene

    # -- inside ----------------------------------------------------------------------------------

    def _sensor_percepts(self, readings: list[float]) -> dict[str, Sensor]:
        return {name: Sensor(value) for name, value in zip(self.names, readings, strict=True)}

    def _add(self, observation: Any, info: dict[str, Any]) -> tuple[Any, dict[str, Any]]:
        readings = self._readings() if self.active else None
        values = readings if readings is not None else [0.0] * self.n
        if isinstance(self.observation_space, spaces.Dict):
            extra: dict[str, Any] = {}
            for name, value in zip(self.names, values, strict=True):
                reading = np.array([value], dtype=np.float64)
                extra[name] = (
                    {"present": np.int64(readings is not None), "value": reading}
                    if self._percepts
                    else reading
                )
            merged = {**observation, **extra}
            observation = {key: merged[key] for key in self.observation_space.spaces}
        else:
            dtype = self.observation_space.dtype
            observation = np.concatenate([observation, np.asarray(values, dtype=dtype)])
        scene = info.get("scene")
        if readings is not None and isinstance(scene, Scene):
            info = {**info, "scene": Scene({**scene, **self._sensor_percepts(readings)})}
        return observation, info


class ConstantSensors(_Sensors):
    """``n`` extra sensors that always read the same value: ``constK`` reads ``K``.

    Sensors of several such wrappers are numbered on (``const1``, ``const2`` from the first,
    ``const3`` from the next).

    Args:
        env: the environment (a ``Dict`` or 1-D ``Box`` observation).
        n: how many sensors.
        start_step: the step the sensors appear at.
    """

    prefix = "const"

    def __init__(self, env: gym.Env[Any, Any], n: int, start_step: int = 0) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, n=n, start_step=start_step)
        super().__init__(env, n, start_step)

    def _high(self) -> float:
        return float(self._numbers[-1])

    def _readings(self) -> list[float]:
        return [float(number) for number in self._numbers]


class RandomSensors(_Sensors):
    """``n`` extra sensors reading uniform noise in ``[0, 1)``, from a generator of their own.

    The environment's own generator is never touched, so the world's slips and noise are the same
    with or without the sensors. A seeded ``reset(seed=s)`` reseeds the sensors' generator from
    ``s`` (and ``seed``, if given), so one seed gives one run; before the first seeded reset, the
    generator is ``numpy.random.default_rng(seed)``.

    Args:
        env: the environment (a ``Dict`` or 1-D ``Box`` observation).
        n: how many sensors (``rand1``…).
        seed: mixed into the generator's seed.
        start_step: the step the sensors appear at.
    """

    prefix = "rand"
    noisy = True

    def __init__(
        self, env: gym.Env[Any, Any], n: int, seed: int | None = None, start_step: int = 0
    ) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, n=n, seed=seed, start_step=start_step)
        super().__init__(env, n, start_step)
        if seed is not None:
            seed = _count(seed, "RandomSensors: seed", 0)
        self.seed = seed
        self._rng = np.random.default_rng(seed)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Reset the environment; a seeded reset also reseeds the sensors' generator."""
        if seed is not None:
            material = seed if self.seed is None else [self.seed, seed]
            # One draw of a generator of the reset seed seeds the sensors, so their readings are
            # no stream the environment draws from a generator of that same seed (Gymnasium's
            # seeding makes exactly that one); the arena's random sensors always read these.
            self._rng = np.random.default_rng(int(np.random.default_rng(material).integers(2**63)))
        return super().reset(seed=seed, options=options)

    def _high(self) -> float:
        return 1.0

    def _readings(self) -> list[float]:
        return [float(self._rng.random()) for _ in range(self.n)]


class SwapActions(_Fault):
    """Two actions of a ``Discrete`` action space swapped: choosing ``a`` runs ``b`` and back.

    Args:
        env: the environment (a ``Discrete`` action space).
        a: one action, as an element of the action space.
        b: the other.
        start_step: the first action swapped is the ``(start_step + 1)``-th.
    """

    def __init__(self, env: gym.Env[Any, Any], a: int, b: int, start_step: int = 0) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, a=a, b=b, start_step=start_step)
        super().__init__(env, start_step)
        space = env.action_space
        if not isinstance(space, spaces.Discrete):
            raise ConfigError(f"SwapActions: needs a Discrete action space, not {space}")
        for name, value in (("a", a), ("b", b)):
            if isinstance(value, bool) or not isinstance(value, int | np.integer):
                raise ConfigError(f"SwapActions: {name}: expected an action index, got {value!r}")
            if not space.contains(np.int64(value)):
                raise ConfigError(f"SwapActions: {name}: {value} is not an action of {space}")
        if a == b:
            raise ConfigError(f"SwapActions: swapping action {a} with itself changes nothing")
        self.a, self.b = int(a), int(b)

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Reset the environment (a seeded reset restarts the fault's step count)."""
        self._restart(seed)
        return self.env.reset(seed=seed, options=options)

    def step(self, action: Any) -> StepResult:
        """Run ``action``, or the other one of the pair while the fault is on."""
        if self.active:
            action = self.swapped(action)
        # Counted once the step has run: an action the environment refuses is no step.
        result = self.env.step(action)
        self._steps += 1
        return result

    def swapped(self, action: Any) -> Any:
        """The action that runs for ``action`` while the fault is on."""
        if isinstance(action, int | np.integer):
            if action == self.a:
                return type(action)(self.b)
            if action == self.b:
                return type(action)(self.a)
        return action


def _turned(space: spaces.Box, turns: int, fixed_shape: bool) -> spaces.Box:
    # The space of the turned images; one shape for the whole run, so a quarter turn of a
    # non-square image has to start with the run.
    if turns % 2 == 1 and space.shape[0] != space.shape[1]:
        if not fixed_shape:
            raise ConfigError(
                f"RotateCamera: a quarter turn of a {space.shape[1]}×{space.shape[0]} image "
                "changes its shape, which a Box cannot do mid-run: use start_step=0"
            )
        return spaces.Box(
            low=np.rot90(space.low, k=turns).copy(),
            high=np.rot90(space.high, k=turns).copy(),
            dtype=space.dtype,
        )
    return space


def _widened(space: spaces.Dict) -> spaces.Dict:
    # Blob percepts of a turned camera: x and y each up to the larger side.
    out: dict[str, spaces.Space[Any]] = {}
    for name, sub in space.spaces.items():
        assert isinstance(sub, spaces.Dict)
        x, y = sub.spaces.get("x"), sub.spaces.get("y")
        if isinstance(x, spaces.Box) and isinstance(y, spaces.Box):
            side = np.maximum(x.high, y.high)
            box = spaces.Box(low=np.minimum(x.low, y.low), high=side, dtype=x.dtype)
            sub = spaces.Dict({**sub.spaces, "x": box, "y": box})
        out[str(name)] = sub
    return spaces.Dict(out)


class RotateCamera(_Fault):
    """The camera turned about its axis by ``degrees`` (90, 180 or 270; counter-clockwise).

    On an image observation (an ``H×W×C`` ``Box``, or a ``Dict`` with one under ``"image"``) the
    image is turned; a quarter turn of a non-square image must start at step 0, as the image's
    shape changes. On a :class:`CameraEnv` (the arena, :class:`~sbl.adapters.SceneAdapter`) the
    environment turns its camera image before it perceives, and its blob coordinates follow; it
    does so only in what is asked through this wrapper (``reset``, ``step``, ``scene_at``), so the
    environment beneath, used on its own, is unchanged.

    Args:
        env: the environment.
        degrees: 90, 180 or 270.
        start_step: the first observation turned is the one made after ``start_step`` steps.
    """

    def __init__(self, env: gym.Env[Any, Any], degrees: int, start_step: int = 0) -> None:
        gym.utils.RecordConstructorArgs.__init__(self, degrees=degrees, start_step=start_step)
        super().__init__(env, start_step)
        if isinstance(degrees, bool) or degrees not in (90, 180, 270):
            raise ConfigError(f"RotateCamera: degrees must be 90, 180 or 270, got {degrees!r}")
        self.degrees = int(degrees)
        self._turns = self.degrees // 90
        self._key: str | None = None
        self._hooked = False
        self._engaged = False
        space = env.observation_space
        if isinstance(space, spaces.Box) and len(space.shape) == 3:
            self.observation_space = _turned(space, self._turns, self.start_step == 0)
        elif (
            isinstance(space, spaces.Dict)
            and isinstance(image := space.spaces.get("image"), spaces.Box)
            and len(image.shape) == 3
        ):
            self._key = "image"
            turned = _turned(image, self._turns, self.start_step == 0)
            self.observation_space = spaces.Dict({**space.spaces, "image": turned})
        else:
            hook = _find(env, "add_image_transform")
            if hook is None:
                raise ConfigError(
                    "RotateCamera: needs image observations (an H×W×C Box, or a Dict with one "
                    f"under 'image') or a camera env, not {space}"
                )
            hook(self.transform)
            self._hooked = True
            if _is_percepts(space):
                assert isinstance(space, spaces.Dict)
                self.observation_space = _widened(space)

    def transform(self, image: NDArray[np.uint8], step: int) -> NDArray[np.uint8]:
        """The image seen after ``step`` steps: turned from ``start_step`` on.

        Handed to a camera env, it turns only what is asked through this wrapper.
        """
        if step < self.start_step or (self._hooked and not self._engaged):
            return image
        return np.ascontiguousarray(np.rot90(image, k=self._turns))

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Reset the environment (a seeded reset restarts the fault's step count)."""
        self._restart(seed)
        with self._through():
            observation, info = self.env.reset(seed=seed, options=options)
        return self._turn(observation), info

    def step(self, action: Any) -> StepResult:
        """Step the environment; the observation after it is turned while the fault is on."""
        with self._through():
            observation, reward, terminated, truncated, info = self.env.step(action)
        self._steps += 1
        return self._turn(observation), reward, terminated, truncated, info

    def scene_at(self, pose: Sequence[float], noise: bool = False, faults: bool = False) -> Scene:
        """The scene of the camera env beneath from ``pose``, its camera turned if ``faults``."""
        inner = _find(self.env, "scene_at")
        if inner is None:
            raise AttributeError(f"{self.env} has no scene_at")
        with self._through():
            scene: Scene = inner(pose, noise=noise, faults=faults)
        return scene

    @contextlib.contextmanager
    def _through(self) -> Iterator[None]:
        engaged, self._engaged = self._engaged, True
        try:
            yield
        finally:
            self._engaged = engaged

    def _turn(self, observation: Any) -> Any:
        if self._hooked:
            return observation
        if self._key is None:
            return self.transform(observation, self._steps)
        return {**observation, self._key: self.transform(observation[self._key], self._steps)}
