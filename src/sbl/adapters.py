"""Any Gymnasium environment with image observations, as a world the SBL agent can learn in.

:class:`SceneAdapter` wraps an environment whose observation is an ``H×W×3`` ``uint8`` image, or a
``Dict`` holding one under ``"image"`` (MiniGrid's), and perceives each image with the arena's own
perception: every pixel is classed to the nearest colour of a palette, and each colour's largest
4-connected region becomes a blob percept (``size`` in pixels, centroid ``x``, ``y``). The
palette is the user's, or found in the environment's own images (:func:`discover_palette`).
Scalar entries of a ``Dict`` observation (a ``Discrete`` or a one-value ``Box``, such as
MiniGrid's ``"direction"``) become sensor percepts.

The adapted environment is what the runner and the SBL agent need and nothing more: its
observation is a ``Dict`` of percepts (the arena's layout), ``info["scene"]`` holds the same
:class:`~sbl.percepts.Scene`, :attr:`SceneAdapter.action_names` names the actions, and the reward
passes through unchanged: any reward above 0 is the goal signal. An environment that misbehaves
is one :class:`~sbl.errors.EnvError` line naming it, the call and the step: it raises in
``reset()`` or ``step()``, speaks the old gym API (``step()`` of 4 values, ``reset()`` of the
observation alone), returns a reward that is not a finite number, or an observation outside its
own space (a float image, another size: never cast to black or mixed in). Without ``scene_at``,
``platform`` or a pose in ``info`` (the arena's extras for its oracle and its pictures) a run has
no shortest-path figure and no trace.

Why one module of about 490 lines: it has one job, another environment made into a world the
agent can learn in, and its parts are that job's steps in order: the palette (given, parsed from
``--palette``, or found by :func:`discover_palette`, the adapter's default), the action names, the
adapter, and :func:`make_env`, the ``--env``/``--wrapper`` entry point that builds what is
adapted. Split, each part would be a module that only :class:`SceneAdapter` uses.

>>> import numpy as np
>>> from gymnasium import spaces
>>> class Flag(gym.Env):
...     observation_space = spaces.Box(0, 255, (4, 6, 3), np.uint8)
...     action_space = spaces.Discrete(2)
...     def reset(self, *, seed=None, options=None):
...         image = np.zeros((4, 6, 3), np.uint8)
...         image[:, :2] = (255, 0, 0)
...         return image, {}
>>> env = SceneAdapter(Flag(), {"Red": (255, 0, 0), "Black": (0, 0, 0)}, min_pixels=1, scale=1)
>>> env.reset(seed=0)[1]["scene"]["Red"]
Blob(size=8.0, x=0.5, y=1.5)
>>> env.action_names
('0', '1')
"""

from __future__ import annotations

import copy
import difflib
import functools
import importlib
import importlib.util
import math
import re
from collections.abc import Mapping, Sequence
from typing import Any, Final, SupportsFloat

import gymnasium as gym
import numpy as np
from gymnasium import spaces
from numpy.typing import NDArray

from sbl.arena.config import NAMED_COLOURS as ARENA_COLOURS
from sbl.arena.config import percept_name
from sbl.arena.observation import scene_to_observation
from sbl.arena.perception import Perceiver
from sbl.arena.world import action_index
from sbl.errors import ConfigError, EnvError, SblError, SceneError
from sbl.io import shown
from sbl.percepts import Percept, Scene, Sensor
from sbl.wrappers import ImageTransform

__all__ = [
    "RGB",
    "SceneAdapter",
    "action_names_of",
    "camel_case",
    "colour_name",
    "count_colours",
    "discover_palette",
    "legend_of",
    "make_env",
    "minigrid_legend",
    "named_colours",
    "palette_from_counts",
    "parse_palette",
]

RGB = tuple[int, int, int]

#: The words of matplotlib's CSS4 colour names (``"darkslategrey"``), to write them as the arena
#: writes its percepts (``DarkSlateGrey``).
_WORDS: Final = (
    "alice almond antique aqua aquamarine azure beige bisque black blanched blue blush brick "
    "brown burly cadet chartreuse chiffon chocolate coral cornflower cornsilk cream crimson cyan "
    "dark deep dim dodger drab fire floral forest fuchsia gainsboro ghost gold goldenrod green "
    "grey honeydew hot indian indigo ivory khaki lace lavender lawn lemon light lime linen "
    "magenta maroon medium midnight mint misty moccasin navajo navy old olive orange orchid pale "
    "papaya peach peru pink plum powder puff purple rebecca red rose rosy royal saddle salmon "
    "sandy sea shell sienna silver sky slate smoke snow spring steel tan teal thistle tomato "
    "turquoise violet wheat whip white wood yellow"
)
_COLOUR_WORDS: Final = frozenset(_WORDS.split())


