"""Start poses and platform places: every start a run draws comes from here.

A robot started facing the platform reaches it by driving straight ahead, which measures nothing.
These helpers draw, from a caller's generator, places away from the walls and start poses whose
heading points at least ``min_angle_deg`` away from every platform given, and at least
``min_distance`` metres from each of them, so that a hidden goal has to be found or remembered
(:func:`start_pose`, the same test with the caller's margins and order: :func:`draw_pose`), or
poses anywhere (:func:`random_pose`, the later starts of ``sbl run`` with a visible goal).

>>> import numpy as np
>>> from sbl.arena.config import ArenaConfig
>>> config = ArenaConfig()
>>> rng = np.random.default_rng(0)
>>> x, y, heading = start_pose(config, rng, [(1.5, 1.5)])
>>> facing_angle((x, y, heading), (1.5, 1.5)) > math.radians(30)
True
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from sbl.arena.config import ArenaConfig
from sbl.errors import ConfigError

__all__ = ["draw_pose", "facing_angle", "platform_places", "random_pose", "start_pose"]

_TRIES = 10_000


def facing_angle(pose: Sequence[float], target: Sequence[float]) -> float:
    """The angle (radians, 0..π) between the pose's heading and the direction to ``target``."""
    x, y, heading = pose
    bearing = math.atan2(target[1] - y, target[0] - x)
    return abs((bearing - heading + math.pi) % (2 * math.pi) - math.pi)


def _margin(config: ArenaConfig) -> float:
    return 2.0 * config.robot.radius


def _check_room(size: float, margin: float, what: str) -> None:
    # Places are drawn from [margin, size - margin]: it must not be empty.
    if not margin <= size - margin:
        raise ConfigError(
            f"{what} fits {margin:g} m off the walls of a {size:g} m arena (robot.radius, "
            "platform.radius)"
        )


def draw_pose(
    rng: np.random.Generator,
    *,
    size: float,
    margin: float,
    platforms: Sequence[Sequence[float]],
    min_distance: float,
    min_angle_deg: float,
    place_first: bool = False,
) -> tuple[float, float, float]:
    """A pose ``(x, y, heading_rad)`` ``margin`` inside the walls of a ``size`` m arena.

    Drawn by rejection: the place uniform in the square, the heading uniform, until the pose is
    at least ``min_distance`` metres from every one of ``platforms`` and faces none of them
    within ``min_angle_deg``. ``place_first`` redraws a place too near a platform before drawing
    its heading (the training experiment's order, kept so that its starts stay the same);
    otherwise a whole pose is drawn, then tested.

    Raises:
        ConfigError: no such pose exists in this arena (it is too small for the platforms).
    """
    _check_room(size, margin, "no start pose")
    limit = math.radians(min_angle_deg)
    for _ in range(_TRIES):
        x, y = (float(v) for v in rng.uniform(margin, size - margin, size=2))
        if place_first and not all(
            math.hypot(x - p[0], y - p[1]) >= min_distance for p in platforms
        ):
            continue
        heading = float(rng.uniform(0.0, 2.0 * math.pi))
        if all(
            math.hypot(x - p[0], y - p[1]) >= min_distance
            and facing_angle((x, y, heading), p) > limit
            for p in platforms
        ):
            return x, y, heading
    raise ConfigError(
        f"no start pose {min_distance:.2f} m from the platforms fits in a {size} m arena"
    )


def start_pose(
    config: ArenaConfig,
    rng: np.random.Generator,
    platforms: Sequence[Sequence[float]],
    *,
    min_angle_deg: float = 30.0,
    min_distance: float | None = None,
) -> tuple[float, float, float]:
    """A pose ``(x, y, heading_rad)`` facing none of ``platforms`` within ``min_angle_deg``.

    ``min_distance`` defaults to a quarter of the arena's side; the pose keeps twice the robot's
    radius off the walls (see :func:`draw_pose`).

    Raises:
        ConfigError: no such pose exists in this arena (it is too small for the platforms).
    """
    size = config.arena.size
    return draw_pose(
        rng,
        size=size,
        margin=_margin(config),
        platforms=platforms,
        min_distance=size / 4.0 if min_distance is None else min_distance,
        min_angle_deg=min_angle_deg,
    )


def random_pose(config: ArenaConfig, rng: np.random.Generator) -> tuple[float, float, float]:
    """A pose ``(x, y, heading_rad)`` anywhere twice the robot's radius off the walls.

    Raises:
        ConfigError: the arena is too small for the robot.
    """
    return start_pose(config, rng, ())


def platform_places(
    config: ArenaConfig, rng: np.random.Generator, count: int, *, min_apart: float | None = None
) -> list[tuple[float, float]]:
    """``count`` platform centres clear of the walls and ``min_apart`` metres apart.

    ``min_apart`` defaults to a third of the arena's side, so that a moved platform is somewhere
    else.

    Raises:
        ConfigError: the platforms do not fit in this arena.
    """
    size = config.arena.size
    radius = config.platform_radius
    margin = _margin(config) + radius
    apart = size / 3.0 if min_apart is None else min_apart
    _check_room(size, margin, f"no platform of radius {radius:g}")
    places: list[tuple[float, float]] = []
    for _ in range(_TRIES):
        if len(places) == count:
            return places
        x, y = (float(v) for v in rng.uniform(margin, size - margin, size=2))
        if all(math.hypot(x - px, y - py) >= apart for px, py in places):
            places.append((x, y))
    if len(places) == count:
        return places
    raise ConfigError(f"{count} platforms {apart:.2f} m apart do not fit in a {size} m arena")
