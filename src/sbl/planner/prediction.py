"""Numeric scene prediction from learned rules: what the model expects an action to do.

Every rule records, for the percepts its predictions name, the mean before→after change and the
mean after value of each attribute over the times it held (``Rule.effects``). Applying the effects
of all rules that match a scene for an action gives the expected next scene; percepts no rule speaks
about are assumed unchanged (the frame assumption).
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Protocol

from sbl.percepts import BLOB_ATTRIBUTES, Blob, Feature, Percept, Scene, Sensor

__all__ = ["ChangeLike", "PredictiveModel", "RuleLike", "predict_scene"]


class ChangeLike(Protocol):
    """The running statistics one rule keeps about one feature (``sbl.learner.ChangeStats``)."""

    @property
    def n(self) -> int: ...
    @property
    def mean_delta(self) -> float: ...
    @property
    def mean_after(self) -> float: ...


class RuleLike(Protocol):
    """What prediction needs of a learned rule."""

    @property
    def successes(self) -> int: ...
    @property
    def failures(self) -> int: ...
    @property
    def effects(self) -> Mapping[Feature, ChangeLike]: ...


class PredictiveModel(Protocol):
    """A learned model that can say which of its rules apply to a scene and action."""

    def matching(self, scene: Scene, action: str) -> Sequence[RuleLike]: ...


@dataclass
class _Pooled:
    weight: float = 0.0
    delta: float = 0.0
    after: float = 0.0

    def add(self, weight: float, delta: float, after: float) -> None:
        self.weight += weight
        self.delta += weight * delta
        self.after += weight * after


def _reliability(rule: RuleLike) -> float:
    # Laplace-smoothed success rate: a new rule counts, a rule that keeps failing counts little.
    return (rule.successes + 1.0) / (rule.successes + rule.failures + 2.0)


def predict_scene(
    model: PredictiveModel, scene: Scene, action: str, *, evidence_cap: int = 10
) -> Scene | None:
    """The scene the model expects after ``action`` in ``scene``; ``None`` if no rule applies.

    Effects of several matching rules on one feature are pooled, each weighted by the rule's
    smoothed success rate times its evidence (``n``, capped at ``evidence_cap``).
    """
    rules = model.matching(scene, action)
    if not rules:
        return None
    pooled: dict[Feature, _Pooled] = {}
    for rule in rules:
        reliability = _reliability(rule)
        for feature, stats in rule.effects.items():
            if stats.n <= 0:
                continue
            weight = reliability * min(stats.n, evidence_cap)
            pooled.setdefault(feature, _Pooled()).add(weight, stats.mean_delta, stats.mean_after)
    if not pooled:
        return scene
    by_percept: dict[str, dict[str, _Pooled]] = {}
    for feature, acc in pooled.items():
        by_percept.setdefault(feature.percept, {})[feature.attr] = acc
    percepts: dict[str, Percept] = dict(scene.items())
    for name, attrs in sorted(by_percept.items()):
        _apply(percepts, name, attrs)
    return Scene(percepts)


def _apply(percepts: dict[str, Percept], name: str, attrs: Mapping[str, _Pooled]) -> None:
    current = percepts.get(name)
    exists = attrs.get("exists")
    present = exists.after / exists.weight >= 0.5 if exists is not None else current is not None
    if not present:
        percepts.pop(name, None)
        return
    if current is not None:
        percepts[name] = _shifted(current, attrs)
        return
    appeared = _appearing(attrs)
    if appeared is not None:
        percepts[name] = appeared


def _shifted(current: Percept, attrs: Mapping[str, _Pooled]) -> Percept:
    def moved(attr: str, value: float) -> float:
        acc = attrs.get(attr)
        return value if acc is None else value + acc.delta / acc.weight

    if isinstance(current, Sensor):
        return Sensor(moved("value", current.value))
    return Blob(max(0.0, moved("size", current.size)), moved("x", current.x), moved("y", current.y))


def _appearing(attrs: Mapping[str, _Pooled]) -> Percept | None:
    # A percept that comes into view takes the mean values it had when it appeared before.
    if "value" in attrs:
        acc = attrs["value"]
        return Sensor(acc.after / acc.weight)
    if all(attr in attrs for attr in BLOB_ATTRIBUTES):
        size, x, y = (attrs[a].after / attrs[a].weight for a in BLOB_ATTRIBUTES)
        return Blob(max(0.0, size), x, y)
    return None
