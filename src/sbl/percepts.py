"""The percept model shared by the world and the learner: scenes of named percepts.

A :class:`Scene` is what the robot perceives at one instant. Each percept is either a colour
:class:`Blob` (``size`` in pixels, centre ``x``, ``y`` in image coordinates, y growing downward) or
a scalar :class:`Sensor` reading (``value``: the range sensor, extra constant or random sensors).
A percept absent from a scene is not visible. A :class:`Feature` names one attribute of one percept
(or its existence); it is what conditions and predictions of rules speak about.

What a scene may hold (everything else is a :class:`~sbl.errors.SceneError`):

* a **percept name** (and an action name, :func:`name_problem`) is a string of 1 to
  :data:`MAX_NAME_LENGTH` characters, every one printable in the sense of ``str.isprintable``:
  no newline, tab or other control character, no lone surrogate, no separator but the space. A
  name is printed inside rules, one rule a line, and must print as one line on any terminal;
* a **value** (size, x, y, sensor value) is a finite number of magnitude at most
  :data:`sbl.io.MAX_MAGNITUDE` (1e12), beyond which the learned statistics (sums of squares)
  overflow; a size is not negative.

>>> scene = Scene.from_json({"Red": {"size": 1200, "x": 31.5, "y": 12}, "range": {"value": 0.8}})
>>> scene["Red"].size, scene.value(Feature("range", "value"))
(1200.0, 0.8)
>>> Scene.from_json(scene.to_json()) == scene
True
"""

from __future__ import annotations

import json
import math
from collections.abc import ItemsView, Iterator, KeysView, Mapping
from dataclasses import dataclass
from typing import Any, Final, Literal

from sbl.errors import SceneError
from sbl.io import MAX_MAGNITUDE, loads_json

__all__ = [
    "ATTRIBUTES",
    "BLOB_ATTRIBUTES",
    "MAX_NAME_LENGTH",
    "SENSOR_ATTRIBUTES",
    "Attribute",
    "Blob",
    "Feature",
    "Percept",
    "Scene",
    "Sensor",
    "apply_change",
    "name_problem",
    "outcome_change",
    "own_inputs",
]

Attribute = Literal["exists", "size", "x", "y", "value"]
BLOB_ATTRIBUTES: Final[tuple[Attribute, ...]] = ("size", "x", "y")
SENSOR_ATTRIBUTES: Final[tuple[Attribute, ...]] = ("value",)
ATTRIBUTES: Final[tuple[Attribute, ...]] = ("exists", "size", "x", "y", "value")


MAX_NAME_LENGTH: Final = 64
"""The most characters a percept or action name may have."""

# Names already found valid: scenes are built every step from the same few names.
_VALID_NAMES: set[str] = set()
_VALID_NAMES_KEPT: Final = 4096


def name_problem(name: object) -> str | None:
    """Why ``name`` is no valid percept or action name, or ``None`` when it is one.

    >>> name_problem("Red"), name_problem("a" + chr(10) + "b")
    (None, 'a name must be printable (no control character, newline or lone surrogate)')
    """
    if type(name) is str and name in _VALID_NAMES:
        return None
    if not isinstance(name, str):
        return f"a name must be a string, got {type(name).__name__}"
    if not name:
        return "a name must not be empty"
    if len(name) > MAX_NAME_LENGTH:
        return f"a name has at most {MAX_NAME_LENGTH} characters, this one {len(name)}"
    if not name.isprintable():
        return "a name must be printable (no control character, newline or lone surrogate)"
    if len(_VALID_NAMES) < _VALID_NAMES_KEPT:
        _VALID_NAMES.add(name)
    return None


def _shown(name: object) -> str:
    """``name`` for a message: its repr (which escapes what cannot print), cut short."""
    text = repr(name)
    return text if len(text) <= 60 else text[:57] + "..."


