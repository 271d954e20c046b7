"""Surprise-Based Learning: a robot that learns symbolic prediction rules from its surprises.

See the README for a tour; the parts are ``sbl.percepts`` (scenes), ``sbl.arena`` (the simulated
world), ``sbl.learner`` (rules and complementary discrimination learning), ``sbl.planner``,
``sbl.agent`` and ``sbl.experiments``; ``sbl.wrappers`` holds the paper's faults as Gymnasium
wrappers for any environment, and ``sbl.adapters`` lets the SBL agent see any environment with
image observations. ``sbl.Agent`` is the protocol SBL and every baseline implement; every
contract between the parts lives in ``sbl.contracts``.

Importing ``sbl`` registers the arena with Gymnasium as ``sbl/Arena-v0``, as importing
``minigrid`` registers its worlds; the registration names the class by its import path, so the
arena itself is loaded only when an environment is made.
"""

import gymnasium as _gymnasium

from sbl.contracts import Agent
from sbl.errors import ConfigError, EnvError, LogError, ModelError, SblError, SceneError
from sbl.percepts import Blob, Feature, Scene, Sensor

__all__ = [
    "Agent",
    "Blob",
    "ConfigError",
    "EnvError",
    "Feature",
    "LogError",
    "ModelError",
    "SblError",
    "Scene",
    "SceneError",
    "Sensor",
]
__version__ = "0.1.0"


def _register_envs() -> None:
    # Keep in step with sbl.arena.env.ENV_ID and MAX_EPISODE_STEPS (tests check they agree).
    # Registering twice (a reloaded module) would make Gymnasium warn about overriding the id.
    if "sbl/Arena-v0" not in _gymnasium.registry:
        _gymnasium.register(
            id="sbl/Arena-v0", entry_point="sbl.arena.env:ArenaEnv", max_episode_steps=300
        )


_register_envs()
