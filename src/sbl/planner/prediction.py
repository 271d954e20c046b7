"""Numeric scene prediction from learned rules: what the model expects an action to do.

Every rule records, for the percepts its predictions name, what the action did to each of their
features wherever the rule matched (``Rule.effects``, see ``sbl.learner.ChangeStats``): a
percept's change, and whether it stayed in view, regressed on the values it had before (its
``x`` and ``size``, shrunk toward the mean change while evidence is thin); how often it came
into view where it was not, and where. The expected next scene pools, per feature, the estimates
of every rule that matches the scene for the action, each weighted by its evidence:

- a percept in view stays unless the pooled chance that it stays, with "keep what is seen"
  counted as one more observation, is below one half; it moves by the pooled change;
- a percept not in view comes into view where the pooled chance is at least one half, at the
  pooled values it came in at;
- percepts no matching rule speaks about are assumed unchanged (the frame assumption).

Statistics saved before outcomes were kept (the running means over successes alone) are pooled
as before: each rule weighted by its smoothed success rate times its evidence.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

from sbl.contracts import ChangeLike, PredictiveModel, RuleLike, ScenePredictor
from sbl.percepts import BLOB_ATTRIBUTES, Blob, Percept, Scene, Sensor

__all__ = [
    "ChangeLike",
    "CompiledModel",
    "PredictiveModel",
    "RuleLike",
    "ScenePredictor",
    "predict_scene",
]

#: Ridge penalty of the regressions on a percept's own values, in observations: a slope counts
#: ``n / (n + SHRINK)`` of its least-squares value.
SHRINK = 3.0


def _reliability(rule: RuleLike) -> float:
    # Laplace-smoothed success rate: a new rule counts, a rule that keeps failing counts little.
    return (rule.successes + 1.0) / (rule.successes + rule.failures + 2.0)


# One rule's estimate of one feature, ready to pool. Where the percept is in view:
# (weight, mean, mean inputs, slopes, spreads) of the regression on its own values, or, for
# statistics without outcomes, (weight, stats). Where it is not: (weight, mean value after).
_Fit = tuple[float, float, tuple[float, ...], tuple[float, ...], tuple[float, ...], float, float]
_Legacy = tuple[float, ChangeLike]
_Appear = tuple[float, float]
_Effect = tuple[str, str, _Fit | None, _Legacy | None, _Appear | None]


def _own_inputs(percept: Percept) -> tuple[float, ...]:
    # The inputs ChangeStats' regressions were fitted on (sbl.learner.rules.own_inputs; a test
    # checks that the two agree).
    if isinstance(percept, Blob):
        return (percept.x, percept.x * percept.x, percept.size)
    return (percept.value,)


def _applied(attr: str, before: float, change: float) -> float:
    # A change as ChangeStats' outcomes measure it (sbl.learner.rules.apply_change): sizes in logs.
    if attr == "size":
        return (before + 1.0) * math.exp(change) - 1.0
    return before + change


def _fitted(fit: _Fit, inputs: tuple[float, ...]) -> float:
    mean, mean_in, slopes, spreads = fit[1], fit[2], fit[3], fit[4]
    value = mean
    for v, m, b, s in zip(inputs, mean_in, slopes, spreads, strict=False):
        value += b * min(max(v - m, -s), s)
    return value


class CompiledModel:
    """A snapshot of a model's rules with their effects weighed once, for many predictions.

    Planning predicts hundreds of scenes with a model that does not change meanwhile; weighing
    each rule's effects (and solving its regressions) once per plan instead of once per
    prediction is what makes it cheap.

    Args:
        model: The learned model.
        evidence_cap: Most observations one rule's estimate counts for, so that no single old
            rule outweighs every more specific one.
        keep_weight: How many observations "keep what is seen" counts for in a percept's chance
            of being there: where the rules know little, what is seen stays seen.
    """

    def __init__(
        self,
        model: PredictiveModel,
        *,
        evidence_cap: int = 10,
        keep_weight: float = 1.0,
        precision: float = 0.0,
    ) -> None:
        self._precision = precision
        self._model = model
        self._evidence_cap = evidence_cap
        self._keep_weight = keep_weight
        self._effects: dict[int, list[_Effect]] = {}

    def _weighed(self, rule: RuleLike) -> list[_Effect]:
        key = id(rule)
        effects = self._effects.get(key)
        if effects is None:
            effects = [
                effect
                for feature, stats in sorted(rule.effects.items())
                if (effect := self._effect(feature.percept, feature.attr, stats, rule)) is not None
            ]
            self._effects[key] = effects
        return effects

    def _effect(self, percept: str, attr: str, stats: ChangeLike, rule: RuleLike) -> _Effect | None:
        cap = self._evidence_cap
        moved: Any = getattr(stats, "moved", None)
        appeared_n: int = getattr(stats, "appeared_n", 0)
        fit: _Fit | None = None
        legacy: _Legacy | None = None
        appear: _Appear | None = None
        if moved is not None and moved.n > 0:
            slopes = moved.slopes(SHRINK)
            fit = (
                float(min(moved.n, cap)),
                moved.mean_out,
                moved.mean_in,
                slopes,
                moved.spreads(),
                float(moved.n),
                moved.residual(slopes),
            )
        if appeared_n > 0:
            appear = (float(min(appeared_n, cap)), getattr(stats, "appeared_mean", 0.0))
        if fit is None and appear is None:
            if stats.n <= 0:
                return None
            weight = _reliability(rule) * min(stats.n, cap)
            legacy = (weight, stats)
            appear = (weight, stats.mean_after)
        return (percept, attr, fit, legacy, appear)

    def predict(self, scene: Scene, action: str) -> Scene | None:
        """The expected scene after ``action`` (see :func:`predict_scene`)."""
        predicted = self.predict_with_presence(scene, action)
        return None if predicted is None else predicted[0]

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
        return self._pooled(scene, rules)

    def _pooled(self, scene: Scene, rules: Sequence[RuleLike]) -> tuple[Scene, dict[str, float]]:
        # Per percept and attribute: [total weight, weighted estimate].
        pooled: dict[str, dict[str, list[float]]] = {}
        inputs: dict[str, tuple[float, ...] | None] = {}
        fits: dict[tuple[str, str], list[tuple[float, float, float, float]]] = {}
        for rule in rules:
            for percept, attr, fit, legacy, appear in self._weighed(rule):
                if percept not in inputs:
                    now = scene.get(percept)
                    inputs[percept] = None if now is None else _own_inputs(now)
                own = inputs[percept]
                if own is not None:
                    if fit is not None and self._precision > 0.0:
                        spread = fits.setdefault((percept, attr), [])
                        spread.append((fit[0], fit[5], fit[6], _fitted(fit, own)))
                        continue
                    if fit is not None:
                        weight, estimate = fit[0], _fitted(fit, own)
                    elif legacy is not None:
                        weight, stats = legacy
                        if attr == "exists":
                            estimate = stats.mean_after
                        else:
                            start = scene.get(percept)
                            value = None if start is None else start.get(attr)
                            if value is None:
                                continue
                            estimate = stats.expected_delta(value)
                            if attr == "size":  # pooled in logs, as outcomes are
                                estimate = math.log(
                                    max(value + estimate + 1.0, 1e-9) / (value + 1.0)
                                )
                    else:
                        continue
                elif appear is not None:
                    weight, estimate = appear
                else:
                    continue
                acc = pooled.setdefault(percept, {}).setdefault(attr, [0.0, 0.0])
                acc[0] += weight
                acc[1] += weight * estimate
        kappa = self._precision
        for (percept, attr), entries in fits.items():
            prior = (sum(e[2] for e in entries) + 1e-9) / (sum(e[1] for e in entries) + 1e-9)
            acc = pooled.setdefault(percept, {}).setdefault(attr, [0.0, 0.0])
            for capped, n, residual, estimate in entries:
                weight = capped / ((residual + kappa * prior) / (n + kappa) + 1e-12)
                acc[0] += weight
                acc[1] += weight * estimate
        if not pooled:
            return scene, {}
        percepts: dict[str, Percept] = dict(scene.items())
        presence: dict[str, float] = {}
        keep = self._keep_weight
        for name in sorted(pooled):
            attrs = pooled[name]
            current = percepts.get(name)
            exists = attrs.get("exists")
            if exists is not None:
                seen = 1.0 if current is not None else 0.0
                chance = (exists[1] + keep * seen) / (exists[0] + keep)
                presence[name] = chance
                if chance < 0.5:
                    percepts.pop(name, None)
                    continue
            elif current is None:
                continue
            if current is not None:
                percepts[name] = _shifted(current, attrs)
            else:
                appeared = _appearing(attrs)
                if appeared is not None:
                    percepts[name] = appeared
        return Scene(percepts), presence


def predict_scene(
    model: PredictiveModel, scene: Scene, action: str, *, evidence_cap: int = 10
) -> Scene | None:
    """The scene the model expects after ``action`` in ``scene``; ``None`` if no rule applies.

    Estimates of several matching rules of one feature are pooled, each weighted by its evidence
    (capped at ``evidence_cap``); see :class:`CompiledModel`.
    """
    return CompiledModel(model, evidence_cap=evidence_cap).predict(scene, action)


def _shifted(current: Percept, attrs: dict[str, list[float]]) -> Percept:
    def moved(attr: str, value: float) -> float:
        acc = attrs.get(attr)
        return value if acc is None or acc[0] <= 0.0 else _applied(attr, value, acc[1] / acc[0])

    if isinstance(current, Sensor):
        return Sensor(moved("value", current.value))
    return Blob.trusted(
        max(0.0, moved("size", current.size)), moved("x", current.x), moved("y", current.y)
    )


def _appearing(attrs: dict[str, list[float]]) -> Percept | None:
    # A percept that comes into view takes the mean values it had when it came into view before.
    if "value" in attrs:
        acc = attrs["value"]
        return Sensor(acc[1] / acc[0])
    if all(attr in attrs for attr in BLOB_ATTRIBUTES):
        size, x, y = (attrs[a][1] / attrs[a][0] for a in BLOB_ATTRIBUTES)
        return Blob.trusted(max(0.0, size), x, y)
    return None
