"""Numeric scene prediction from learned rules: what the model expects an action to do.

Every rule records what the action did to each percept in view wherever the rule matched, held
or not (``Rule.outcomes``, the outcome fields of ``sbl.learner.ChangeStats``): a percept's change
(sizes as log ratios), and whether it stayed in view, regressed on the values it had before (its
``x``, ``x²`` and ``size``; shrunk toward the mean change while evidence is thin, and applied only
within the range of what the rule has seen); how often a percept came into view where it was not,
and where. The expected next scene pools, per feature, the estimates of every rule that matches
the scene for the action, each weighted by its evidence (capped):

- a percept in view stays unless its pooled chance of staying, with "keep what is seen" counted
  as ``keep_weight`` more observations, is below one half; it moves by the pooled change;
- a percept not in view comes into view where its pooled chance (again with "keep what is
  seen") is at least one half, at the pooled values it came in at;
- percepts no matching rule speaks about are assumed unchanged (the frame assumption).

Two predictors read those records, each in a module of its own; this one holds what they share.
:class:`~sbl.planner.compiled.CompiledModel`, the planner's default, pools each rule's running means
over the observations where its prediction *held* (each rule weighted by its smoothed success rate
times its evidence), as it always has. :class:`~sbl.planner.outcomes.OutcomeModel` pools the
outcomes as described above: on 40 seeds of ``benchmarks/model_prediction.py`` it predicts the arena
at 0.68 after 1,000 actions where ``CompiledModel`` scores 1.07 ("nothing changes" 1.06), but the
planner as it is, tuned on the old model, did worse with it (visible goal 7.40x the oracle against
4.42x, 69 of 80 later trials reached against 76), so it is not yet the default
(``planner.search.predictor = "outcomes"`` chooses it): the planner work of issue 20 is to follow
it.

In :class:`OutcomeModel` the rules that match, not the scene, decide which estimates are
pooled, so the pooling of each (action, matching rules) is laid out once as numpy rows and reused
for every scene they match.
Statistics saved before outcomes were kept (running means over successes alone) are pooled as
they were: each rule weighted by its smoothed success rate times its evidence.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence

from sbl.contracts import ChangeLike, RuleLike
from sbl.counting import success_ratio
from sbl.percepts import BLOB_ATTRIBUTES, Blob, Percept, Scene, Sensor

__all__ = ["SHRINK"]

#: Ridge penalty of the regressions on a percept's own values, in observations: a slope counts
#: ``n / (n + SHRINK)`` of its least-squares value.
SHRINK = 3.0


def _reliability(rule: RuleLike) -> float:
    # A new rule counts, a rule that keeps failing counts little.
    return success_ratio(rule.successes, rule.failures)


# One rule's estimate of one feature, ready to pool. Where the percept is in view:
# (weight, mean, mean inputs, slopes, spreads) of the regression on its own values, or, for
# statistics without outcomes, (weight, stats). Where it is not: (weight, mean value after).
_Fit = tuple[float, float, tuple[float, ...], tuple[float, ...], tuple[float, ...], float, float]
_Legacy = tuple[float, ChangeLike]
_Appear = tuple[float, float]
_Effect = tuple[str, str, _Fit | None, _Legacy | None, _Appear | None]


def _fitted(fit: _Fit, inputs: tuple[float, ...]) -> float:
    mean, mean_in, slopes, spreads = fit[1], fit[2], fit[3], fit[4]
    value = mean
    for v, m, b, s in zip(inputs, mean_in, slopes, spreads, strict=False):
        value += b * min(max(v - m, -s), s)
    return value


class _PresencePredictor:
    # What the models below share: a scene predicted is the first half of predict_with_presence.

    def predict(self, scene: Scene, action: str) -> Scene | None:
        """The expected scene after ``action`` (see :func:`predict_scene`)."""
        predicted = self.predict_with_presence(scene, action)
        return None if predicted is None else predicted[0]

    def predict_with_presence(
        self, scene: Scene, action: str
    ) -> tuple[Scene, dict[str, float]] | None:
        """The expected scene, and for each percept the rules speak of, how likely it is there."""
        raise NotImplementedError


def _moved_percept(current: Percept, moved: Callable[[str, float], float]) -> Percept:
    # The percept with each attribute moved as ``moved(attr, value)`` says (a size stays >= 0).
    if isinstance(current, Sensor):
        return Sensor(moved("value", current.value))
    return Blob.trusted(
        max(0.0, moved("size", current.size)),
        moved("x", current.x),
        moved("y", current.y),
    )


def _appearing(attrs: Mapping[str, Sequence[float]], total: int) -> Percept | None:
    # A percept that comes into view takes the mean values it had when it appeared before:
    # each attribute's pooled ``[weight, ..., weighted value at index total]``.
    if "value" in attrs:
        acc = attrs["value"]
        return Sensor(acc[total] / acc[0])
    if all(attr in attrs for attr in BLOB_ATTRIBUTES):
        size, x, y = (attrs[a][total] / attrs[a][0] for a in BLOB_ATTRIBUTES)
        return Blob.trusted(max(0.0, size), x, y)
    return None