def camel_case(name: str) -> str:
    """A CSS4 colour name as a percept name: its words capitalised (``"darkslategrey"``).

    The split into words of :data:`_COLOUR_WORDS` with the fewest words; a name that does not
    split is capitalised whole.

    >>> camel_case("darkslategrey"), camel_case("lightgoldenrodyellow"), camel_case("tan")
    ('DarkSlateGrey', 'LightGoldenrodYellow', 'Tan')
    """
    best: list[list[str] | None] = [[]] + [None] * len(name)
    for end in range(1, len(name) + 1):
        for start in range(end):
            head = best[start]
            word = name[start:end]
            if head is not None and word in _COLOUR_WORDS:
                split = [*head, word]
                current = best[end]
                if current is None or len(split) < len(current):
                    best[end] = split
    words = best[len(name)]
    return "".join(w.capitalize() for w in words) if words else name.capitalize()


@functools.cache
def named_colours() -> tuple[tuple[str, RGB], ...]:
    """The colours a colour found in images may be named after, each with its percept name.

    The arena's own wall and floor colours first, as the arena names them (``Red`` is
    ``(220, 40, 40)``), then matplotlib's 148 CSS4 colours (``Red`` is ``(255, 0, 0)`` too),
    their ``gray`` spellings left out for the ``grey`` ones. A name may stand for two colours;
    among colours equally near, the first is taken (the arena's ``White``, not ``WhiteSmoke``,
    which is the same colour).
    """
    from matplotlib.colors import CSS4_COLORS

    own = [(percept_name(name), rgb) for name, rgb in ARENA_COLOURS.items()]
    css: list[tuple[str, RGB]] = []
    for name, text in sorted(CSS4_COLORS.items()):
        if "gray" not in name:
            css.append((camel_case(name), _rgb(text, "CSS4_COLORS")))
    arena_names = {name for name, _ in own}
    css.sort(key=lambda item: item[0] not in arena_names)  # Cyan before Aqua, the same colour
    return (*own, *css)


def _rgb(raw: object, where: str) -> RGB:
    if isinstance(raw, str):
        text = raw.strip().removeprefix("#")
        if not re.fullmatch(r"[0-9a-fA-F]{6}", text):
            raise ConfigError(f"{where}: expected a colour as #rrggbb, got {raw!r}")
        return (int(text[0:2], 16), int(text[2:4], 16), int(text[4:6], 16))
    if isinstance(raw, Sequence) and len(raw) == 3:
        values = list(raw)
        if all(isinstance(v, int | np.integer) and not isinstance(v, bool) for v in values) and all(
            0 <= int(v) <= 255 for v in values
        ):
            return (int(values[0]), int(values[1]), int(values[2]))
    raise ConfigError(f"{where}: expected a colour as (r, g, b) in 0..255 or #rrggbb, got {raw!r}")


def parse_palette(text: str) -> dict[str, RGB]:
    """A palette from ``NAME=#rrggbb`` items separated by commas (``sbl run --palette``).

    >>> parse_palette("Goal=#00ff00, Wall=#646464")
    {'Goal': (0, 255, 0), 'Wall': (100, 100, 100)}
    """
    palette: dict[str, RGB] = {}
    for part in (p.strip() for p in text.split(",")):
        name, eq, colour = (s.strip() for s in part.partition("="))
        if not eq or not name or "(" in name or "," in name:
            raise ConfigError(f"palette: {part!r}: expected NAME=#rrggbb")
        if name in palette:
            raise ConfigError(f"palette: {name!r} is named twice")
        palette[name] = _rgb(colour, f"palette: {name!r}")
    return palette


def colour_name(rgb: RGB, taken: Sequence[str] = ()) -> str:
    """A percept name for a colour: the name of the nearest of :func:`named_colours`.

    A name in ``taken`` (another class's) gets the first free suffix, ``-2``, ``-3``...

    >>> colour_name((220, 40, 40)), colour_name((250, 5, 0)), colour_name((2, 5, 0))
    ('Red', 'Red', 'Black')
    >>> colour_name((250, 5, 0), taken=["Red"]), colour_name((100, 100, 100))
    ('Red-2', 'DimGrey')
    """
    name = min(named_colours(), key=lambda item: math.dist(item[1], rgb))[0]
    free, number = name, 1
    while free in taken:
        number += 1
        free = f"{name}-{number}"
    return free


#: A name for a colour of an environment's images, or None to fall back on :func:`colour_name`.
Legend = Mapping[RGB, str]


