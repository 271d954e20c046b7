"""A part's state, saved from the fields of its state dataclass and read back strictly.

A part keeps its mutable state in one dataclass that its class inherits (the part's code reads
the fields as its own attributes: ``self._burst``). :class:`StatefulPart` derives ``state()``
and ``from_state()`` from that dataclass's fields: a field added to it is saved and restored
with no other edit. What a part holds besides its fields (its settings, its generator) is named
in its ``EXCLUDED`` with the reason, the way Stable-Baselines3's ``_excluded_save_params`` does;
an attribute that is neither a field nor excluded is refused when the state is taken, so
nothing is left out by accident.

Reading is strict: every field's key is required and no other key is allowed, and each value is
checked against its field's type (``int``, ``float``, ``bool``, ``str``, :data:`Action`,
:class:`~sbl.percepts.Scene`, ``X | None``, ``list``, ``tuple``, ``set``, ``dict``, a nested
dataclass, or a type with ``to_json``/``from_json``) and against its metadata: a count is at
least 0 unless its field says :data:`SIGNED` or another ``least``; :data:`INFINITE` lets a float
be infinite (saved as null); ``choices`` and ``most`` bound a value and a list. Each error is
one :class:`~sbl.errors.ModelError` line naming the key.
"""

from __future__ import annotations

import dataclasses
import math
import sys
import types
import typing
from collections.abc import Collection, Mapping
from typing import Annotated, Any, ClassVar, TypeVar

import numpy as np

from sbl.errors import ModelError, SblError
from sbl.percepts import Scene

__all__ = [
    "INFINITE",
    "SIGNED",
    "Action",
    "StatefulPart",
    "count",
    "decode",
    "encode",
    "load_fields",
    "save_fields",
    "scene_from_json",
    "state_object",
]

_ACTION = "an action of the agent"

Action = Annotated[str, _ACTION]
"""An action name in a state (a ``str`` to the type checker): read, it must be the agent's."""

SIGNED: Mapping[str, Any] = {"least": None}
"""Field metadata: an ``int`` that may be negative."""

INFINITE: Mapping[str, Any] = {"infinite": True}
"""Field metadata: a ``float`` that may be infinite (JSON has no infinity: saved as null)."""

Self = TypeVar("Self", bound="StatefulPart")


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
        raise ModelError(f"{where}: expected a whole number >= {least}, got {_short(raw)}")
    return raw


def _short(raw: Any) -> str:
    text = repr(raw)
    return text if len(text) <= 40 else f"{text[:37]}..."


def _key(name: str) -> str:
    # A field's key in the JSON: its name without the leading underscore of a private attribute.
    return name.lstrip("_")


# -- writing -------------------------------------------------------------------------------------


def encode(value: Any, hint: Any, meta: Mapping[str, Any] | None = None) -> Any:
    """``value``, of type ``hint``, as JSON."""
    meta = meta or {}
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if _is_optional(hint):
        inner = [a for a in args if a is not type(None)]
        return None if value is None else encode(value, _union(inner), meta)
    if hint is float:
        if value == math.inf and meta.get("infinite"):
            return None
        return float(value)
    if hint in (int, bool, str) or _is_action(hint):
        return value
    if hint is Scene:
        return value.to_json()
    if origin in (list, tuple):
        if origin is tuple and not (len(args) == 2 and args[1] is Ellipsis):
            return [encode(v, a) for v, a in zip(value, args, strict=True)]
        return [encode(v, args[0]) for v in value]
    if origin in (set, frozenset):
        return sorted(encode(v, args[0]) for v in value)
    if origin is dict:
        values = meta.get("values")
        return {str(encode(k, args[0])): encode(v, args[1], values) for k, v in value.items()}
    if dataclasses.is_dataclass(hint) and not hasattr(hint, "from_json"):
        return save_fields(value)
    return value.to_json()


def save_fields(obj: Any, kind: type | None = None) -> dict[str, Any]:
    """Every field of the dataclass ``obj`` (of ``kind``'s fields, if given) as JSON."""
    kind = type(obj) if kind is None else kind
    hints = _hints(kind)
    return {
        _key(item.name): encode(getattr(obj, item.name), hints[item.name], item.metadata)
        for item in dataclasses.fields(kind)
    }


# -- reading -------------------------------------------------------------------------------------


class _Reading:
    """What a state is read against: the agent's actions (None: any name)."""

    def __init__(self, actions: Collection[str] | None) -> None:
        self.actions = None if actions is None else frozenset(actions)


def decode(
    raw: Any,
    hint: Any,
    where: str,
    *,
    actions: Collection[str] | None = None,
    meta: Mapping[str, Any] | None = None,
) -> Any:
    """The value of type ``hint`` saved as ``raw``; errors name ``where``.

    Raises:
        ModelError: ``raw`` is not a value of ``hint`` (or of the field ``meta`` describes).
    """
    return _decode(raw, hint, where, _Reading(actions), meta or {})


