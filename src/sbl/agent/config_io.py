"""An agent config as JSON (inside a saved agent state), and read back strictly.

A section is written with its own fields and the settings of the parts it uses (and of any part
whose settings differ from that part's defaults), by the part's name. Read back, every field of a
section and of each part's settings is required, no other key is allowed, and the parts the
section uses must be there: a config cannot quietly become another.
"""

from __future__ import annotations

import dataclasses
from typing import Any

from sbl.agent.config import AgentConfig, ExplorerSettings, GoalSettings, PlannerSettings
from sbl.errors import ModelError
from sbl.learner import LearnerConfig

__all__ = ["config_from_json", "config_to_json"]

_SECTIONS: dict[str, type] = {
    "planner": PlannerSettings,
    "goal": GoalSettings,
    "explorer": ExplorerSettings,
}


def _chosen(section: Any) -> list[str]:
    # The parts a section uses: the values of its part fields (kind; visible and hidden).
    return [
        getattr(section, item.name)
        for item in dataclasses.fields(section)
        if item.metadata.get("check") == "part"
    ]


def config_to_json(config: AgentConfig) -> dict[str, Any]:
    """``config`` as JSON: each section's fields, and the settings of its parts by name."""
    raw: dict[str, Any] = {"learner": config.learner.to_json()}
    for name in _SECTIONS:
        section = getattr(config, name)
        out = {
            item.name: getattr(section, item.name)
            for item in dataclasses.fields(section)
            if item.metadata.get("check") != "parts"
        }
        for part in sorted(set(section.parts) | set(_chosen(section))):
            out[part] = dataclasses.asdict(section.of(part))
        raw[name] = out
    return raw


def config_from_json(raw: Any) -> AgentConfig:
    """The :class:`AgentConfig` that :func:`config_to_json` wrote as ``raw``.

    Raises:
        ModelError: not an object, a key missing or unknown (named with its section), or a value
            its field refuses (``ConfigError``, passed on).
    """
    section_raw = _object(raw, "")
    _keys(section_raw, ["learner", *_SECTIONS], "", set())
    learner = LearnerConfig.from_json(section_raw["learner"], where="learner")
    sections = {name: _section(kind, section_raw[name], name) for name, kind in _SECTIONS.items()}
    return AgentConfig(learner=learner, **sections)


def _object(raw: Any, where: str) -> dict[str, Any]:
    if not isinstance(raw, dict):
        place = f"{where}: " if where else ""
        raise ModelError(f"{place}expected an object of settings, got {type(raw).__name__}")
    return raw


def _keys(raw: dict[str, Any], required: list[str], where: str, optional: set[str]) -> None:
    inside = f" in {where}" if where else ""
    for key in required:
        if key not in raw:
            raise ModelError(f"setting {key!r}{inside}: missing")
    for key in raw:
        if key not in required and key not in optional:
            raise ModelError(f"unknown setting {key!r}{inside}")


def _section(kind: type, raw: Any, where: str) -> Any:
    raw = _object(raw, where)
    own = [f.name for f in dataclasses.fields(kind) if f.metadata.get("check") != "parts"]
    registry = next(
        f.metadata["registry"]
        for f in dataclasses.fields(kind)
        if f.metadata.get("check") == "parts"
    )
    _keys(raw, own, where, set(registry))
    section = kind(**{name: raw[name] for name in own})
    for chosen in _chosen(section):
        if chosen not in raw:
            raise ModelError(f"setting {chosen!r} in {where}: missing (the settings of the part)")
    parts = {}
    for name in sorted(set(raw) - set(own)):
        settings_kind = registry[name].Settings
        values = _object(raw[name], f"{where}.{name}")
        _keys(values, [f.name for f in dataclasses.fields(settings_kind)], f"{where}.{name}", set())
        parts[name] = settings_kind(**values)  # a bad value: its ConfigError names the key
    return dataclasses.replace(section, parts=parts)