def minigrid_legend(codes: Sequence[RGB]) -> dict[RGB, str] | None:
    """Names for MiniGrid's grid codes ``(object, colour, state)`` from MiniGrid's own tables.

    Each code is named by its object (``Goal``, ``Wall``, ``Empty``, ``Unseen``, ``Lava``...);
    objects that come in colours (``key``, ``ball``, ``box``, ``door``) also by their colour, a
    door by its state too (``YellowDoorLocked``); where two codes would share a name, the colour
    tells them apart. Names are capitalised as the arena's percepts are (``Red``): they sort
    before sensors such as MiniGrid's ``direction``, as the colour names did, and the learner
    meets a scene's percepts in that order. None when a code is not one of MiniGrid's (an RGB
    rendering of it, say) or MiniGrid is not installed.

    >>> legend = minigrid_legend([(8, 1, 0), (2, 5, 0), (1, 0, 0), (0, 0, 0), (4, 4, 2)])
    >>> list(legend.values())
    ['Goal', 'Wall', 'Empty', 'Unseen', 'YellowDoorLocked']
    >>> minigrid_legend([(200, 10, 10)]) is None
    True
    """
    try:
        from minigrid.core.constants import IDX_TO_COLOR, IDX_TO_OBJECT, STATE_TO_IDX
    except ImportError:
        return None
    states = {index: name for name, index in STATE_TO_IDX.items()}
    if not codes or not all(
        o in IDX_TO_OBJECT and c in IDX_TO_COLOR and s < 256 for o, c, s in codes
    ):
        return None
    names: dict[RGB, str] = {}
    for code in codes:
        thing = IDX_TO_OBJECT[code[0]].capitalize()
        colour, state = IDX_TO_COLOR[code[1]].capitalize(), code[2]
        if thing in ("Key", "Ball", "Box"):
            names[code] = f"{colour}{thing}"
        elif thing == "Door":
            names[code] = f"{colour}Door{str(states.get(state, state)).capitalize()}"
        else:
            names[code] = thing
    for code, name in list(names.items()):
        if sum(n == name for n in names.values()) > 1:
            names[code] = f"{IDX_TO_COLOR[code[1]].capitalize()}{name}"
    for code, name in list(names.items()):  # the same object and colour, another state
        if sum(n == name for n in names.values()) > 1:
            names[code] = f"{name}{code[2]}"
    return names


def legend_of(env: gym.Env[Any, Any], codes: Sequence[RGB]) -> dict[RGB, str]:
    """The names the environment gives the colours ``codes`` of its images, where it gives any.

    An environment may carry its own legend, ``percept_legend`` (``"#rrggbb"`` or ``(r, g, b)``
    -> name), on itself or a wrapper; MiniGrid's grid codes are named from MiniGrid's tables
    (:func:`minigrid_legend`). Colours it does not name are named by :func:`colour_name`.
    """
    try:
        own = env.get_wrapper_attr("percept_legend")
    except AttributeError:
        own = None
    if isinstance(own, Mapping):
        return {_rgb(colour, "percept_legend"): str(name) for colour, name in own.items()}
    if type(env.unwrapped).__module__.split(".")[0] == "minigrid":
        return minigrid_legend(codes) or {}
    return {}


def _image_of(
    observation: Any, key: str, space: spaces.Box, env: str, when: str
) -> NDArray[np.uint8]:
    # The observation's image, exactly as its space says it is (EnvError naming env and when).
    if isinstance(observation, Mapping):
        if key not in observation:
            raise EnvError(f"{env}: the observation of {when} has no {key!r}")
        observation = observation[key]
    image = observation
    dtype, shape = getattr(image, "dtype", None), getattr(image, "shape", None)
    if dtype != space.dtype or shape != space.shape:
        what = f"a {dtype} image of {shape}" if shape is not None else type(image).__name__
        raise EnvError(
            f"{env}: the observation of {when} is {what}, outside its observation space {space}"
        )
    return np.asarray(image)


def env_name(env: gym.Env[Any, Any]) -> str:
    """How messages name an environment: by its registered id, else by its class."""
    spec = getattr(env, "spec", None)
    if spec is not None and getattr(spec, "id", None):
        return f"the environment {shown(str(spec.id))}"
    return f"the environment {type(env.unwrapped).__name__}"


def _exception(exc: Exception) -> str:
    # An exception as one line: its type and (at most 300 characters of) its message.
    text = shown(str(exc))
    text = text if len(text) <= 300 else text[:297] + "..."
    return type(exc).__name__ + (f": {text}" if text else "")


def _raised(env: str, call: str, exc: Exception) -> EnvError:
    return EnvError(f"{env}: {call} raised {_exception(exc)}")


def checked_reset(env: gym.Env[Any, Any], name: str, **kwargs: Any) -> tuple[Any, dict[str, Any]]:
    """``env.reset(**kwargs)`` as Gymnasium promises it, or an :class:`EnvError` naming ``name``.

    Raises:
        EnvError: ``reset()`` raised (anything but an :class:`SblError` or a ``MemoryError``),
            or returned something other than ``(observation, info)`` with ``info`` a dict.
    """
    try:
        result: Any = env.reset(**kwargs)
    except (SblError, MemoryError):
        raise
    except Exception as exc:
        raise _raised(name, "reset()", exc) from exc
    if not (isinstance(result, tuple) and len(result) == 2 and isinstance(result[1], dict)):
        raise EnvError(
            f"{name}: reset() returned {_shape_of(result)}, not Gymnasium's (observation, info): "
            "the old gym API? Wrap it for Gymnasium (shimmy's GymV21CompatibilityV0)"
        )
    return result


