"""The arena's observations: one ``Dict`` entry a percept, and their exact :class:`Scene` mapping.

A blob percept is ``{"present", "size", "x", "y"}``, a sensor ``{"present", "value"}``;
``present`` is ``Discrete(2)``, the rest are float64 ``Box`` es of shape ``(1,)`` (float64 holds a
Python float exactly, so an observation converts to a :class:`Scene` losslessly). The
:class:`~sbl.adapters.SceneAdapter` uses the same layout for other environments' images.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Final

import numpy as np
from gymnasium import spaces

from sbl.arena.config import ArenaConfig
from sbl.errors import SceneError
from sbl.percepts import Blob, Percept, Scene, Sensor

__all__ = [
    "RANGE_PERCEPT",
    "Observation",
    "observation_to_scene",
    "scene_to_observation",
    "world_space",
]

RANGE_PERCEPT: Final = "range"

# Each value is a percept's dict of arrays; Any because spaces.Dict is typed Space[dict[str, Any]].
Observation = dict[str, Any]
# What an absent blob's entry reads (made once: a blob validates its values when made).
_ABSENT_BLOB: Final = Blob(0.0, 0.0, 0.0)
# The values of "present" (numpy scalars are immutable, so every observation can share them).
_PRESENT: Final = np.int64(1)
_ABSENT: Final = np.int64(0)


def _box(high: float, low: float = 0.0) -> spaces.Box:
    return spaces.Box(low=low, high=high, shape=(1,), dtype=np.float64)


def world_space(config: ArenaConfig) -> spaces.Dict:
    """The observation space of the arena without faults: its colours' blobs and the range."""
    blob = spaces.Dict(
        {
            "present": spaces.Discrete(2),
            "size": _box(float(config.camera.width * config.camera.height)),
            "x": _box(float(config.camera.width)),
            "y": _box(float(config.camera.height)),
        }
    )
    percepts: dict[str, spaces.Space[Any]] = dict.fromkeys(config.colour_names, blob)
    percepts[RANGE_PERCEPT] = spaces.Dict(
        {"present": spaces.Discrete(2), "value": _box(config.range_sensor.max_range)}
    )
    return spaces.Dict(percepts)


def scene_to_observation(scene: Scene, space: spaces.Dict) -> Observation:
    """The observation of ``scene`` in ``space``; percepts the scene lacks read as absent."""
    unknown = [name for name in scene if name not in space.spaces]
    if unknown:
        raise SceneError(f"scene: percept {unknown[0]!r} has no place in the observation space")
    observation: Observation = {}
    for name, sub in space.spaces.items():
        assert isinstance(sub, spaces.Dict)
        percept = scene.get(name)
        is_sensor = "value" in sub.spaces
        if percept is not None and isinstance(percept, Sensor) != is_sensor:
            kind = "sensor" if is_sensor else "blob"
            raise SceneError(f"scene: percept {name!r} should be a {kind}, got {percept!r}")
        present = _PRESENT if percept is not None else _ABSENT
        # np.array of a list of floats is float64: one fresh array per value.
        if is_sensor:
            value = percept.value if isinstance(percept, Sensor) else 0.0
            observation[name] = {"present": present, "value": np.array([value])}
        else:
            blob = percept if isinstance(percept, Blob) else _ABSENT_BLOB
            observation[name] = {
                "present": present,
                "size": np.array([blob.size]),
                "x": np.array([blob.x]),
                "y": np.array([blob.y]),
            }
    return observation


def observation_to_scene(observation: Mapping[str, Mapping[str, Any]]) -> Scene:
    """The :class:`Scene` of an observation: every present percept, values exactly as observed."""
    percepts: dict[str, Percept] = {}
    for name, entry in observation.items():
        try:
            if int(entry["present"]) != 1:
                continue
            if "value" in entry:
                percepts[name] = Sensor(float(entry["value"][0]))
            else:
                percepts[name] = Blob(
                    float(entry["size"][0]), float(entry["x"][0]), float(entry["y"][0])
                )
        except (KeyError, IndexError, TypeError, ValueError) as exc:
            if isinstance(exc, SceneError):
                raise
            raise SceneError(
                f"observation: {name!r}: expected present and value, or present, size, x and y "
                f"(arrays of one number), got {_short(entry)}"
            ) from None
    return Scene(percepts)


def _short(value: object) -> str:
    try:
        text = repr(value)
    except (ValueError, RecursionError):
        return f"a {type(value).__name__}"
    return text if len(text) <= 80 else text[:77] + "..."
