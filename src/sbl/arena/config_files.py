"""Reading an :class:`~sbl.arena.config.ArenaConfig` from a mapping or a ``.toml``/``.json`` file.

Files are read through :mod:`sbl.io` (UTF-8 only; JSON through :func:`sbl.io.loads_json`), and a
TOML file is held to what ``loads_json`` refuses in JSON: nesting deeper than
:data:`sbl.io.MAX_DEPTH` (``tomllib`` recurses, so thousands of levels are a RecursionError
caught here), integers of more than :data:`sbl.io.MAX_INT_DIGITS` digits and numbers beyond
:data:`sbl.io.MAX_MAGNITUDE`, each named by its key. Every mistake is one
:class:`~sbl.errors.ConfigError` line naming the file and the key.
"""

from __future__ import annotations

import dataclasses
import math
import tomllib
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any, TypeVar

from sbl.arena.values import describe, parse_value
from sbl.errors import ConfigError
from sbl.io import (
    MAX_DEPTH,
    MAX_INT_DIGITS,
    MAX_MAGNITUDE,
    MAX_TEXT_BYTES,
    check_depth,
    loads_json,
    read_text,
    shown,
)

__all__ = ["config_from_file", "config_from_mapping", "loads_toml"]

#: The config class being read (:class:`~sbl.arena.config.ArenaConfig`, passed in by it, so that
#: this module does not import the one that uses it).
Config = TypeVar("Config")


def config_from_mapping(
    raw: Mapping[str, Any],
    source: str,
    *,
    build: Callable[..., Config],
    sections: Mapping[str, type],
) -> Config:
    """:meth:`ArenaConfig.from_mapping <sbl.arena.config.ArenaConfig.from_mapping>`."""
    try:
        if isinstance(raw, Mapping):
            for key, value in raw.items():
                # The file's depth (as loads_json counts it), named by its top-level key.
                check_depth({key: value}, where=_text(key), error=ConfigError)
        return _from_mapping(raw, build, sections)
    except ConfigError as exc:
        raise ConfigError(f"{source}: {exc}") from None


def config_from_file(
    path: str | Path, *, build: Callable[..., Config], sections: Mapping[str, type]
) -> Config:
    """:meth:`ArenaConfig.from_file <sbl.arena.config.ArenaConfig.from_file>`."""
    where = shown(str(path))
    file = Path(path)
    suffix = file.suffix.lower()
    if suffix not in (".json", ".toml"):  # before a byte is read (/dev/zero is no config)
        raise ConfigError(f"{where}: expected a .toml or .json file")
    text = read_text(file, what="config", error=ConfigError, limit=MAX_TEXT_BYTES)
    raw: Any
    if suffix == ".json":
        raw = loads_json(text, where=where, error=ConfigError)
    else:
        raw = loads_toml(text, where)
    if not isinstance(raw, Mapping):
        raise ConfigError(f"{where}: expected a table of settings at the top level")
    return config_from_mapping(raw, where, build=build, sections=sections)


def loads_toml(text: str, where: str) -> dict[str, Any]:
    """``text`` read as TOML, held to what :func:`sbl.io.loads_json` refuses in JSON.

    Raises:
        ConfigError: one line starting with ``where``: not TOML, too deep, a number too large.
    """
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ConfigError(f"{where}: not valid TOML ({exc})") from None
    except RecursionError:
        raise ConfigError(f"{where}: nested more than {MAX_DEPTH} levels deep") from None
    except ValueError as exc:
        # int() refuses thousands of digits (sys.get_int_max_str_digits) with a bare ValueError.
        if "integer string conversion" not in str(exc):
            raise  # pragma: no cover - tomllib raises nothing else
        raise ConfigError(
            f"{where}: an integer of thousands of digits (at most {MAX_INT_DIGITS})"
        ) from None
    # What loads_json refuses as it parses, refused here by key.
    stack: list[tuple[str, Any]] = [(key, value) for key, value in raw.items()]
    for key, value in stack:
        check_depth({key: value}, where=f"{where}: {key}", error=ConfigError)
    while stack:
        key, value = stack.pop()
        if isinstance(value, dict):
            stack.extend((f"{key}.{k}", v) for k, v in value.items())
        elif isinstance(value, list):
            stack.extend((f"{key}[{i}]", v) for i, v in enumerate(value))
        elif isinstance(value, bool):
            continue
        elif isinstance(value, int) and abs(value) >= 10**MAX_INT_DIGITS:
            raise ConfigError(f"{where}: {key}: an integer of more than {MAX_INT_DIGITS} digits")
        elif isinstance(value, float) and math.isfinite(value) and abs(value) > MAX_MAGNITUDE:
            raise ConfigError(f"{where}: {key}: the number {value:g} is beyond ±{MAX_MAGNITUDE:g}")
    return raw


def _text(key: object) -> str:
    # A key as the message names it: itself if a string, else described.
    return key if isinstance(key, str) else describe(key)


def _parse_section(name: str, cls: type, raw: object) -> object:
    if not isinstance(raw, Mapping):
        raise ConfigError(f"{name}: expected a table of settings, got {describe(raw)}")
    fields = {f.name: f for f in dataclasses.fields(cls)}
    values: dict[str, object] = {}
    for key, value in raw.items():
        if key not in fields:
            raise ConfigError(
                f"{name}.{_text(key)}: unknown key (known: {', '.join(sorted(fields))})"
            )
        values[key] = parse_value(value, str(fields[key].type), f"{name}.{key}")
    return cls(**values)


def _from_mapping(
    raw: Mapping[str, Any], build: Callable[..., Config], sections: Mapping[str, type]
) -> Config:
    if not isinstance(raw, Mapping):
        raise ConfigError(f"expected a table of settings, got {describe(raw)}")
    parts: dict[str, Any] = {}
    for key, value in raw.items():
        if key == "actions":
            parts["actions"] = parse_value(value, "tuple[str, ...]", "actions")
        elif key == "platform" and (value is None or value is False):
            # JSON says null, TOML (which has no null) says false: no platform at all.
            parts["platform"] = None
        elif key in sections:
            parts[key] = _parse_section(key, sections[key], value)
        else:
            known = ", ".join(sorted([*sections, "actions"]))
            raise ConfigError(f"{_text(key)}: unknown key (known: {known})")
    return build(**parts)
