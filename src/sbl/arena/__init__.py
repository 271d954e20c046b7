"""The simulated world: a square arena of coloured walls, a camera, faults and an oracle.

``import sbl`` registers the Gymnasium id ``sbl/Arena-v0`` (:class:`ArenaEnv`). The parts:
``config`` (:class:`ArenaConfig`), ``motion`` (poses and the actions' motions), ``camera``
(rendering), ``perception`` (image to blobs), ``world`` (the arena without faults), ``faults``,
``env`` (:class:`ArenaEnv`: the world with its faults), ``goal_view`` (the pose the visible
goal is seen from), ``starts`` (start poses), ``oracle`` and ``topdown``.
"""

from sbl.arena.config import ArenaConfig
from sbl.arena.env import (
    ENV_ID,
    ArenaEnv,
    arena_config,
    observation_space_for,
    observation_to_scene,
    scene_to_observation,
)
from sbl.arena.faults import Fault, parse_faults
from sbl.arena.motion import Pose

__all__ = [
    "ENV_ID",
    "ArenaConfig",
    "ArenaEnv",
    "Fault",
    "Pose",
    "arena_config",
    "observation_space_for",
    "observation_to_scene",
    "parse_faults",
    "scene_to_observation",
]