def _number(raw: object, where: str) -> float:
    # bool is an int subclass in Python, but True is no pixel count.
    if isinstance(raw, bool) or not isinstance(raw, int | float):
        raise SceneError(f"{where}: expected a number, got {raw!r}")
    try:
        value = float(raw)
    except OverflowError:  # an int beyond any float
        value = math.inf
    if not abs(value) <= MAX_MAGNITUDE:  # NaN fails this too
        raise SceneError(
            f"{where}: expected a finite number within ±{MAX_MAGNITUDE:g}, got {value!r}"
        )
    return value


@dataclass(frozen=True, slots=True)
class Blob:
    """A connected region of one colour class in the camera image."""

    size: float
    x: float
    y: float

    def __post_init__(self) -> None:
        for attr in BLOB_ATTRIBUTES:
            object.__setattr__(self, attr, _number(getattr(self, attr), f"blob attribute {attr!r}"))
        if self.size < 0:
            raise SceneError(f"blob attribute 'size': must not be negative, got {self.size}")

    @classmethod
    def trusted(cls, size: float, x: float, y: float) -> Blob:
        """A blob from values known to be finite floats, size non-negative (skips validation).

        For code that computes many blobs from already valid ones, such as a planner predicting
        scenes; anything read from outside goes through the validating constructor.
        """
        blob = object.__new__(cls)
        object.__setattr__(blob, "size", size)
        object.__setattr__(blob, "x", x)
        object.__setattr__(blob, "y", y)
        return blob

    def get(self, attr: str) -> float | None:
        """The attribute's value, or ``None`` where a blob has no such attribute."""
        if attr == "size":
            return self.size
        if attr == "x":
            return self.x
        if attr == "y":
            return self.y
        return None

    def to_json(self) -> dict[str, float]:
        """``{"size": …, "x": …, "y": …}``."""
        return {"size": self.size, "x": self.x, "y": self.y}


@dataclass(frozen=True, slots=True)
class Sensor:
    """A scalar sensor reading: the range sensor or an extra (constant, random) sensor."""

    value: float

    def __post_init__(self) -> None:
        object.__setattr__(self, "value", _number(self.value, "sensor attribute 'value'"))

    def get(self, attr: str) -> float | None:
        """The attribute's value, or ``None`` where a sensor has no such attribute."""
        return self.value if attr == "value" else None

    def to_json(self) -> dict[str, float]:
        """``{"value": …}``."""
        return {"value": self.value}


Percept = Blob | Sensor


@dataclass(frozen=True, slots=True, order=True)
class Feature:
    """One attribute of one percept, or (``attr="exists"``) whether the percept is there."""

    percept: str
    attr: Attribute

    def __post_init__(self) -> None:
        problem = name_problem(self.percept)
        if problem is not None:
            raise SceneError(f"feature percept {_shown(self.percept)}: {problem}")
        if self.attr not in ATTRIBUTES:
            raise SceneError(
                f"feature {self.percept!r}: unknown attribute {self.attr!r} "
                f"(known: {', '.join(ATTRIBUTES)})"
            )

    def __str__(self) -> str:
        return self.percept if self.attr == "exists" else f"{self.percept}.{self.attr}"


def _percept_from_json(name: str, raw: object, where: str) -> Percept:
    here = f"{where}: percept {name!r}"
    if not isinstance(raw, Mapping):
        raise SceneError(f"{here}: expected an object of attributes, got {raw!r}")
    keys = set(raw)
    for key in keys:
        if key not in BLOB_ATTRIBUTES and key not in SENSOR_ATTRIBUTES:
            raise SceneError(
                f"{here}: unknown attribute {key!r} (a blob has size, x, y; a sensor has value)"
            )
    values = {key: _number(raw[key], f"{here} attribute {key!r}") for key in keys}
    if keys == {"value"}:
        return Sensor(values["value"])
    if "value" in keys:
        raise SceneError(f"{here}: attribute 'value' cannot be mixed with blob attributes")
    missing = [attr for attr in BLOB_ATTRIBUTES if attr not in keys]
    if missing:
        raise SceneError(f"{here}: missing attribute {missing[0]!r}")
    if values["size"] < 0:
        raise SceneError(f"{here} attribute 'size': must not be negative, got {values['size']}")
    return Blob(values["size"], values["x"], values["y"])


