"""What a setting may be, said by its field: the checks every settings dataclass of the agent uses.

A part declares its settings as a frozen dataclass whose fields say in their metadata what they may
be (:func:`flag_field`, :func:`choice_field`, :func:`rate_field`, :func:`distance_field`,
:func:`count_field`, or :data:`SECTION` for a nested one) and whose ``__post_init__`` calls
:func:`check_fields`. This module depends on no other of the agent's, so parts and the agent's
config both build on it.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass, field, fields
from typing import Any

from sbl.errors import ConfigError

__all__ = [
    "MAX_COUNT",
    "SECTION",
    "NoSettings",
    "check_fields",
    "choice_field",
    "count_field",
    "distance_field",
    "flag_field",
    "rate_field",
]

MAX_COUNT = 1_000_000
"""Largest value of any count among the agent's parameters."""

SECTION = {"check": "section"}
"""Field metadata: a nested settings dataclass."""


def rate_field(default: float) -> Any:
    """A field for a number in [0, 1]."""
    return field(default=default, metadata={"check": "rate"})


def distance_field(default: float) -> Any:
    """A field for a finite number > 0."""
    return field(default=default, metadata={"check": "distance"})


def count_field(default: int, least: int) -> Any:
    """A field for a whole number from ``least`` to :data:`MAX_COUNT`."""
    return field(default=default, metadata={"check": "count", "least": least})


def flag_field(default: bool) -> Any:
    """A field for true or false."""
    return field(default=default, metadata={"check": "flag"})


def choice_field(default: str, *choices: str) -> Any:
    """A field for one of ``choices`` (strings)."""
    return field(default=default, metadata={"check": "choice", "choices": (default, *choices)})


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and not math.isnan(value)


def check_fields(settings: Any, where: str) -> None:
    """Check every field of the dataclass ``settings`` by what its metadata says it may be.

    Raises:
        ConfigError: one line naming ``where``, the field and what it expected.
    """
    for item in fields(settings):
        name, value, meta = f"{where}.{item.name}", getattr(settings, item.name), item.metadata
        check = meta.get("check")
        if check == "flag" and not isinstance(value, bool):
            raise ConfigError(f"{name}: expected true or false, got {value!r}")
        if check == "rate" and not (_is_number(value) and 0 <= value <= 1):
            raise ConfigError(f"{name}: expected a number in [0, 1], got {value!r}")
        if check == "distance" and not (_is_number(value) and 0 < value < math.inf):
            raise ConfigError(f"{name}: expected a finite number > 0, got {value!r}")
        if check == "count":
            least = meta["least"]
            if not (isinstance(value, int) and not isinstance(value, bool)) or not (
                least <= value <= MAX_COUNT
            ):
                raise ConfigError(
                    f"{name}: expected an integer from {least} to {MAX_COUNT:,}, got {value!r}"
                )
        if check == "choice" and value not in meta["choices"]:
            known = ", ".join(repr(c) for c in meta["choices"])
            raise ConfigError(f"{name}: expected one of {known}, got {value!r}")
        if check == "part" and value not in meta["registry"]:
            known = ", ".join(sorted(meta["registry"]))
            raise ConfigError(f"{name}: unknown {meta['what']} {value!r} (known: {known})")
        kind: Any = (
            item.default_factory if item.default is dataclasses.MISSING else type(item.default)
        )
        if check == "section" and type(value) is not kind:
            raise ConfigError(f"{name}: expected a {kind.__name__}, got {value!r}")


@dataclass(frozen=True, slots=True)
class NoSettings:
    """The settings of a part that has none."""