def _decode(raw: Any, hint: Any, where: str, reading: _Reading, meta: Mapping[str, Any]) -> Any:
    origin, args = typing.get_origin(hint), typing.get_args(hint)
    if _is_optional(hint):
        inner = [a for a in args if a is not type(None)]
        if raw is None:
            return None
        return _decode(raw, _union(inner), where, reading, meta)
    if hint is bool:
        if not isinstance(raw, bool):
            raise ModelError(f"{where}: expected true or false, got {_short(raw)}")
        return raw
    if hint is int:
        return _int(raw, where, meta)
    if hint is float:
        if raw is None and meta.get("infinite"):
            return math.inf
        if not isinstance(raw, int | float) or isinstance(raw, bool) or not math.isfinite(raw):
            raise ModelError(f"{where}: expected a finite number, got {_short(raw)}")
        return float(raw)
    if hint is str or _is_action(hint):
        if not isinstance(raw, str):
            raise ModelError(f"{where}: expected a string, got {_short(raw)}")
        if _is_action(hint) and reading.actions is not None and raw not in reading.actions:
            raise ModelError(f"{where}: {_short(raw)} is not one of the agent's actions")
        _choice(raw, where, meta)
        return raw
    if hint is Scene:
        return scene_from_json(raw, where)
    if origin in (list, tuple, set, frozenset):
        if not isinstance(raw, list):
            raise ModelError(f"{where}: expected a list, got {_short(raw)}")
        most = meta.get("most")
        if most is not None and len(raw) > most:
            raise ModelError(f"{where}: expected at most {most} items, got {len(raw)}")
        if meta.get("non_empty") and not raw:
            raise ModelError(f"{where}: expected a non-empty list")
        if origin is tuple and not (len(args) == 2 and args[1] is Ellipsis):
            if len(raw) != len(args):
                raise ModelError(f"{where}: expected {len(args)} items, got {len(raw)}")
            return tuple(
                _decode(v, a, f"{where}[{i}]", reading, {})
                for i, (v, a) in enumerate(zip(raw, args, strict=True))
            )
        items = [_decode(v, args[0], f"{where}[{i}]", reading, {}) for i, v in enumerate(raw)]
        if origin in (set, frozenset):
            if len(set(items)) != len(items):
                raise ModelError(f"{where}: an item is given twice")
            return origin(items)
        return origin(items) if origin is tuple else items
    if origin is dict:
        if not isinstance(raw, dict):
            raise ModelError(f"{where}: expected an object, got {_short(raw)}")
        keys = meta.get("keys")
        out: dict[Any, Any] = {}
        for k, v in raw.items():
            at = f"{where}.{k}"
            if keys is not None and k not in keys:
                raise ModelError(f"{at}: unexpected key (expected one of {', '.join(keys)})")
            key = _dict_key(k, args[0], at, reading)
            out[key] = _decode(v, args[1], at, reading, meta.get("values", {}))
        return out
    if dataclasses.is_dataclass(hint) and isinstance(hint, type) and not hasattr(hint, "from_json"):
        values = _fields_from(raw, hint, where, reading)
        try:
            return hint(**values)
        except SblError as exc:
            raise ModelError(f"{where}: {exc}") from None
    from_json = getattr(hint, "from_json", None)
    if from_json is None:  # pragma: no cover - a programming error, not a user's
        raise TypeError(f"{where}: cannot read a {hint!r} from a state")
    try:
        return from_json(raw, where=where)
    except ModelError:
        raise
    except SblError as exc:
        raise ModelError(str(exc) if str(exc).startswith(where) else f"{where}: {exc}") from None


def _int(raw: Any, where: str, meta: Mapping[str, Any]) -> int:
    if not isinstance(raw, int) or isinstance(raw, bool):
        raise ModelError(f"{where}: expected a whole number, got {_short(raw)}")
    least = meta.get("least", None if "choices" in meta else 0)
    if least is not None and raw < least:
        raise ModelError(f"{where}: expected a whole number >= {least}, got {raw}")
    if abs(raw) > sys.maxsize:
        raise ModelError(f"{where}: expected a whole number of at most {sys.maxsize}, got {raw}")
    _choice(raw, where, meta)
    return raw


def _choice(raw: Any, where: str, meta: Mapping[str, Any]) -> None:
    choices = meta.get("choices")
    if choices is not None and raw not in choices:
        listed = ", ".join(repr(c) for c in choices)
        raise ModelError(f"{where}: expected one of {listed}, got {_short(raw)}")


