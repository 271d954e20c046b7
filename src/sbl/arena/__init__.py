"""The simulated world: a square arena of coloured walls, a camera, faults and an oracle.

Importing this package registers the Gymnasium id ``sbl/Arena-v0``. The parts: ``config``
(:class:`ArenaConfig`), ``world`` (poses and motion), ``camera`` (rendering), ``perception``
(image to blobs), ``faults``, ``env`` (:class:`ArenaEnv`), ``oracle`` and ``topdown``.
"""

import gymnasium

from sbl.arena.config import ArenaConfig
from sbl.arena.env import (
    ENV_ID,
    ArenaEnv,
    observation_space_for,
    observation_to_scene,
    scene_to_observation,
)
from sbl.arena.faults import Fault, parse_faults
from sbl.arena.world import Pose

__all__ = [
    "ENV_ID",
    "ArenaConfig",
    "ArenaEnv",
    "Fault",
    "Pose",
    "observation_space_for",
    "observation_to_scene",
    "parse_faults",
    "scene_to_observation",
]

# Registering twice (a reloaded module) would make Gymnasium warn about overriding the id.
if ENV_ID not in gymnasium.registry:
    gymnasium.register(id=ENV_ID, entry_point="sbl.arena.env:ArenaEnv")
