"""What changed in a step, why a rule was surprised, and what it saw instead (§IV.I–III).

* :func:`observed_changes` compares the scenes before and after an action with every operator.
* :func:`difference_candidates` compares a rule's base-condition-scene with the
  surprised-condition-scene: a cause is a condition true in the base and false in the surprised
  scene — the presence or absence of a percept, or for a value a threshold at the midpoint of the
  two observed values. Of the value operators that separate the two values, ``↓``/``↓=`` (or
  ``↑``/``↑=``) at the midpoint are the same test on them and generalise furthest to either side,
  while ``= base`` is the narrowest; one cause is kept per feature, the midpoint threshold.
  :func:`select_causes` then takes the best of them for one surprised rule.
* :func:`observed_consequence` is ``P_X``, the consequence newly observed for a cause.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import lru_cache
from typing import NamedTuple

from sbl.learner.expressions import Condition, Prediction
from sbl.learner.operators import Op, Tolerance, changed, direction
from sbl.percepts import (
    BLOB_ATTRIBUTES,
    SENSOR_ATTRIBUTES,
    Attribute,
    Blob,
    Feature,
    Scene,
    Sensor,
)

__all__ = [
    "Cause",
    "Difference",
    "difference_candidates",
    "differing",
    "feature",
    "observed_changes",
    "observed_consequence",
    "select_causes",
]


@lru_cache(maxsize=65536)
def feature(percept: str, attr: Attribute) -> Feature:
    """A shared :class:`Feature` (scenes are compared every step; features are few)."""
    return Feature(percept, attr)


@lru_cache(maxsize=65536)
def _change(percept: str, attr: Attribute, step: int) -> Prediction:
    # Shared like features (and keyed by strings, which hash in C): with many sensors, most of
    # a step's changes were seen before. ``step``: 1 up, -1 down, 2 appeared, -2 vanished.
    if step in (2, -2):
        return Prediction(feature(percept, "exists"), Op.PRESENT if step > 0 else Op.ABSENT)
    return Prediction(feature(percept, attr), Op.GT if step > 0 else Op.LT)


def _attrs(old: object, new: object) -> tuple[Attribute, ...]:
    if type(old) is not type(new):
        return ()
    return BLOB_ATTRIBUTES if isinstance(old, Blob) else SENSOR_ATTRIBUTES


def differing(before: Scene, after: Scene) -> list[str]:
    """The names of the percepts that are not the same in both scenes, sorted.

    A percept in one scene only, or whose values are not all equal. Equal values are no change
    under any dead-band, so whatever compares the scenes attribute by attribute needs to look at
    these names only: a scene may hold many sensors that read the same every step.

    >>> a = Scene({"Red": Blob(10, 1, 2), "c": Sensor(0.5), "r": Sensor(0.1)})
    >>> differing(a, Scene({"Red": Blob(10, 1, 2), "c": Sensor(0.5), "r": Sensor(0.9)}))
    ['r']
    >>> differing(a, Scene({"c": Sensor(0.5), "r": Sensor(0.1), "z": Sensor(1)}))
    ['Red', 'z']
    """
    old_of = dict(before.items())
    pop = old_of.pop
    found: list[str] = []
    for name, new in after.items():
        old = pop(name, None)
        if old is new:
            continue
        if type(new) is Sensor:
            if type(old) is Sensor and old.value == new.value:
                continue
        elif (
            type(old) is Blob and old.size == new.size and old.x == new.x and old.y == new.y  # type: ignore[union-attr]
        ):
            continue
        found.append(name)
    if old_of:  # percepts that vanished
        found.extend(old_of)
        found.sort()
    return found


def observed_changes(
    before: Scene,
    after: Scene,
    tolerance: Tolerance,
    names: list[str] | None = None,
) -> tuple[Prediction, ...]:
    """Every change from ``before`` to ``after``, as the prediction that describes it.

    A percept appearing is ``(X,%)``, vanishing ``(X,~)``; a value beyond its dead-band ``↑``/``↓``.
    Sorted by percept name, existence first. ``names``, when given, is ``differing(before,
    after)`` already computed (only those percepts can have changed).
    """
    found: list[Prediction] = []
    band = tolerance.value
    low_tol, rel_tol = band.abs_tol, band.rel_tol
    for name in differing(before, after) if names is None else names:
        old, new = before.get(name), after.get(name)
        if old is None or new is None:
            found.append(_change(name, "exists", 2 if old is None else -2))
            continue
        if type(old) is Sensor and type(new) is Sensor:
            # direction(tolerance.value, ...) inlined: a scene may hold many sensors.
            delta = new.value - old.value
            width = max(low_tol, rel_tol * abs(old.value))
            if delta > width:
                found.append(_change(name, "value", 1))
            elif delta < -width:
                found.append(_change(name, "value", -1))
            continue
        for attr in _attrs(old, new):
            a, b = old.get(attr), new.get(attr)
            assert a is not None and b is not None
            step = direction(tolerance.band(attr), a, b)
            if step:
                found.append(_change(name, attr, step))
    return tuple(found)


@dataclass(frozen=True, slots=True)
class Cause:
    """A cause ``C_X`` of a surprise, as :func:`select_causes` picked it.

    Attributes:
        condition: True in the base-condition-scene, false in the surprised-condition-scene.
        novel: Its percept is not mentioned in the surprised rule's conditions.
        difference: How far apart the two scenes are on it, normalised by the feature's observed
            range (1.0 for presence and absence).
    """

    condition: Condition
    novel: bool
    difference: float


class Difference(NamedTuple):
    """One way the base scene differs from the surprised one: a condition not yet built."""

    rank: tuple[int, float, str, str]
    feature: Feature
    op: Op
    value: float
    difference: float

    def cause(self, novel: bool) -> Cause:
        """The cause this difference stands for."""
        return Cause(Condition(self.feature, self.op, self.value), novel, self.difference)


def difference_candidates(
    base: Scene,
    surprised: Scene,
    *,
    usable: Callable[[Feature], bool],
    ranges: Mapping[Feature, tuple[float, float]],
    tolerance: Tolerance,
) -> tuple[Difference, ...]:
    """Every condition true in ``base`` and false in ``surprised``, best first.

    Sorted by existence before values, larger normalised differences first, then name; the
    surprised rule decides which are novel (:func:`select_causes`). Computed once per pair of
    scenes, so that many rules sharing a base scene cost one comparison between them.
    """
    found: list[Difference] = []
    band = tolerance.value
    low_tol, rel_tol = band.abs_tol, band.rel_tol
    for name in differing(base, surprised):
        old, new = base.get(name), surprised.get(name)
        if old is None or new is None:
            exists = feature(name, "exists")
            if usable(exists):
                op = Op.PRESENT if new is None else Op.ABSENT
                found.append(Difference((0, -1.0, name, "exists"), exists, op, 0.0, 1.0))
            continue
        if type(old) is Sensor and type(new) is Sensor:
            # The loop below for a sensor's one attribute, inlined: a scene may hold many.
            feat = feature(name, "value")
            if not usable(feat):
                continue
            was, now = old.value, new.value
            if not abs(now - was) > max(low_tol, rel_tol * abs(was)):
                continue
            low, high = ranges.get(feat, (min(was, now), max(was, now)))
            diff = abs(was - now) / max(high - low, abs(was - now))
            op = Op.LT if was < now else Op.GT
            found.append(Difference((1, -diff, name, "value"), feat, op, (was + now) / 2, diff))
            continue
        for attr in _attrs(old, new):
            # Relevance first: with many irrelevant sensors it is what rules most of them out.
            feat = feature(name, attr)
            if not usable(feat):
                continue
            a, b = old.get(attr), new.get(attr)
            assert a is not None and b is not None
            if not changed(tolerance.band(attr), a, b):
                continue
            low, high = ranges.get(feat, (min(a, b), max(a, b)))
            diff = abs(a - b) / max(high - low, abs(a - b))
            op = Op.LT if a < b else Op.GT
            found.append(Difference((1, -diff, name, attr), feat, op, (a + b) / 2, diff))
    found.sort(key=lambda item: item.rank)
    return tuple(found)


def select_causes(
    candidates: tuple[Difference, ...],
    mentioned: frozenset[str],
    limit: int,
    usable: Callable[[Feature], bool] | None = None,
) -> tuple[Cause, ...]:
    """The best ``limit`` causes for a rule whose conditions mention ``mentioned``.

    Novel causes (percepts not mentioned) come first; ordinary ones are returned only when no
    novel one exists, as the paper's analysis does. ``usable`` filters candidates further.
    """
    novel: list[Difference] = []
    ordinary: list[Difference] = []
    for candidate in candidates:
        if usable is not None and not usable(candidate.feature):
            continue
        if candidate.feature.percept not in mentioned:
            novel.append(candidate)
            if len(novel) == limit:
                break
        elif len(ordinary) < limit:
            ordinary.append(candidate)
    if novel:
        return tuple(candidate.cause(True) for candidate in novel)
    return tuple(candidate.cause(False) for candidate in ordinary)


def observed_consequence(
    cause: Condition, before: Scene, after: Scene, tolerance: Tolerance
) -> Prediction:
    """``P_X``: what the surprised step showed of the cause's percept.

    For a presence/absence cause, the percept's state after the action (Fig. 3: ``(White,~)``).
    For a value cause, the observed change of that feature (Fig. 4: ``(Red,↑)``); when it did not
    change beyond the dead-band, ``=`` (the observed constancy, so the pair's ``b`` rule still
    predicts something checkable); when the percept vanished, ``(X,~)``.
    """
    name = cause.feature.percept
    old, new = before.value(cause.feature), after.value(cause.feature)
    if cause.feature.attr == "exists" or old is None or new is None:
        return Prediction(feature(name, "exists"), Op.PRESENT if name in after else Op.ABSENT)
    step = direction(tolerance.band(cause.feature.attr), old, new)
    op = Op.GT if step > 0 else Op.LT if step < 0 else Op.EQ
    return Prediction(cause.feature, op)