class Scene(Mapping[str, Percept]):
    """An immutable mapping from percept names to percepts, hashable and comparable.

    Iteration is in sorted name order, so everything derived from a scene is deterministic.
    """

    __slots__ = ("_hash", "_percepts")
    _percepts: dict[str, Percept]
    _hash: int | None

    def __init__(self, percepts: Mapping[str, Percept] | None = None) -> None:
        items = dict(percepts or {})
        for name, percept in items.items():
            problem = name_problem(name)
            if problem is not None:
                raise SceneError(f"scene: percept {_shown(name)}: {problem}")
            if not isinstance(percept, Blob | Sensor):
                raise SceneError(f"scene: percept {name!r} is not a Blob or Sensor: {percept!r}")
        object.__setattr__(self, "_percepts", dict(sorted(items.items())))
        object.__setattr__(self, "_hash", None)

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError("Scene is immutable")

    def __reduce__(self) -> tuple[type[Scene], tuple[dict[str, Percept]]]:
        # Rebuilt through __init__: the default protocol would set the slots by assignment,
        # which an immutable scene refuses. Pickling is what vector envs and copies rely on.
        return (type(self), (self._percepts,))

    def __copy__(self) -> Scene:
        return self

    def __deepcopy__(self, memo: dict[int, object]) -> Scene:
        # Immutable all the way down (frozen blobs and sensors of floats): sharing is copying.
        return self

    def __getitem__(self, name: str) -> Percept:
        return self._percepts[name]

    def __iter__(self) -> Iterator[str]:
        return iter(self._percepts)

    def __len__(self) -> int:
        return len(self._percepts)

    def __contains__(self, name: object) -> bool:
        return name in self._percepts

    def keys(self) -> KeysView[str]:
        """The names, sorted (the underlying dict's view: set operations run at C speed)."""
        return self._percepts.keys()

    def items(self) -> ItemsView[str, Percept]:
        """``(name, percept)`` pairs, sorted by name (the underlying dict's read-only view).

        Mapping's own view looks every item up again through ``__getitem__``; the learner reads
        every percept of two scenes each step, so with many sensors that lookup is its cost.
        """
        return self._percepts.items()

    def get(self, name: str, default: Percept | None = None) -> Percept | None:  # type: ignore[override]
        """The percept called ``name``, or ``default`` when it is not in view."""
        # Mapping.get goes through __getitem__ and an exception; planning calls this a lot.
        return self._percepts.get(name, default)

    def __eq__(self, other: object) -> bool:
        if isinstance(other, Scene):
            return self._percepts == other._percepts
        return NotImplemented

    def __hash__(self) -> int:
        if self._hash is None:
            object.__setattr__(self, "_hash", hash(tuple(self._percepts.items())))
        assert self._hash is not None
        return self._hash

    def __repr__(self) -> str:
        return f"Scene({self.to_json()!r})"

    def value(self, feature: Feature) -> float | None:
        """The feature's value here: 1.0/0.0 for existence, ``None`` if the percept is absent."""
        percept = self._percepts.get(feature.percept)
        if feature.attr == "exists":
            return 1.0 if percept is not None else 0.0
        if percept is None:
            return None
        return percept.get(feature.attr)

    def features(self) -> Iterator[Feature]:
        """Every feature this scene has a value for (existence first for each percept)."""
        for name, percept in self._percepts.items():
            yield Feature(name, "exists")
            attrs = BLOB_ATTRIBUTES if isinstance(percept, Blob) else SENSOR_ATTRIBUTES
            for attr in attrs:
                yield Feature(name, attr)

    def with_percept(self, name: str, percept: Percept) -> Scene:
        """A copy with ``name`` set to ``percept``."""
        return Scene({**self._percepts, name: percept})

    def without(self, *names: str) -> Scene:
        """A copy without the named percepts."""
        return Scene({k: v for k, v in self._percepts.items() if k not in names})

    def to_json(self) -> dict[str, dict[str, float]]:
        """The JSON form: ``{"Red": {"size": .., "x": .., "y": ..}, "range": {"value": ..}}``."""
        return {name: percept.to_json() for name, percept in self._percepts.items()}

    def dumps(self) -> str:
        """The JSON text of :meth:`to_json` (NaN cannot occur: values are finite)."""
        return json.dumps(self.to_json(), allow_nan=False)

    def updated(self, changes: Mapping[str, Percept | None]) -> Scene:
        """This scene with ``changes`` applied: each percept set, or removed where ``None``.

        Only the names new to the scene are checked, so that a scene of many percepts with a few
        changed (a predicted scene) costs what the changes cost.

        >>> scene = Scene({"Red": Blob(10, 1, 2), "c": Sensor(0.5)})
        >>> sorted(scene.updated({"Red": None, "Blue": Blob(5, 3, 4)}))
        ['Blue', 'c']
        """
        items = dict(self._percepts)
        added = False
        for name, percept in changes.items():
            if percept is None:
                items.pop(name, None)
                continue
            if name not in items:
                problem = name_problem(name)
                if problem is not None:
                    raise SceneError(f"scene: percept {_shown(name)}: {problem}")
                added = True
            if not isinstance(percept, Blob | Sensor):
                raise SceneError(f"scene: percept {name!r} is not a Blob or Sensor: {percept!r}")
            items[name] = percept
        scene = object.__new__(Scene)
        object.__setattr__(scene, "_percepts", dict(sorted(items.items())) if added else items)
        object.__setattr__(scene, "_hash", None)
        return scene

    @classmethod
    def from_json(cls, raw: Any, *, where: str = "scene") -> Scene:
        """Validate and build a scene from JSON; errors name ``where``, percept and attribute."""
        if not isinstance(raw, Mapping):
            raise SceneError(f"{where}: expected an object of percepts, got {raw!r}")
        percepts: dict[str, Percept] = {}
        for name, value in raw.items():
            problem = name_problem(name)
            if problem is not None:
                raise SceneError(f"{where}: percept {_shown(name)}: {problem}")
            percepts[name] = _percept_from_json(name, value, where)
        return cls(percepts)

    @classmethod
    def loads(cls, text: str, *, where: str = "scene") -> Scene:
        """Parse a scene from JSON text (:func:`sbl.io.loads_json`'s limits apply)."""
        return cls.from_json(loads_json(text, where=where, error=SceneError), where=where)


