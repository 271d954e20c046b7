"""Faults: sensor and actuator failures, each switched on at a chosen global step.

A fault with ``start`` s begins at time s of the environment's global step counter (steps since
the last seeded reset, running across episodes): it affects the (s+1)-th action on and every
observation made after s steps (``start=0``: from the first reset on). Faults combine: several
sensor faults add sensors numbered on (``const1``, ``const2`` from one fault, ``const3`` from the
next), camera rotations add up, and ``swap-left-right`` swaps the turning actions.

These are the names and numbers of the faults; :func:`apply_faults` makes them happen with the
Gymnasium wrappers of :mod:`sbl.wrappers`, which :class:`~sbl.arena.ArenaEnv` wraps its world in.

>>> parse_faults("random-sensors=2,rotate-camera=90@150,swap-left-right@300")
(RandomSensors(count=2, start=0), RotateCamera(degrees=90, start=150), SwapLeftRight(start=300))
>>> parse_faults("rotate-camera=45")
Traceback (most recent call last):
...
sbl.errors.ConfigError: faults: 'rotate-camera=45': the rotation must be 90, 180 or 270 degrees
"""

from __future__ import annotations

import re
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any, Final

import gymnasium as gym

from sbl import wrappers
from sbl.errors import ConfigError

__all__ = [
    "FAULT_KINDS",
    "MAX_FAULTS",
    "MAX_FAULT_SENSORS",
    "MAX_FAULT_START",
    "ConstantSensors",
    "Fault",
    "RandomSensors",
    "RotateCamera",
    "SwapLeftRight",
    "apply_faults",
    "parse_faults",
]


MAX_FAULT_SENSORS: Final = 64
"""Most extra sensors all the faults of a run add together (constant and random): each one is a
percept the learner weighs at every surprise."""
MAX_FAULTS: Final = 32
"""Most faults in one spec."""
MAX_FAULT_START: Final = 1_000_000_000
"""Latest step a fault may start at."""


def _whole(value: object, what: str, low: int, high: int) -> None:
    if isinstance(value, bool) or not isinstance(value, int) or not low <= value <= high:
        raise ConfigError(
            f"faults: {what} must be a whole number {low} to {high}, got {_short(value)}"
        )


@dataclass(frozen=True, slots=True)
class ConstantSensors:
    """``count`` extra sensors that always read the same value: ``constK`` reads ``K``."""

    count: int
    start: int = 0

    def __post_init__(self) -> None:
        _whole(self.count, "constant-sensors: the number of sensors", 1, MAX_FAULT_SENSORS)
        _whole(self.start, "constant-sensors: the start step", 0, MAX_FAULT_START)


@dataclass(frozen=True, slots=True)
class RandomSensors:
    """``count`` extra sensors reading uniform noise in ``[0, 1)`` from a generator of their own."""

    count: int
    start: int = 0

    def __post_init__(self) -> None:
        _whole(self.count, "random-sensors: the number of sensors", 1, MAX_FAULT_SENSORS)
        _whole(self.start, "random-sensors: the start step", 0, MAX_FAULT_START)


@dataclass(frozen=True, slots=True)
class RotateCamera:
    """The camera turned by ``degrees`` (90, 180, 270) about its axis: the image is rotated."""

    degrees: int
    start: int = 0

    def __post_init__(self) -> None:
        if isinstance(self.degrees, bool) or self.degrees not in (90, 180, 270):
            raise ConfigError(
                f"faults: rotate-camera: the rotation must be 90, 180 or 270 degrees, "
                f"got {self.degrees!r}"
            )
        _whole(self.start, "rotate-camera: the start step", 0, MAX_FAULT_START)


@dataclass(frozen=True, slots=True)
class SwapLeftRight:
    """The turning actions swapped: ``left`` turns right, ``right`` turns left."""

    start: int = 0

    def __post_init__(self) -> None:
        _whole(self.start, "swap-left-right: the start step", 0, MAX_FAULT_START)


Fault = ConstantSensors | RandomSensors | RotateCamera | SwapLeftRight
FAULT_KINDS = ("constant-sensors=N", "random-sensors=N", "rotate-camera=DEG", "swap-left-right")
#: The turning actions ``swap-left-right`` swaps, pair by pair.
TURN_PAIRS = (("left", "right"), ("left-big", "right-big"))


