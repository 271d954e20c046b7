"""An agent config from JSON (inside a saved agent state): each section built from its fields."""

from __future__ import annotations

import dataclasses
import typing
from typing import Any

from sbl.agent.config import AgentConfig
from sbl.errors import ModelError

__all__ = ["config_from_json"]


def config_from_json(raw: Any) -> AgentConfig:
    """The :class:`AgentConfig` that ``dataclasses.asdict`` wrote as ``raw``.

    Raises:
        ModelError: not an object, an unknown setting (named with its section), or a value its
            field refuses (``ConfigError``, passed on).
    """
    config = _build(AgentConfig, raw, "")
    assert isinstance(config, AgentConfig)
    return config


def _build(kind: type, raw: Any, where: str) -> Any:
    if not isinstance(raw, dict):
        place = f"{where}: " if where else ""
        raise ModelError(f"{place}expected an object of settings, got {type(raw).__name__}")
    hints = typing.get_type_hints(kind)
    known = {item.name for item in dataclasses.fields(kind)}
    values: dict[str, Any] = {}
    for name, value in raw.items():
        if name not in known:
            inside = f" in {where}" if where else ""
            raise ModelError(f"unknown setting {name!r}{inside}")
        hint = hints[name]
        if dataclasses.is_dataclass(hint) and isinstance(hint, type):
            values[name] = _build(hint, value, f"{where}.{name}" if where else name)
        else:
            values[name] = value
    return kind(**values)