def checked_step(
    env: gym.Env[Any, Any], name: str, action: Any, when: str
) -> tuple[Any, float, bool, bool, dict[str, Any]]:
    """``env.step(action)`` as Gymnasium promises it, or an :class:`EnvError` naming it and when.

    Raises:
        EnvError: ``step()`` raised (anything but an :class:`SblError` or a ``MemoryError``),
            returned other than 5 values (the old gym API has 4), a reward that is not a finite
            number (NaN, a string), or an ``info`` that is not a dict.
    """
    try:
        result: Any = env.step(action)
    except (SblError, MemoryError):
        raise
    except Exception as exc:
        raise _raised(name, f"at {when}, step()", exc) from exc
    if not (isinstance(result, tuple) and len(result) == 5):
        old = " (the old gym API's observation, reward, done, info?)" if _len(result) == 4 else ""
        raise EnvError(
            f"{name}: at {when}, step() returned {_shape_of(result)}{old}, not Gymnasium's "
            "observation, reward, terminated, truncated, info"
        )
    observation, reward, terminated, truncated, info = result
    number = isinstance(reward, int | float | np.integer | np.floating) and not isinstance(
        reward, bool | np.bool_
    )
    if not number or not math.isfinite(float(reward)):
        raise EnvError(
            f"{name}: at {when}, step() returned the reward {shown(repr(reward))[:60]}: a finite "
            "number is the goal signal"
        )
    if not isinstance(info, dict):
        raise EnvError(f"{name}: at {when}, step() returned an info that is no dict")
    return observation, float(reward), bool(terminated), bool(truncated), info


def _len(value: Any) -> int | None:
    return len(value) if isinstance(value, tuple) else None


def _shape_of(value: Any) -> str:
    size = _len(value)
    return f"{size} values" if size is not None else f"one {type(value).__name__}"


def _image_space(space: spaces.Space[Any], key: str) -> spaces.Box:
    image = space.spaces.get(key) if isinstance(space, spaces.Dict) else space
    if not (
        isinstance(image, spaces.Box)
        and len(image.shape) == 3
        and image.shape[2] == 3
        and image.dtype == np.uint8
    ):
        raise ConfigError(
            "the environment's observation must be an H×W×3 uint8 image, or a Dict with one "
            f"under {key!r}; it is {space}"
        )
    return image


def _probe(env: gym.Env[Any, Any]) -> gym.Env[Any, Any]:
    # A copy to look through, so that looking leaves the environment as it was.
    if env.spec is not None:
        try:
            return gym.make(env.spec)
        except (gym.error.Error, ValueError, TypeError):
            pass  # a wrapper that cannot be made again from the spec
    try:
        copied: gym.Env[Any, Any] = copy.deepcopy(env)
    except Exception:  # anything that cannot be copied is looked at itself
        return env
    return copied


def discover_palette(
    env: gym.Env[Any, Any],
    *,
    steps: int = 300,
    seed: int = 0,
    image_key: str = "image",
    max_colours: int = 8,
    min_share: float = 0.002,
    min_distance: float = 40.0,
) -> dict[str, RGB]:
    """The colour classes of an environment's images: its own palette, found by looking.

    Random actions (from a generator of ``seed``) are run for ``steps`` steps on a copy of the
    environment: one made again from its ``spec``, else a deep copy (else ``env`` itself, which is
    then left mid-episode: reset it with a seed before use). Images of at most ``max_colours``
    distinct values (flat colours, or grid codes such as MiniGrid's) give every value a class.
    Otherwise colours are taken most frequent first, each covering at least ``min_share`` of all
    pixels seen and at least ``min_distance`` (RGB) away from every colour already taken, so that
    anti-aliased edges go to their neighbours. Names come from the environment's own legend
    (:func:`legend_of`: MiniGrid's objects are ``Goal``, ``Wall``...), else :func:`colour_name`.

    Raises:
        ConfigError: the observations are not images.
        EnvError: the environment misbehaves (see :func:`checked_step`) or an image is outside
            its observation space.
    """
    space = _image_space(env.observation_space, image_key)
    probe = _probe(env)
    name = env_name(env)
    rng = np.random.default_rng(seed)
    counts: dict[int, int] = {}

    def look(observation: Any, when: str) -> None:
        count_colours(_image_of(observation, image_key, space, name, when), counts)

    try:
        probe.action_space.seed(int(rng.integers(2**31)))
        observation, _ = checked_reset(probe, name, seed=int(rng.integers(2**31)))
        look(observation, "reset (finding the palette)")
        for k in range(steps):
            when = f"step {k + 1} (finding the palette)"
            observation, _, terminated, truncated, _ = checked_step(
                probe, name, probe.action_space.sample(), when
            )
            look(observation, when)
            if terminated or truncated:
                observation, _ = checked_reset(probe, name)
                look(observation, "reset (finding the palette)")
    finally:
        if probe is not env:
            probe.close()
    return palette_from_counts(
        counts,
        max_colours=max_colours,
        min_share=min_share,
        min_distance=min_distance,
        env=env,
    )


