"""The compiled model, the planner's default predictor: each rule's running means where it held.

See :mod:`sbl.planner.prediction` for what the predictors read and how they differ.
"""

from __future__ import annotations

from collections.abc import Mapping

from sbl.contracts import ChangeLike, PredictiveModel, RuleLike
from sbl.counting import success_ratio
from sbl.percepts import Percept, Scene
from sbl.planner.prediction import (
    _appearing,
    _moved_percept,
    _PresencePredictor,
)

__all__ = ["CompiledModel", "predict_scene"]


# One rule's effects, ready to pool: (percept, attribute, weight, statistics).
_MeanEffect = tuple[str, str, float, ChangeLike]


class CompiledModel(_PresencePredictor):
    """A snapshot of a model's rules with their effects weighed once, for many predictions.

    Planning predicts hundreds of scenes with a model that does not change meanwhile; weighing
    each rule's effects once per plan instead of once per prediction is what makes it cheap.
    """

    def __init__(self, model: PredictiveModel, *, evidence_cap: int = 10) -> None:
        self._model = model
        self._evidence_cap = evidence_cap
        self._effects: dict[int, list[_MeanEffect]] = {}

    def _weighed(self, rule: RuleLike) -> list[_MeanEffect]:
        key = id(rule)
        effects = self._effects.get(key)
        if effects is None:
            reliability = success_ratio(rule.successes, rule.failures)
            effects = [
                (
                    feature.percept,
                    feature.attr,
                    reliability * min(stats.n, self._evidence_cap),
                    stats,
                )
                for feature, stats in sorted(rule.effects.items())
                if stats.n > 0
            ]
            self._effects[key] = effects
        return effects

    def predict_with_presence(
        self, scene: Scene, action: str
    ) -> tuple[Scene, dict[str, float]] | None:
        """The expected scene, and for each percept the rules speak of, how likely it is there.

        The scene keeps a percept whose chance is at least one half; the chances let a planner
        prefer actions that may bring a wanted percept into view although they rarely do.
        """
        rules = self._model.matching(scene, action)
        if not rules:
            return None
        pooled: dict[str, dict[str, list[float]]] = {}
        for rule in rules:
            for percept, attr, weight, stats in self._weighed(rule):
                acc = pooled.setdefault(percept, {}).setdefault(attr, [0.0, 0.0, 0.0])
                now = scene.get(percept)
                start = None if now is None else now.get(attr)
                delta = stats.mean_delta if start is None else stats.expected_delta(start)
                acc[0] += weight
                acc[1] += weight * delta
                acc[2] += weight * stats.mean_after
        if not pooled:
            return scene, {}
        # Only the percepts the rules speak of change: the rest of the scene is shared.
        changes: dict[str, Percept | None] = {}
        presence: dict[str, float] = {}
        get = scene.get
        for name in sorted(pooled):
            exists = pooled[name].get("exists")
            if exists is not None:
                presence[name] = exists[2] / exists[0]
            current = get(name)
            local: dict[str, Percept] = {} if current is None else {name: current}
            _mean_apply(local, name, pooled[name])
            changes[name] = local.get(name)
        return scene.updated(changes), presence


def predict_scene(
    model: PredictiveModel, scene: Scene, action: str, *, evidence_cap: int = 10
) -> Scene | None:
    """The scene the model expects after ``action`` in ``scene``; ``None`` if no rule applies.

    Effects of several matching rules on one feature are pooled, each weighted by the rule's
    smoothed success rate times its evidence (``n``, capped at ``evidence_cap``).
    """
    return CompiledModel(model, evidence_cap=evidence_cap).predict(scene, action)


# Pooled statistics of one attribute: [total weight, weighted change, weighted after value].
_MeanPool = list[float]


def _mean_apply(percepts: dict[str, Percept], name: str, attrs: Mapping[str, _MeanPool]) -> None:
    current = percepts.get(name)
    exists = attrs.get("exists")
    present = exists[2] / exists[0] >= 0.5 if exists is not None else current is not None
    if not present:
        percepts.pop(name, None)
        return
    if current is not None:
        percepts[name] = _mean_shifted(current, attrs)
        return
    appeared = _appearing(attrs, 2)
    if appeared is not None:
        percepts[name] = appeared


def _mean_shifted(current: Percept, attrs: Mapping[str, _MeanPool]) -> Percept:
    def moved(attr: str, value: float) -> float:
        acc = attrs.get(attr)
        return value if acc is None else value + acc[1] / acc[0]

    return _moved_percept(current, moved)
