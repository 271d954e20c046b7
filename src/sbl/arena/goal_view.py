"""The visible goal's view in the arena: the pose on the platform it is seen from.

The visible goal is a scene: what the robot sees from the platform facing its nearest corner
(:func:`goal_pose`, :func:`goal_heading`). The world owns what its goal looks like
(:meth:`sbl.arena.ArenaEnv.goal_scene`), so that every trial of every caller (``sbl run``, the
runner, the experiments) is shown the same goal.
"""

from __future__ import annotations

import math

from sbl.arena.config import ArenaConfig
from sbl.arena.motion import Pose
from sbl.errors import ConfigError

__all__ = ["goal_heading", "goal_pose"]


def goal_heading(config: ArenaConfig, platform: tuple[float, float] | None = None) -> float:
    """The heading (radians) of the goal pose on ``platform`` (default: the config's platform).

    The robot faces the nearest corner: two walls meet in that view, so where their boundary and
    sizes fall tells the pose apart; a view of one wall filling the image would look the same all
    along that wall.

    Raises:
        ConfigError: there is no platform.
    """
    if platform is None:
        if config.platform is None:
            raise ConfigError("a goal needs a platform: set [platform] in the arena config")
        platform = (config.platform.x, config.platform.y)
    px, py = platform
    size = config.arena.size
    corner_x = size if px >= size / 2 else 0.0
    corner_y = size if py >= size / 2 else 0.0
    return math.atan2(corner_y - py, corner_x - px) % (2 * math.pi)


def goal_pose(config: ArenaConfig, platform: tuple[float, float]) -> Pose:
    """The pose whose view is the visible goal: on ``platform``, facing :func:`goal_heading`."""
    return Pose(platform[0], platform[1], goal_heading(config, platform))