def count_colours(image: NDArray[np.uint8], counts: dict[int, int]) -> None:
    """Add the pixels of each colour of an ``H×W×3`` image to ``counts`` (by ``0xRRGGBB``)."""
    pixels = np.asarray(image).reshape(-1, 3).astype(np.int64)
    codes = (pixels[:, 0] << 16) | (pixels[:, 1] << 8) | pixels[:, 2]
    found, found_counts = np.unique(codes, return_counts=True)
    for code, number in zip(found.tolist(), found_counts.tolist(), strict=True):
        counts[code] = counts.get(code, 0) + number


def palette_from_counts(
    counts: Mapping[int, int],
    *,
    max_colours: int = 8,
    min_share: float = 0.002,
    min_distance: float = 40.0,
    env: gym.Env[Any, Any] | None = None,
) -> dict[str, RGB]:
    """The colour classes of images whose colours :func:`count_colours` counted.

    The choice of :func:`discover_palette`, whose parameters these are; ``env``, where given,
    names the colours from its own legend (:func:`legend_of`).
    """
    total = sum(counts.values())
    few = len(counts) <= max_colours
    chosen: list[RGB] = []
    for code, number in sorted(counts.items(), key=lambda item: (-item[1], item[0])):
        if not few and (number < min_share * total or len(chosen) >= max_colours):
            break
        rgb = ((code >> 16) & 255, (code >> 8) & 255, code & 255)
        if few or all(math.dist(rgb, other) >= min_distance for other in chosen):
            chosen.append(rgb)
    legend = {} if env is None else legend_of(env, chosen)
    palette: dict[str, RGB] = {}
    for rgb in chosen:
        name = legend.get(rgb)
        palette[name if name and name not in palette else colour_name(rgb, list(palette))] = rgb
    return palette


def action_names_of(env: gym.Env[Any, Any]) -> tuple[str, ...]:
    """The names of a ``Discrete`` action space's actions, as the environment calls them.

    MiniGrid's ``actions`` enum and Atari's ``get_action_meanings()`` give names; otherwise an
    action is called by its number.
    """
    space = env.action_space
    if not isinstance(space, spaces.Discrete):
        raise ConfigError(f"the SBL agent needs a Discrete action space, not {space}")
    n, start = int(space.n), int(space.start)
    base = env.unwrapped
    enum = getattr(base, "actions", None)
    if enum is not None and hasattr(enum, "__members__"):
        members = {int(member.value): name for name, member in enum.__members__.items()}
        if all(start + i in members for i in range(n)):
            return tuple(members[start + i].lower() for i in range(n))
    meanings = getattr(base, "get_action_meanings", None)
    if callable(meanings):
        names = [str(name).lower() for name in meanings()]
        if len(names) == n and len(set(names)) == n:
            return tuple(names)
    return tuple(str(start + i) for i in range(n))