def apply_faults(
    env: gym.Env[Any, Any], faults: Sequence[Fault], action_names: Sequence[str]
) -> gym.Env[Any, Any]:
    """``env`` wrapped in the :mod:`sbl.wrappers` that make ``faults`` happen, in order.

    ``swap-left-right`` swaps each turning pair of ``action_names`` (``left``/``right``,
    ``left-big``/``right-big``); an action whose partner is not among them cannot be swapped.

    Raises:
        ConfigError: an item is not a fault, the faults are too many (:data:`MAX_FAULTS`) or
            add too many sensors (:data:`MAX_FAULT_SENSORS`), or a turn to swap has no partner.
    """
    check_faults(faults)
    for fault in faults:
        if isinstance(fault, ConstantSensors):
            env = wrappers.ConstantSensors(env, fault.count, start_step=fault.start)
        elif isinstance(fault, RandomSensors):
            env = wrappers.RandomSensors(env, fault.count, start_step=fault.start)
        elif isinstance(fault, RotateCamera):
            env = wrappers.RotateCamera(env, fault.degrees, start_step=fault.start)
        elif isinstance(fault, SwapLeftRight):
            for left, right in TURN_PAIRS:
                if left in action_names and right in action_names:
                    a, b = action_names.index(left), action_names.index(right)
                    env = wrappers.SwapActions(env, a, b, start_step=fault.start)
                elif left in action_names or right in action_names:
                    have, lack = (left, right) if left in action_names else (right, left)
                    raise ConfigError(
                        f"faults: swap-left-right: {have!r} has no {lack!r} to swap with "
                        "among the actions"
                    )
        else:
            raise ConfigError(f"faults: not a fault: {fault!r}")
    return env


def check_faults(faults: Sequence[object]) -> None:
    """Raise :class:`ConfigError` unless ``faults`` are faults within the stated limits.

    At most :data:`MAX_FAULTS` of them, adding at most :data:`MAX_FAULT_SENSORS` sensors.
    """
    if len(faults) > MAX_FAULTS:
        raise ConfigError(f"faults: {len(faults)} faults (at most {MAX_FAULTS})")
    sensors = 0
    for fault in faults:
        if not isinstance(fault, ConstantSensors | RandomSensors | RotateCamera | SwapLeftRight):
            raise ConfigError(f"faults: not a fault: {_short(fault)}")
        if isinstance(fault, ConstantSensors | RandomSensors):
            sensors += fault.count
    if sensors > MAX_FAULT_SENSORS:
        raise ConfigError(f"faults: {sensors} extra sensors in all (at most {MAX_FAULT_SENSORS})")


def _short(value: object) -> str:
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**20:
        return "an integer of more than 20 digits"
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + "..."


def _quote(text: str) -> str:
    return repr(text) if len(text) <= 60 else repr(text[:57]) + "..."


# ASCII digits only: str.isdigit() also takes "²" and "٣", which int() refuses or misreads.
_DIGITS = re.compile(r"[0-9]+")


def _integer(text: str, what: str, part: str, low: int, high: int) -> int:
    if not _DIGITS.fullmatch(text):
        raise ConfigError(
            f"faults: {_quote(part)}: {what} must be a whole number, got {_quote(text)}"
        )
    value = int(text) if len(text) <= 12 else high + 1
    if not low <= value <= high:
        raise ConfigError(f"faults: {_quote(part)}: {what} must be {low} to {high}")
    return value


def _parse_one(part: str) -> Fault:
    body, at, start_text = part.partition("@")
    start = _integer(start_text.strip(), "the start step", part, 0, MAX_FAULT_START) if at else 0
    kind, has_value, value = (s.strip() for s in body.partition("="))
    if kind in ("constant-sensors", "random-sensors"):
        if not has_value:
            raise ConfigError(f"faults: {_quote(part)}: say how many sensors, e.g. {kind}=2")
        count = _integer(value, "the number of sensors", part, 1, MAX_FAULT_SENSORS)
        return (
            ConstantSensors(count, start)
            if kind == "constant-sensors"
            else RandomSensors(count, start)
        )
    if kind == "rotate-camera":
        if not has_value:
            raise ConfigError(f"faults: {_quote(part)}: say the angle, e.g. rotate-camera=90")
        degrees = _integer(value, "the angle", part, 0, 360)
        if degrees not in (90, 180, 270):
            raise ConfigError(
                f"faults: {_quote(part)}: the rotation must be 90, 180 or 270 degrees"
            )
        return RotateCamera(degrees, start)
    if kind == "swap-left-right":
        if has_value:
            raise ConfigError(f"faults: {_quote(part)}: swap-left-right takes no value")
        return SwapLeftRight(start)
    raise ConfigError(f"faults: {_quote(part)}: unknown fault (known: {', '.join(FAULT_KINDS)})")


def parse_faults(text: str) -> tuple[Fault, ...]:
    """Parse ``KIND[=VALUE][@STEP]`` items separated by commas; an empty text means no faults.

    Counts and steps are ASCII digits. At most :data:`MAX_FAULTS` items, adding at most
    :data:`MAX_FAULT_SENSORS` sensors in all; a fault starts at step :data:`MAX_FAULT_START`
    at the latest.

    Raises:
        ConfigError: one line naming the item that is wrong.
    """
    if not isinstance(text, str):
        raise ConfigError(f"faults: expected a spec such as 'random-sensors=2', got {_short(text)}")
    parts = [part.strip() for part in text.split(",")]
    if parts == [""]:
        return ()
    if len(parts) > MAX_FAULTS:
        raise ConfigError(f"faults: {len(parts)} faults (at most {MAX_FAULTS})")
    faults: list[Fault] = []
    for part in parts:
        if not part:
            raise ConfigError(f"faults: {_quote(text)}: an empty item between commas")
        faults.append(_parse_one(part))
    check_faults(faults)
    return tuple(faults)