def _dict_key(raw: str, hint: Any, where: str, reading: _Reading) -> Any:
    if hint is int:
        try:
            value = int(raw)
        except ValueError:
            raise ModelError(f"{where}: expected a whole number as the key") from None
        if str(value) != raw or value < 0:
            raise ModelError(f"{where}: expected a whole number >= 0 as the key")
        return value
    return _decode(raw, hint, where, reading, {})


def _fields_from(raw: Any, kind: type, where: str, reading: _Reading) -> dict[str, Any]:
    if not isinstance(raw, dict):
        raise ModelError(f"{where}: expected an object, got {_short(raw)}")
    hints = _hints(kind)
    items = {_key(item.name): item for item in dataclasses.fields(kind)}
    extra = sorted(set(raw) - set(items))
    if extra:
        raise ModelError(f"{where}.{extra[0]}: unknown key (known: {', '.join(items)})")
    values: dict[str, Any] = {}
    for key, item in items.items():
        if key not in raw:
            raise ModelError(f"{where}.{key}: missing")
        at = f"{where}.{key}"
        values[item.name] = _decode(raw[key], hints[item.name], at, reading, item.metadata)
    return values


def load_fields(obj: Any, raw: Any, where: str, *, actions: Collection[str] | None = None) -> None:
    """Set every field of the dataclass ``obj`` from ``raw`` (written by :func:`save_fields`).

    Raises:
        ModelError: a key missing or unknown, or a value its field refuses; names the key.
    """
    values = _fields_from(raw, type(obj), where, _Reading(actions))
    for name, value in values.items():
        setattr(obj, name, value)


def _is_action(hint: Any) -> bool:
    return typing.get_origin(hint) is Annotated and _ACTION in hint.__metadata__


def _is_optional(hint: Any) -> bool:
    origin = typing.get_origin(hint)
    return (origin is typing.Union or origin is types.UnionType) and type(None) in typing.get_args(
        hint
    )


def _union(members: list[Any]) -> Any:
    if len(members) != 1:  # pragma: no cover - a programming error
        raise TypeError(f"a state field may be one type or None, not {members}")
    return members[0]


_HINTS: dict[type, dict[str, Any]] = {}


def _hints(kind: type) -> dict[str, Any]:
    if kind not in _HINTS:
        _HINTS[kind] = typing.get_type_hints(kind, include_extras=True)
    return _HINTS[kind]


# -- parts ---------------------------------------------------------------------------------------


def reset_fields(obj: Any) -> None:
    """Give every field of the dataclass ``obj`` its default (a part's fresh state; none: none)."""
    for item in dataclasses.fields(obj) if dataclasses.is_dataclass(obj) else ():
        if item.default_factory is not dataclasses.MISSING:
            setattr(obj, item.name, item.default_factory())
        else:
            setattr(obj, item.name, item.default)


class StatefulPart:
    """A part whose state is the fields of the state dataclass its class inherits.

    ``__init__`` calls :func:`reset_fields`; ``state()`` saves every field, ``from_state()``
    builds a fresh part and reads every field back. A part with no state has no fields.
    """

    EXCLUDED: ClassVar[dict[str, str]] = {
        "_settings": "the part's settings: saved in the agent's config",
        "_rng": "the part's generator: saved by the agent beside the part's state",
    }
    """Attributes that are not saved, with why; every other attribute is a saved field."""

    def state(self) -> dict[str, Any]:
        """The part's whole state as JSON: every field of its state dataclass."""
        me: Any = self
        names = {item.name for item in dataclasses.fields(me)} if _has_fields(me) else set()
        unsaved = sorted(set(vars(self)) - names - set(self.EXCLUDED))
        if unsaved:
            raise TypeError(
                f"{type(self).__name__}.{unsaved[0]}: neither a field of the part's state "
                "dataclass (saved) nor named in its EXCLUDED (with why it is not)"
            )
        return save_fields(self) if names else {}

    def load_state(self, state: Any, *, where: str, actions: Collection[str] | None = None) -> None:
        """Read the part's fields back from ``state()``'s JSON, strictly."""
        if _has_fields(self):
            load_fields(self, state, where, actions=actions)
        elif state != {}:
            raise ModelError(f"{where}: expected an empty object (the part has no state)")

    @classmethod
    def from_state(
        cls: type[Self],
        state: Any,
        settings: Any,
        rng: np.random.Generator,
        *,
        where: str,
        actions: Collection[str] | None = None,
    ) -> Self:
        """A part built with ``settings`` and ``rng``, its state read from ``state``."""
        part = cls(settings, rng)  # type: ignore[call-arg]
        part.load_state(state, where=where, actions=actions)
        return part


def _has_fields(obj: Any) -> bool:
    return dataclasses.is_dataclass(obj)