class SceneAdapter(gym.Wrapper[Any, Any, Any, Any], gym.utils.RecordConstructorArgs):
    """An environment with image observations as a world of percepts for the SBL agent.

    See the module docstring for what it perceives and what it offers. It is a camera env
    (:class:`sbl.wrappers.CameraEnv`): a :class:`~sbl.wrappers.RotateCamera` above it turns the
    image before it is perceived.

    Args:
        env: the environment: an ``H×W×3`` ``uint8`` image observation, or a ``Dict`` with one
            under ``image_key``; a ``Discrete`` action space.
        palette: colour classes, percept name → ``(r, g, b)`` or ``"#rrggbb"``; ``None`` finds
            them in the environment's images (:func:`discover_palette`, seeded with 0).
        actions: the actions to offer the agent, by name (see :func:`action_names_of`) or index,
            in order; ``None`` offers them all.
        min_pixels: a colour region smaller than this is a speck, not a percept.
        scale: each pixel becomes a ``scale × scale`` block before perception; ``None`` picks the
            smallest whole scale that makes the image at least 48 pixels on its shorter side, so
            that small images (MiniGrid's 7×7 grid codes) move blobs by whole pixels, as the
            learner's dead-bands (in pixels) expect.
        image_key: the image's key in a ``Dict`` observation.
        sensors: keys of a ``Dict`` observation read as sensor percepts; ``None`` takes every
            ``Discrete`` and one-value ``Box`` entry.
    """

    def __init__(
        self,
        env: gym.Env[Any, Any],
        palette: Mapping[str, RGB | str | Sequence[int]] | None = None,
        *,
        actions: Sequence[str | int] | None = None,
        min_pixels: int = 4,
        scale: int | None = None,
        image_key: str = "image",
        sensors: Sequence[str] | None = None,
    ) -> None:
        gym.utils.RecordConstructorArgs.__init__(
            self,
            palette=None if palette is None else dict(palette),
            actions=None if actions is None else list(actions),
            min_pixels=min_pixels,
            scale=scale,
            image_key=image_key,
            sensors=None if sensors is None else list(sensors),
        )
        super().__init__(env)
        image_space = _image_space(env.observation_space, image_key)
        self.image_key = image_key
        self._image_space = image_space
        #: How messages name the environment (:func:`env_name`).
        self.env_name = env_name(env)
        found = discover_palette(env, image_key=image_key) if palette is None else palette
        if not found:
            raise ConfigError("palette: no colour classes (give some with palette=)")
        #: The colour classes: percept name → RGB.
        self.palette: dict[str, RGB] = {
            str(name): _rgb(colour, f"palette: {name!r}") for name, colour in found.items()
        }
        height, width = int(image_space.shape[0]), int(image_space.shape[1])
        if scale is None:
            scale = max(1, math.ceil(48 / min(height, width)))
        if isinstance(scale, bool) or not isinstance(scale, int) or scale < 1:
            raise ConfigError(f"scale: expected a whole number >= 1, got {scale!r}")
        self.scale = scale
        if isinstance(min_pixels, bool) or not isinstance(min_pixels, int) or min_pixels < 1:
            raise ConfigError(f"min_pixels: expected a whole number >= 1, got {min_pixels!r}")
        names = tuple(self.palette)
        self._perceiver = Perceiver(
            np.array([self.palette[name] for name in names], dtype=np.uint8), names, min_pixels
        )
        # Sensors: scalar entries of a Dict observation.
        self._sensors: dict[str, spaces.Space[Any]] = {}
        if isinstance(env.observation_space, spaces.Dict):
            for key, sub in env.observation_space.spaces.items():
                wanted = sensors is None or key in sensors
                scalar = isinstance(sub, spaces.Discrete) or (
                    isinstance(sub, spaces.Box) and int(np.prod(sub.shape)) == 1
                )
                if key != image_key and wanted and scalar:
                    self._sensors[str(key)] = sub
        missing = sorted(set(sensors or ()) - set(self._sensors))
        if missing:
            raise ConfigError(f"sensors: {missing[0]!r} is no scalar entry of the observation")
        clash = sorted(set(self._sensors) & set(self.palette))
        if clash:
            raise ConfigError(f"palette: {clash[0]!r} is also the name of a sensor")
        # Actions: a subset of the environment's, in the given order.
        all_names = action_names_of(env)
        start = int(env.action_space.start)  # type: ignore[attr-defined]
        chosen: list[int] = []
        for item in actions if actions is not None else range(start, start + len(all_names)):
            if isinstance(item, str):
                if item not in all_names:
                    raise ConfigError(
                        f"actions: unknown action {item!r} (known: {', '.join(all_names)})"
                    )
                chosen.append(start + all_names.index(item))
            elif isinstance(item, int) and not isinstance(item, bool):
                if not start <= item < start + len(all_names):
                    raise ConfigError(f"actions: {item} is not an action of {env.action_space}")
                chosen.append(item)
            else:
                raise ConfigError(f"actions: expected names or indices, got {item!r}")
        if not chosen or len(set(chosen)) != len(chosen):
            raise ConfigError("actions: expected at least one action, each once")
        self._actions = tuple(chosen)
        #: The offered actions' names, index by index.
        self.action_names: tuple[str, ...] = tuple(all_names[i - start] for i in chosen)
        self.action_space = spaces.Discrete(len(chosen))
        self._space = self._percept_space(height * scale, width * scale)
        self.observation_space = self._space
        self._transforms: list[ImageTransform] = []
        self._steps = 0
        self._image: NDArray[np.uint8] | None = None

    def _percept_space(self, height: int, width: int) -> spaces.Dict:
        def box(low: float, high: float) -> spaces.Box:
            return spaces.Box(low=low, high=high, shape=(1,), dtype=np.float64)

        blob = spaces.Dict(
            {
                "present": spaces.Discrete(2),
                "size": box(0.0, float(height * width)),
                "x": box(0.0, float(width)),
                "y": box(0.0, float(height)),
            }
        )
        percepts: dict[str, spaces.Space[Any]] = dict.fromkeys(self.palette, blob)
        for key, sub in self._sensors.items():
            low, high = _bounds(sub)
            percepts[key] = spaces.Dict({"present": spaces.Discrete(2), "value": box(low, high)})
        return spaces.Dict(percepts)

    # -- the Gymnasium API -----------------------------------------------------------------------

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        """Reset the environment and perceive its first image."""
        if seed is not None:
            self._steps = 0
        observation, info = checked_reset(self.env, self.env_name, seed=seed, options=options)
        return self._perceive(observation, info, "reset")

    def step(
        self, action: int | np.integer[Any] | NDArray[np.integer[Any]]
    ) -> tuple[dict[str, Any], SupportsFloat, bool, bool, dict[str, Any]]:
        """Run the offered action ``action`` (an index into :attr:`action_names`).

        Raises:
            ConfigError: ``action`` is not an index (a float, a ``bool``, a string) or is out
                of range.
            EnvError: the environment misbehaved (see :func:`checked_step`) or its image is
                outside its observation space.
        """
        index = action_index(action, len(self._actions))
        when = f"step {self._steps + 1}"
        observation, reward, terminated, truncated, info = checked_step(
            self.env, self.env_name, self._actions[index], when
        )
        self._steps += 1
        percepts, info = self._perceive(observation, info, when)
        return percepts, reward, terminated, truncated, info

    def close(self) -> None:
        """Close the environment.

        Raises:
            EnvError: its ``close()`` raised.
        """
        try:
            self.env.close()
        except (SblError, MemoryError):
            raise
        except Exception as exc:
            raise _raised(self.env_name, "close()", exc) from exc

    # -- beyond the Gymnasium API ----------------------------------------------------------------

    def add_image_transform(self, transform: ImageTransform) -> None:
        """Apply ``transform`` to every image before perception (a turned camera)."""
        self._transforms.append(transform)

    def camera_image(self) -> NDArray[np.uint8]:
        """A copy of the last image perceived (scaled and transformed).

        Raises:
            SceneError: there is none yet (``reset`` first).
        """
        if self._image is None:
            raise SceneError("camera_image: there is no image yet: reset() first")
        return self._image.copy()

    # -- inside ----------------------------------------------------------------------------------

    def _perceive(
        self, observation: Any, info: dict[str, Any], when: str
    ) -> tuple[dict[str, Any], dict[str, Any]]:
        image = _image_of(observation, self.image_key, self._image_space, self.env_name, when)
        if self.scale > 1:
            image = np.repeat(np.repeat(image, self.scale, axis=0), self.scale, axis=1)
        for transform in self._transforms:
            image = transform(image, self._steps)
        self._image = image
        percepts: dict[str, Percept] = dict(self._perceiver.perceive(image))
        for key, sub in self._sensors.items():
            if key not in observation:
                raise EnvError(f"{self.env_name}: the observation of {when} has no {key!r}")
            try:
                value = float(np.asarray(observation[key]).reshape(-1)[0])
                percepts[key] = Sensor(value)
            except (SceneError, TypeError, ValueError, IndexError) as exc:
                raise EnvError(
                    f"{self.env_name}: the observation of {when}: {key!r}: {shown(str(exc))}"
                ) from None
            low, high = _bounds(sub)
            if not low <= value <= high:
                raise EnvError(
                    f"{self.env_name}: the observation of {when}: {key!r} is {value!r}, outside "
                    f"its observation space {sub}"
                )
        scene = Scene(percepts)
        return scene_to_observation(scene, self._space), {**info, "scene": scene}