# -- a percept's change, as the learner measures it and the planner applies it ---------------


def own_inputs(percept: Percept) -> tuple[float, ...]:
    """A percept's own values, what its change is regressed on: a blob's ``(x, x², size)``.

    A sensor's are ``(value,)``. ``x²`` lets a change differ between the middle of the view and
    its edges (a blob there is cut off by the frame), which no straight line in ``x`` can. The
    learner fits its rules' outcomes on them (``sbl.learner.rules.OwnFit``), the planner's
    predictors read the fits with them.

    >>> own_inputs(Blob(100.0, 2.0, 5.0)), own_inputs(Sensor(0.5))
    ((2.0, 4.0, 100.0), (0.5,))
    """
    if isinstance(percept, Blob):
        return (percept.x, percept.x * percept.x, percept.size)
    return (percept.value,)


def outcome_change(attr: str, before: float, after: float) -> float:
    """The change of ``attr`` from ``before`` to ``after``: the log ratio for sizes.

    A blob grows by a share of its size as the robot nears it, and the planner's scene distance
    compares sizes by their log ratio: in logs the change is one number for near and far.

    >>> outcome_change("x", 3.0, 5.0), round(outcome_change("size", 9.0, 19.0), 4)
    (2.0, 0.6931)
    """
    if attr == "size":
        return math.log((after + 1.0) / (before + 1.0))
    return after - before


def apply_change(attr: str, before: float, change: float) -> float:
    """The value of ``attr`` after ``change`` (:func:`outcome_change`'s inverse).

    >>> apply_change("size", 9.0, outcome_change("size", 9.0, 19.0))
    19.0
    """
    if attr == "size":
        return (before + 1.0) * math.exp(change) - 1.0
    return before + change
