"""Values of a config as its error messages show them and as its fields' types check them."""

from __future__ import annotations

import math
import reprlib

from sbl.errors import ConfigError
from sbl.io import MAX_INT_DIGITS

__all__ = ["describe", "parse_value"]

_REPR = reprlib.Repr()
_REPR.maxstring = 60
_REPR.maxother = 60
_REPR.maxlevel = 3


def describe(value: object) -> str:
    """A value as an error message shows it: short, on one line, whatever the value."""
    if isinstance(value, int) and not isinstance(value, bool) and abs(value) >= 10**MAX_INT_DIGITS:
        return f"an integer of more than {MAX_INT_DIGITS} digits"
    try:
        return _REPR.repr(value)
    except (ValueError, RecursionError):
        return f"a {type(value).__name__}"


def parse_value(value: object, type_name: str, key: str) -> object:
    """``value`` checked against a field's type (``"int"``, ``"float"``, …); ``key`` names it."""
    if type_name == "int":
        if isinstance(value, bool) or not isinstance(value, int):
            raise ConfigError(f"{key}: expected an integer, got {describe(value)}")
        return value
    if type_name == "float":
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise ConfigError(f"{key}: expected a number, got {describe(value)}")
        if not math.isfinite(value):
            raise ConfigError(f"{key}: expected a finite number, got {describe(value)}")
        return float(value)
    if type_name == "str":
        if not isinstance(value, str):
            raise ConfigError(f"{key}: expected a string, got {describe(value)}")
        return value
    if type_name == "tuple[str, ...]":
        if not isinstance(value, list | tuple) or not all(isinstance(v, str) for v in value):
            raise ConfigError(f"{key}: expected a list of strings, got {describe(value)}")
        return tuple(value)
    raise AssertionError(f"no parser for field type {type_name}")  # pragma: no cover