def _bounds(space: spaces.Space[Any]) -> tuple[float, float]:
    # The least and the greatest value of a sensor's space (a Discrete, or a one-value Box).
    if isinstance(space, spaces.Discrete):
        return float(space.start), float(space.start + space.n - 1)
    assert isinstance(space, spaces.Box)
    return float(np.min(space.low)), float(np.max(space.high))


def make_env(env_id: str, *, wrappers: Sequence[str] = (), **kwargs: Any) -> gym.Env[Any, Any]:
    """``gymnasium.make(env_id)``, importing the package that registers the id if need be.

    An id that is not registered yet is tried again after importing the module its first part
    names in lower case (``MiniGrid-Empty-6x6-v0``: ``minigrid``; ``ALE/Pong-v5``: ``ale_py``);
    ``module:Id`` names the module outright, as in ``gymnasium.make``. ``wrappers`` are entry
    points (``module:Class``) of wrappers applied in order, such as
    ``minigrid.wrappers:RGBImgPartialObsWrapper``.

    Raises:
        ConfigError: the id is not found, a module it needs (its package, ``module:Id``'s
            module, the entry point it is registered with, or what they import) is missing, or
            a wrapper cannot be loaded; one line, with the install command where one is known
            (:data:`INSTALL`).
    """
    module, colon, name = env_id.partition(":")
    if colon and (not module or not name or ":" in name):
        raise ConfigError(f"--env {env_id}: expected ID or PACKAGE:ID")
    try:
        if colon:
            _import(module)
        env = _make(env_id, **kwargs)
    except gym.error.Error as exc:
        raise ConfigError(f"--env {env_id}: {exc}") from None
    except _MissingModuleError as exc:
        raise ConfigError(f"--env {env_id}: {exc}") from None
    except ImportError as exc:
        # A module a registered id's entry point names, or one that module imports.
        raise ConfigError(f"--env {env_id}: {_import_failed(None, exc)}") from None
    except (SblError, MemoryError):
        raise
    except Exception as exc:  # the environment's own constructor failed
        raise ConfigError(f"--env {env_id}: making it raised {_exception(exc)}") from exc
    for entry_point in wrappers:
        module, colon, name = entry_point.partition(":")
        if not colon or not module or not name:
            raise ConfigError(f"--wrapper {entry_point}: expected module:Class")
        try:
            wrapper = getattr(_import(module), name)
        except _MissingModuleError as exc:
            raise ConfigError(f"--wrapper {entry_point}: {exc}") from None
        except (ImportError, AttributeError, ValueError, TypeError) as exc:
            # TypeError: import_module refuses a relative name such as ".x" (no package).
            raise ConfigError(f"--wrapper {entry_point}: cannot load it ({exc})") from None
        if not (isinstance(wrapper, type) and issubclass(wrapper, gym.Wrapper)):
            raise ConfigError(
                f"--wrapper {entry_point}: is {_kind(wrapper)}, not a Gymnasium Wrapper class"
            )
        try:
            env = wrapper(env)
        except (SblError, MemoryError):
            raise
        except TypeError as exc:
            raise ConfigError(
                f"--wrapper {entry_point}: cannot wrap {env_id} with it alone ({shown(str(exc))}); "
                "--wrapper takes wrappers that need no arguments"
            ) from exc
        except Exception as exc:
            raise ConfigError(
                f"--wrapper {entry_point}: wrapping {env_id} raised {_exception(exc)}"
            ) from exc
    return env


