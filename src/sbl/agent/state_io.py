"""Reading the parts of a saved agent state: each error names the place it was found."""

from __future__ import annotations

from typing import Any

from sbl.errors import ModelError, SblError
from sbl.percepts import Scene

__all__ = ["count", "scene_from_json", "state_object"]


def state_object(raw: Any, where: str) -> dict[str, Any]:
    """``raw`` as a JSON object, or a :class:`ModelError` naming ``where``."""
    if not isinstance(raw, dict):
        raise ModelError(f"{where}: expected an object, got {type(raw).__name__}")
    return raw


def scene_from_json(raw: Any, where: str) -> Scene:
    """A scene saved with ``Scene.to_json``, or a :class:`ModelError` naming ``where``."""
    try:
        return Scene.from_json(raw, where=where)
    except SblError as exc:
        raise ModelError(str(exc)) from None


def count(raw: Any, where: str, *, least: int = 0) -> int:
    """A whole number at least ``least``, or a :class:`ModelError` naming ``where``."""
    if not isinstance(raw, int) or isinstance(raw, bool) or raw < least:
        raise ModelError(f"{where}: expected a whole number >= {least}, got {raw!r}")
    return raw
