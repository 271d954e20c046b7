"""The outcome model: the expected next scene pooled from every matching rule's recorded outcomes.

Its rules' outcomes and how they are pooled are described in :mod:`sbl.planner.prediction`; it
is the search's predictor with ``planner.search.predictor = "outcomes"``.
"""

from __future__ import annotations

import math
import weakref
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sbl.contracts import ChangeLike, PredictiveModel, RuleLike
from sbl.percepts import (
    Blob,
    Percept,
    Scene,
    Sensor,
    apply_change,
    own_inputs,
)
from sbl.planner.prediction import (
    SHRINK,
    _Appear,
    _appearing,
    _Effect,
    _Fit,
    _fitted,
    _Legacy,
    _moved_percept,
    _PresencePredictor,
    _reliability,
)

__all__ = ["OutcomeModel"]


class OutcomeModel(_PresencePredictor):
    """A snapshot of a model's rules with their effects weighed once, for many predictions.

    Planning predicts hundreds of scenes with a model that does not change meanwhile; weighing
    each rule's effects (and solving its regressions) once per plan instead of once per
    prediction is what makes it cheap.

    Args:
        model: The learned model.
        evidence_cap: Most observations one rule's estimate counts for, so that no single old
            rule outweighs every more specific one.
        keep_weight: How many observations "keep what is seen" counts for in a percept's chance
            of being there: where the rules know little, what is seen stays seen (and what is
            not seen stays unseen).
        precision: Above 0, each rule's estimate is weighted by its evidence over its residual
            variance (shrunk toward the rules' common one by ``precision`` observations), so
            that a rule whose condition captures the situation counts more; 0 (the default):
            by evidence alone. Measured in ``benchmarks/model_prediction.py``'s terms, it helps
            on MiniGrid and not on the arena.
    """

    def __init__(
        self,
        model: PredictiveModel,
        *,
        evidence_cap: int = 30,
        keep_weight: float = 5.0,
        precision: float = 0.0,
    ) -> None:
        self._precision = precision
        self._model = model
        self._evidence_cap = evidence_cap
        self._keep_weight = keep_weight
        self._effects: dict[int, list[_Effect]] = {}
        self._cache = _cache_of(model, (evidence_cap, keep_weight, precision))
        self._shared = True

    def _weighed(self, rule: RuleLike) -> list[_Effect]:
        key = id(rule)
        effects = self._effects.get(key)
        if effects is None:
            # A learned rule's outcomes (empty until it matches after it is made, and in a model
            # saved before they were kept); a stand-in rule without them, its effects.
            recorded = getattr(rule, "outcomes", None)
            source = rule.effects if recorded is None else recorded
            effects = [
                effect
                for feature, stats in sorted(source.items())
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

    def predict_with_presence(
        self, scene: Scene, action: str
    ) -> tuple[Scene, dict[str, float]] | None:
        """The expected scene, and for each percept the rules speak of, how likely it is there.

        The scene keeps a percept whose chance is at least one half ("keep what is seen"
        counted); the chances let a planner prefer actions that may bring a wanted percept into
        view although they rarely do. For a percept out of view the chance given is the rules'
        own rate of its coming into view, without "keep what is seen": on seeds 0-5 of the
        visible goal (``tests/agent``) that reached 16 of 18 trials, with it 15.
        """
        rules = self._model.matching(scene, action)
        if not rules:
            return None
        if self._shared and getattr(rules[0], "id", None) is None:
            # Rules without ids (a stand-in model's) cannot be told apart from one plan to the
            # next: this compiled model keeps its own cache.
            self._cache, self._shared = _Cache(), False
        cache = self._cache
        key = (action, *(cache.version(rule) for rule in rules))
        plan = cache.plans.get(key, _UNKNOWN)
        if plan is _UNKNOWN:
            plan = cache.remember(key, self._plan(rules))
        if plan is None:  # statistics saved without outcomes: pooled as they always were
            return self._pooled(scene, rules)
        assert isinstance(plan, _Plan)
        return _apply_plan(plan, scene)

    def _rows(self, rule: RuleLike) -> _RuleRows | None:
        """One rule's fits and arrival rates as arrays (None: statistics without outcomes)."""
        cache = self._cache
        version = cache.version(rule)
        known = cache.rows.get(version[0])
        if known is not None and known[0] == version:
            return known[1]
        fits: list[list[float]] = []
        arrivals: list[list[float]] = []
        for percept, attr, fit, legacy, appear in self._weighed(rule):
            if legacy is not None:
                cache.rows[version[0]] = (version, None)
                return None
            code = float(cache.percept_id(percept))
            slot = float(_ATTR_ORDER.index(attr))
            if fit is not None:
                weight, mean, mean_in, slopes, spreads, n, residual = fit
                pad = (0.0,) * (_INPUTS - len(mean_in))
                fits.append(
                    [
                        code,
                        slot,
                        weight,
                        mean,
                        n,
                        residual,
                        *mean_in,
                        *pad,
                        *slopes,
                        *pad,
                        *(m - s for m, s in zip(mean_in, spreads, strict=True)),
                        *pad,
                        *(m + s for m, s in zip(mean_in, spreads, strict=True)),
                        *pad,
                    ]
                )
            if appear is not None:
                arrivals.append([code, slot, appear[0], appear[1]])
        rows = _RuleRows(
            np.array(fits, dtype=float).reshape(-1, 6 + 4 * _INPUTS),
            np.array(arrivals, dtype=float).reshape(-1, 4),
        )
        cache.rows[version[0]] = (version, rows)
        return rows

    def _plan(self, rules: Sequence[RuleLike]) -> _Plan | None:
        """These rules' estimates as arrays, pooled in a few numpy operations; None: old stats.

        Each rule's fit is a row (its mean, slopes and input range); a prediction clips the
        percept's inputs to each row's range, sums the rows per feature by weight and applies
        the result: what :meth:`_pooled` does rule by rule, at a fraction of the cost.
        """
        parts = [self._rows(rule) for rule in rules]
        if any(part is None for part in parts):
            return None
        present = [part for part in parts if part is not None]
        fits = np.concatenate([part.fits for part in present])
        arrivals = np.concatenate([part.arrivals for part in present])
        codes = np.concatenate([fits[:, 0], arrivals[:, 0]]).astype(np.intp)
        unique, local = np.unique(codes, return_inverse=True)
        names = tuple(self._cache.names[code] for code in unique.tolist())
        slots = len(_ATTR_ORDER)
        size = len(names) * slots
        fit_slot = local[: len(fits)] * slots + fits[:, 1].astype(np.intp)
        arrival_slot = local[len(fits) :] * slots + arrivals[:, 1].astype(np.intp)
        weights = self._fit_weights(fits, fit_slot, size)
        keep = self._keep_weight
        spoken = np.bincount(fit_slot, minlength=size) > 0
        prior = np.where(spoken & (np.arange(size) % slots == 0), keep, 0.0)
        total = np.bincount(fit_slot, weights, minlength=size) + prior
        come = np.bincount(arrival_slot, arrivals[:, 2], minlength=size)
        come_sum = np.bincount(arrival_slot, arrivals[:, 2] * arrivals[:, 3], minlength=size)
        arrival: list[tuple[float | None, float | None, Percept | None]] = []
        for index in range(len(names)):
            base = index * slots
            if come[base] <= 0.0:
                arrival.append((None, None, None))
                continue
            attrs = {
                attr: [float(come[base + a]), float(come_sum[base + a])]
                for a, attr in enumerate(_ATTR_ORDER)
                if a and come[base + a] > 0.0
            }
            # The scene takes the percept in only where it comes into view more often than not,
            # "keep what is seen" counted; the planner is told the rules' own rate, so that it
            # may try an action that sometimes brings a wanted percept into view.
            chance = float(come_sum[base] / (come[base] + keep))
            rate = float(come_sum[base] / come[base])
            arrival.append((chance, rate, _appearing(attrs, 1) if attrs else None))
        k = _INPUTS
        return _Plan(
            names=names,
            row_percept=local[: len(fits)],
            row_slot=fit_slot,
            row_weight=weights,
            mean=fits[:, 3],
            mean_in=fits[:, 6 : 6 + k],
            slopes=fits[:, 6 + k : 6 + 2 * k],
            low=fits[:, 6 + 2 * k : 6 + 3 * k],
            high=fits[:, 6 + 3 * k : 6 + 4 * k],
            total=np.where(total > 0.0, total, 1.0),
            prior=prior,
            spoken=tuple(spoken.tolist()),
            arrival=tuple(arrival),
        )

    def _fit_weights(
        self, fits: NDArray[np.float64], slot: NDArray[np.intp], size: int
    ) -> NDArray[np.float64]:
        capped = fits[:, 2]
        kappa = self._precision
        if kappa <= 0.0 or not len(fits):
            return capped
        # Precision: a rule whose fit leaves little unexplained counts more, its residual
        # variance shrunk toward the rules' common one while its evidence is thin; then scaled
        # back to observations, so that "keep what is seen" weighs the same as without.
        n, residual = fits[:, 4], fits[:, 5]
        common = (np.bincount(slot, residual, size) + 1e-9) / (np.bincount(slot, n, size) + 1e-9)
        raw = capped / ((residual + kappa * common[slot]) / (n + kappa) + 1e-12)
        scale = np.bincount(slot, capped, size) / np.maximum(np.bincount(slot, raw, size), 1e-300)
        return np.asarray(raw * scale[slot], dtype=float)

    def _pooled(self, scene: Scene, rules: Sequence[RuleLike]) -> tuple[Scene, dict[str, float]]:
        # Per percept and attribute: [total weight, weighted estimate].
        pooled: dict[str, dict[str, list[float]]] = {}
        inputs: dict[str, tuple[float, ...] | None] = {}
        fits: dict[tuple[str, str], list[tuple[float, float, float, float]]] = {}
        for rule in rules:
            for percept, attr, fit, legacy, appear in self._weighed(rule):
                if percept not in inputs:
                    now = scene.get(percept)
                    inputs[percept] = None if now is None else own_inputs(now)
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
        for (
            percept,
            attr,
        ), entries in fits.items():  # precision weighting, rule by rule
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
        keep = 0.0  # statistics over successes alone were always pooled without it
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
                appeared = _appearing(attrs, 1)
                if appeared is not None:
                    percepts[name] = appeared
        return Scene(percepts), presence


def _shifted(current: Percept, attrs: dict[str, list[float]]) -> Percept:
    def moved(attr: str, value: float) -> float:
        acc = attrs.get(attr)
        return value if acc is None or acc[0] <= 0.0 else apply_change(attr, value, acc[1] / acc[0])

    return _moved_percept(current, moved)


_ATTR_ORDER = ("exists", "size", "x", "y", "value")
_INPUTS = 3  # the most inputs a fit has (a blob's x, x², size)


@dataclass(frozen=True, slots=True, eq=False)
class _Plan:
    """The matching rules' fits of one (action, rules) as rows, and their pooling per slot.

    A slot is one feature of one percept: ``percept index * 5 + attribute index``.
    """

    names: tuple[str, ...]
    row_percept: NDArray[np.intp]
    row_slot: NDArray[np.intp]
    row_weight: NDArray[np.float64]
    mean: NDArray[np.float64]
    mean_in: NDArray[np.float64]
    slopes: NDArray[np.float64]
    low: NDArray[np.float64]
    high: NDArray[np.float64]
    total: NDArray[np.float64]  # per slot: the weights, "keep what is seen" included
    prior: NDArray[np.float64]  # per slot: the weight of "it stays" (exists slots)
    spoken: tuple[bool, ...]  # per slot: whether any rule estimates it
    # Per percept, where not in view: its chance of coming into view ("keep what is seen"
    # counted), the rules' own rate of it, and how it would look.
    arrival: tuple[tuple[float | None, float | None, Percept | None], ...]


def _apply_plan(plan: _Plan, scene: Scene) -> tuple[Scene, dict[str, float]]:
    names = plan.names
    if not names:
        return scene, {}
    current = [scene.get(name) for name in names]
    inputs = np.zeros((len(names), _INPUTS))
    for index, percept in enumerate(current):
        if percept is not None:
            own = own_inputs(percept)
            inputs[index, : len(own)] = own
    z = np.clip(inputs[plan.row_percept], plan.low, plan.high)
    estimates = plan.mean + ((z - plan.mean_in) * plan.slopes).sum(axis=1)
    sums = np.bincount(plan.row_slot, plan.row_weight * estimates, minlength=len(plan.total))
    pooled = ((sums + plan.prior) / plan.total).tolist()
    spoken = plan.spoken
    slots = len(_ATTR_ORDER)
    percepts: dict[str, Percept] = dict(scene.items())
    presence: dict[str, float] = {}
    for index, name in enumerate(names):
        now = current[index]
        base = index * slots
        if now is None:
            chance, rate, appeared = plan.arrival[index]
            if chance is None or rate is None:
                continue
            presence[name] = rate
            if chance >= 0.5 and appeared is not None:
                percepts[name] = appeared
            continue
        if spoken[base]:
            presence[name] = pooled[base]
            if pooled[base] < 0.5:
                del percepts[name]
                continue
        if isinstance(now, Sensor):
            if spoken[base + 4]:
                percepts[name] = Sensor(now.value + pooled[base + 4])
            continue
        size, x, y = now.size, now.x, now.y
        if spoken[base + 1]:
            size = apply_change("size", size, pooled[base + 1])
        if spoken[base + 2]:
            x += pooled[base + 2]
        if spoken[base + 3]:
            y += pooled[base + 3]
        percepts[name] = Blob.trusted(max(0.0, size), x, y)
    return Scene(percepts), presence


@dataclass(frozen=True, slots=True, eq=False)
class _RuleRows:
    """One rule's fits and arrivals, a row each.

    A fit row is ``[percept id, attribute, weight, mean, n, residual, mean inputs (3), slopes
    (3), low (3), high (3)]``, an arrival row ``[percept id, attribute, weight, value]``.
    """

    fits: NDArray[np.float64]
    arrivals: NDArray[np.float64]


_UNKNOWN = object()
_MOST_PLANS = 4096


class _Cache:
    """What a model's compiled predictions keep from one plan to the next.

    A rule's statistics change only when it is used, and every use counts a success or a
    failure, so ``(id, successes, failures)`` names one state of its statistics: its rows, and
    the plans of the rule sets it is in, stay valid until it is used again.
    """

    def __init__(self) -> None:
        self.rows: dict[object, tuple[tuple[object, ...], _RuleRows | None]] = {}
        self.plans: dict[tuple[object, ...], object] = {}
        self.ids: dict[str, int] = {}
        self.names: list[str] = []

    @staticmethod
    def version(rule: RuleLike) -> tuple[object, ...]:
        # Without an id (a stand-in model's rule, in a cache of its compiled model alone), the
        # object's identity names it.
        ident = getattr(rule, "id", None)
        return (id(rule) if ident is None else ident, rule.successes, rule.failures)

    def percept_id(self, name: str) -> int:
        code = self.ids.get(name)
        if code is None:
            code = self.ids[name] = len(self.names)
            self.names.append(name)
        return code

    def remember(self, key: tuple[object, ...], plan: _Plan | None) -> _Plan | None:
        if len(self.plans) >= _MOST_PLANS:  # the oldest half goes (dicts keep insertion order)
            for old in list(self.plans)[: _MOST_PLANS // 2]:
                del self.plans[old]
        self.plans[key] = plan
        return plan


_CACHES: weakref.WeakKeyDictionary[Any, dict[tuple[float, ...], _Cache]] = (
    weakref.WeakKeyDictionary()
)


def _cache_of(model: PredictiveModel, settings: tuple[float, ...]) -> _Cache:
    # Per model (kept only while the model lives) and per setting of the pooling.
    try:
        per_model = _CACHES.setdefault(model, {})
    except TypeError:  # a model that cannot be weakly referenced: this plan's alone
        return _Cache()
    cache = per_model.get(settings)
    if cache is None:
        cache = per_model[settings] = _Cache()
    return cache


# -- the pooling of the means over successes (the planner's default) --------------------
