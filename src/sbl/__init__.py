"""Surprise-Based Learning: a robot that learns symbolic prediction rules from its surprises.

See the README for a tour; the parts are ``sbl.percepts`` (scenes), ``sbl.arena`` (the simulated
world), ``sbl.learner`` (rules and complementary discrimination learning), ``sbl.planner``,
``sbl.agent`` and ``sbl.experiments``.
"""

from sbl.errors import ConfigError, LogError, ModelError, SblError, SceneError
from sbl.percepts import Blob, Feature, Scene, Sensor

__all__ = [
    "Blob",
    "ConfigError",
    "Feature",
    "LogError",
    "ModelError",
    "SblError",
    "Scene",
    "SceneError",
    "Sensor",
]
__version__ = "0.1.0"