def _kind(thing: object) -> str:
    if isinstance(thing, type):
        return f"the class {thing.__name__}"
    return f"a {type(thing).__name__}"


#: How to install the packages of environments ``sbl run --env`` knows by name.
INSTALL: Final[dict[str, str]] = {
    "minigrid": 'pip install "sbl[minigrid]", or pip install -e ".[minigrid]" in a clone',
    "ale_py": "pip install ale-py",
}

#: The module that registers the ids of a first part other than the module's own name.
_REGISTERED_BY: Final[dict[str, str]] = {"ale": "ale_py"}


class _MissingModuleError(ImportError):
    """A module could not be imported; the message says which, and how to install it."""


def _import_failed(wanted: str | None, exc: ImportError) -> str:
    # One line: the module missing (the one wanted, or one it imports) and how to install it.
    missing = exc.name or ""
    top = missing.split(".")[0]
    wanted_top = (wanted or top).split(".")[0]
    hint = INSTALL.get(wanted_top) or INSTALL.get(top)
    how = f"install it ({hint})" if hint else _unknown_package(top or wanted_top)
    if not missing:
        return f"cannot import {wanted!r} ({exc}): {how}"
    if wanted is None or top == wanted_top:
        return f"there is no module {missing!r}: {how}"
    return f"importing {wanted!r} failed, it needs the module {missing!r}: {how}"


def _close_package(name: str) -> str | None:
    # A package sbl does not know may be a typo of one it does: never advise installing a typo.
    close = difflib.get_close_matches(name.lower(), INSTALL, n=1, cutoff=0.75)
    if not close:
        return None
    try:
        installed = importlib.util.find_spec(close[0]) is not None
    except (ImportError, ValueError):  # a module that cannot even be looked up is not there
        installed = False
    if installed:
        return f"did you mean {close[0]!r}? (it is installed)"
    return f"did you mean {close[0]!r}? ({INSTALL[close[0]]})"


def _unknown_package(name: str) -> str:
    return _close_package(name) or "check the name, or install the package that provides it"


def _import(module: str) -> Any:
    # importlib.import_module, a missing module (or one it needs) a _MissingModuleError.
    try:
        return importlib.import_module(module)
    except ImportError as exc:
        raise _MissingModuleError(_import_failed(module, exc)) from None


def _make(env_id: str, **kwargs: Any) -> gym.Env[Any, Any]:
    try:
        return gym.make(env_id, **kwargs)
    except (gym.error.NameNotFound, gym.error.NamespaceNotFound):
        first = re.split(r"[-/:]", env_id, maxsplit=1)[0].lower()
        module = _REGISTERED_BY.get(first, first)
        if ":" in env_id or not module.isidentifier():
            raise
        try:
            importlib.import_module(module)
        except ImportError as exc:
            if (exc.name or module).split(".")[0] != module:
                # The package is there but cannot be imported: what it lacks is the news.
                raise _MissingModuleError(_import_failed(module, exc)) from None
            hint = INSTALL.get(module)
            close = _close_package(module)
            install = (
                f"install it ({hint}), or name"
                if hint
                else (f"{close}, or name" if close else "name")
            )
            raise gym.error.NameNotFound(
                f"{env_id!r} is not registered, and there is no package {module!r} to register "
                f"it: {install} the package that registers it as PACKAGE:ID"
            ) from None
        return gym.make(env_id, **kwargs)
