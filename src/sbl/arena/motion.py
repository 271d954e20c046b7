"""The robot's body in the room: poses, the actions' motions, walls that stop it, the platform.

Coordinates are metres with the origin in the south-west corner; headings are radians,
counter-clockwise from east (+x), kept in ``[0, 2π)``. The same motion model exists twice: for one
pose (:func:`apply_motion`, used by the environment every step) and for arrays of poses
(:func:`apply_motion_many`, used by the oracle's breadth-first search); a test keeps them equal.

>>> from sbl.arena.config import ArenaConfig
>>> config = ArenaConfig()
>>> pose = apply_motion(Pose(1.0, 1.0, 0.0), action_motion("forward", config), config)
>>> round(pose.x, 6), pose.y
(1.2, 1.0)
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Literal, NamedTuple

import numpy as np
from numpy.typing import NDArray

from sbl.arena.config import ArenaConfig
from sbl.errors import ConfigError

__all__ = [
    "TWO_PI",
    "Motion",
    "Pose",
    "action_motion",
    "apply_motion",
    "apply_motion_many",
    "distance_ahead",
    "on_platform",
    "swapped_action",
]

TWO_PI = 2.0 * math.pi
FloatArray = NDArray[np.float64]


class Pose(NamedTuple):
    """Where the robot is: centre ``x``, ``y`` (metres) and ``heading`` (radians)."""

    x: float
    y: float
    heading: float


@dataclass(frozen=True, slots=True)
class Motion:
    """What one action does without noise: move ``amount`` metres, or turn ``amount`` radians."""

    kind: Literal["move", "turn", "stay"]
    amount: float


def action_motion(name: str, config: ArenaConfig) -> Motion:
    """The nominal motion of the action called ``name``."""
    step, turn = config.robot.step, math.radians(config.robot.turn_deg)
    motions = {
        "forward": Motion("move", step),
        "backward": Motion("move", -step),
        "forward-big": Motion("move", 2.0 * step),
        "left": Motion("turn", turn),
        "right": Motion("turn", -turn),
        "left-big": Motion("turn", 2.0 * turn),
        "right-big": Motion("turn", -2.0 * turn),
        "stay": Motion("stay", 0.0),
    }
    if name not in motions:
        raise ConfigError(f"action: unknown action {name!r} (known: {', '.join(motions)})")
    return motions[name]


def swapped_action(name: str) -> str:
    """The action that runs when left and right are swapped (a fault)."""
    swaps = {"left": "right", "right": "left", "left-big": "right-big", "right-big": "left-big"}
    return swaps.get(name, name)


def _travel_limit(position: float, direction: float, low: float, high: float) -> float:
    # How far the body can go along one axis before touching a wall.
    if direction > 0:
        return (high - position) / direction
    if direction < 0:
        return (low - position) / direction
    return math.inf


def apply_motion(pose: Pose, motion: Motion, config: ArenaConfig, scale: float = 1.0) -> Pose:
    """The pose after ``motion`` scaled by ``scale`` (1 + slip); walls stop the body at contact."""
    if motion.kind == "turn":
        return Pose(pose.x, pose.y, (pose.heading + motion.amount * scale) % TWO_PI)
    if motion.kind == "stay":
        return pose
    distance = motion.amount * scale
    sign = 1.0 if distance >= 0 else -1.0
    dx, dy = sign * math.cos(pose.heading), sign * math.sin(pose.heading)
    low, high = config.robot.radius, config.arena.size - config.robot.radius
    travel = max(
        0.0,
        min(
            abs(distance),
            _travel_limit(pose.x, dx, low, high),
            _travel_limit(pose.y, dy, low, high),
        ),
    )
    x = min(high, max(low, pose.x + travel * dx))
    y = min(high, max(low, pose.y + travel * dy))
    return Pose(x, y, pose.heading)


def _travel_limit_many(
    position: FloatArray, direction: FloatArray, low: float, high: float
) -> FloatArray:
    safe = np.where(direction == 0.0, 1.0, direction)
    limit = np.where(direction > 0, (high - position) / safe, (low - position) / safe)
    return np.where(direction == 0.0, np.inf, limit)


def apply_motion_many(
    x: FloatArray, y: FloatArray, heading: FloatArray, motion: Motion, config: ArenaConfig
) -> tuple[FloatArray, FloatArray, FloatArray]:
    """:func:`apply_motion` without noise for arrays of poses at once."""
    if motion.kind == "turn":
        return x, y, (heading + motion.amount) % TWO_PI
    if motion.kind == "stay":
        return x, y, heading
    sign = 1.0 if motion.amount >= 0 else -1.0
    dx, dy = sign * np.cos(heading), sign * np.sin(heading)
    low, high = config.robot.radius, config.arena.size - config.robot.radius
    travel = np.minimum(
        abs(motion.amount),
        np.minimum(_travel_limit_many(x, dx, low, high), _travel_limit_many(y, dy, low, high)),
    )
    travel = np.maximum(travel, 0.0)
    new_x = np.clip(x + travel * dx, low, high)
    new_y = np.clip(y + travel * dy, low, high)
    return new_x, new_y, heading


def distance_ahead(pose: Pose, config: ArenaConfig) -> float:
    """Noise-free distance from the front of the body straight ahead to the wall, metres."""
    size = config.arena.size
    dx, dy = math.cos(pose.heading), math.sin(pose.heading)
    to_wall = min(
        _travel_limit(pose.x, dx, 0.0, size),
        _travel_limit(pose.y, dy, 0.0, size),
    )
    return max(0.0, to_wall - config.robot.radius)


def on_platform(x: float, y: float, platform: tuple[float, float, float] | None) -> bool:
    """Whether the centre ``(x, y)`` is on the platform disk ``(cx, cy, radius)``."""
    if platform is None:
        return False
    cx, cy, radius = platform
    return (x - cx) ** 2 + (y - cy) ** 2 <= radius**2
