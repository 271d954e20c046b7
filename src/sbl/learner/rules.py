"""Prediction rules (eq. 1): conditions → action → predictions, with their counters and effects.

A :class:`Rule` is a small mutable record: its expressions are frozen values, its counters grow as
it is used, and refinement (eqs. 9–10) replaces its ``conditions`` by a new tuple. ``conditions[0]``
is always ``C0``, the prerequisite: the presence (or absence) of the percept whose change the rule
was created for; later conditions follow in the order they were added.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Final, Literal

from sbl.learner.analysis import feature as shared_feature
from sbl.learner.expressions import (
    Condition,
    ConditionExpr,
    Prediction,
    PredictionExpr,
    complement,
    prediction_atoms,
)
from sbl.learner.operators import Tolerance
from sbl.percepts import BLOB_ATTRIBUTES, SENSOR_ATTRIBUTES, Blob, Feature, Scene

__all__ = [
    "RULES_KEY",
    "AbstractRule",
    "ChangeStats",
    "Rule",
    "RuleKind",
    "complementary",
    "format_rule",
    "rule_line",
    "rules_text",
]

RuleKind = Literal["single", "a", "b"]
"""``single``: eq. 4; ``a``: the pair's rule that keeps the old prediction (eqs. 5, 7, 9);
``b``: the pair's rule for the surprised situation, predicting ``P_X`` (eqs. 6, 8, 10)."""


@dataclass(frozen=True, slots=True)
class ChangeStats:
    """Running means over the observations where a rule matched and its prediction held.

    For an attribute (``size``, ``x``, ``y``, ``value``) the observations are those where the
    percept was there after the action; the change is measured on those where it was there before
    too (a percept coming into view has a value after but no change). For ``exists`` every
    observation counts, with values 1.0 (there) and 0.0 (not there): ``mean_after`` is then how
    often the percept was there after the action.

    Attributes:
        n: How many observations ``mean_after`` is over.
        mean_delta: Mean of ``after - before`` (0.0 while ``n_delta`` is 0).
        mean_after: Mean of the value after the action.
        n_delta: How many observations ``mean_delta`` is over (``n`` unless given).
    """

    n: int
    mean_delta: float
    mean_after: float
    n_delta: int = -1
    mean_before: float = 0.0
    m2_before: float = 0.0
    co_moment: float = 0.0

    def __post_init__(self) -> None:
        if self.n_delta < 0:
            object.__setattr__(self, "n_delta", self.n)

    def updated(self, before: float | None, after: float) -> ChangeStats:
        """These statistics with one more observation folded in (``before`` None: no change)."""
        n = self.n + 1
        mean_after = self.mean_after + (after - self.mean_after) / n
        if before is None:
            return ChangeStats(
                n,
                self.mean_delta,
                mean_after,
                self.n_delta,
                self.mean_before,
                self.m2_before,
                self.co_moment,
            )
        # Welford's updates, so that the change can be regressed on the value it starts from.
        n_delta = self.n_delta + 1
        delta = after - before
        d_before = before - self.mean_before
        mean_before = self.mean_before + d_before / n_delta
        mean_delta = self.mean_delta + (delta - self.mean_delta) / n_delta
        m2_before = self.m2_before + d_before * (before - mean_before)
        co_moment = self.co_moment + d_before * (delta - mean_delta)
        return ChangeStats(n, mean_delta, mean_after, n_delta, mean_before, m2_before, co_moment)

    def expected_delta(self, before: float) -> float:
        """The change expected from ``before``.

        It is the mean change, corrected by how it has varied with the starting value: a
        least-squares slope, shrunk while evidence is thin and applied only within two standard
        deviations of the values seen.
        """
        if self.n_delta < 3 or self.m2_before <= 1e-12:
            return self.mean_delta
        slope = self.co_moment / self.m2_before * (self.n_delta / (self.n_delta + 3.0))
        spread = 2.0 * math.sqrt(self.m2_before / self.n_delta)
        offset = min(max(before - self.mean_before, -spread), spread)
        return self.mean_delta + slope * offset


_EMPTY = ChangeStats(0, 0.0, 0.0, 0)


def fold_effects(
    effects: dict[Feature, ChangeStats], percepts: tuple[str, ...], before: Scene, after: Scene
) -> None:
    """Fold one observation of ``percepts`` (existence and every attribute) into ``effects``."""
    for name in percepts:
        old, new = before.get(name), after.get(name)
        exists = shared_feature(name, "exists")
        effects[exists] = effects.get(exists, _EMPTY).updated(
            1.0 if old is not None else 0.0, 1.0 if new is not None else 0.0
        )
        if new is None:
            continue
        same_kind = old is not None and type(old) is type(new)
        for attr in BLOB_ATTRIBUTES if isinstance(new, Blob) else SENSOR_ATTRIBUTES:
            value = new.get(attr)
            assert value is not None
            feature = shared_feature(name, attr)
            previous = old.get(attr) if same_kind and old is not None else None
            effects[feature] = effects.get(feature, _EMPTY).updated(previous, value)


@dataclass(eq=False, slots=True, kw_only=True)
class Rule:
    """``C0 ∧ … → ACTION → predictions``, with what it was learned from and how it fared.

    Built with keywords only: the record has too many fields of alike types for positions.

    Attributes:
        id: Unique, increasing in creation order; never reused.
        action: The action the rule is about.
        conditions: The conjuncts of the condition, ``C0`` first.
        predictions: What the rule predicts of the change ``before -> after``.
        p0: The change the rule's lineage was created for (eq. 4); with the action it keys the
            relevance table.
        px: The newly observed consequence ``P_X`` of a pair (eqs. 5–6), ``None`` for a single rule.
        kind: ``single``, or ``a`` / ``b`` of a complementary pair.
        sibling: The id of the other rule of the pair, ``None`` for a single rule.
        base_condition_scene: The scene before the observation the rule was made from.
        base_consequence_scene: The scene after it.
        tolerance: The dead-bands its tests use.
        successes: Uses whose prediction held.
        failures: Uses whose prediction failed.
        consecutive_failures: Failures since the last success.
        untested: A pair not used since it was made: its first failure is a contradiction.
        refinements: How many times the pair has been refined (eqs. 9–10), the same for both.
        effects: Per feature (existence and attributes) of each percept its predictions name,
            the running mean change and after-value over its successful observations, its
            creation included (see :class:`ChangeStats`).
    """

    id: int
    action: str
    conditions: tuple[ConditionExpr, ...]
    predictions: PredictionExpr
    p0: Prediction
    px: Prediction | None
    kind: RuleKind
    sibling: int | None
    base_condition_scene: Scene
    base_consequence_scene: Scene
    tolerance: Tolerance = field(repr=False)
    successes: int = 0
    failures: int = 0
    consecutive_failures: int = 0
    untested: bool = False
    refinements: int = 0
    effects: dict[Feature, ChangeStats] = field(default_factory=dict)

    @property
    def c0(self) -> Condition:
        """The prerequisite ``C0``, the first condition."""
        first = self.conditions[0]
        assert isinstance(first, Condition)
        return first

    @property
    def key(self) -> tuple[Feature, str]:
        """The relevance-table row this rule belongs to: (``P0``'s feature, action)."""
        return (self.p0.feature, self.action)

    _predicted_percepts: tuple[str, ...] = field(default=(), init=False, repr=False)

    def __post_init__(self) -> None:
        # Predictions never change after creation (refinement changes conditions only).
        atoms = prediction_atoms(self.predictions)
        self._predicted_percepts = tuple(sorted({atom.feature.percept for atom in atoms}))

    @property
    def predicted_percepts(self) -> tuple[str, ...]:
        """The percepts its predictions name, sorted."""
        return self._predicted_percepts

    @property
    def probability(self) -> float:
        """The empirical P(prediction | condition, action); 1.0 before any use."""
        used = self.successes + self.failures
        return 1.0 if used == 0 else self.successes / used

    def matches(self, scene: Scene) -> bool:
        """Whether every condition holds of ``scene``."""
        tolerance = self.tolerance
        return all(condition.holds(scene, tolerance) for condition in self.conditions)

    def predicts_ok(self, before: Scene, after: Scene) -> bool:
        """Whether the prediction holds of ``before -> after``."""
        return self.predictions.holds(before, after, self.tolerance)

    def copy(self, *, tolerance: Tolerance | None = None) -> Rule:
        """An independent copy (its own ``effects``), testing with ``tolerance`` if given."""
        return replace(
            self,
            tolerance=self.tolerance if tolerance is None else tolerance,
            effects=dict(self.effects),
        )

    def text(self, *, ascii: bool = False) -> str:
        """The rule in the paper's notation (or ASCII)."""
        return format_rule(self, ascii=ascii)

    def __str__(self) -> str:
        return format_rule(self)


def format_rule(rule: Rule | AbstractRule, *, ascii: bool = False) -> str:
    """``(Red,%,0) ∧ ¬(White,%,0) → FORWARD → ¬(Red,↑) ∧ (White,~)``.

    The ASCII form is ``(Red,%,0) ^ !(White,%,0) -> FORWARD -> !(Red,up) ^ (White,~)``.
    """
    if isinstance(rule, AbstractRule):
        conditions: tuple[ConditionExpr, ...] = (rule.c0,)
        predictions: PredictionExpr = rule.prediction
    else:
        conditions, predictions = rule.conditions, rule.predictions
    conj = " ^ " if ascii else " ∧ "
    arrow = " -> " if ascii else " → "
    left = conj.join(condition.text(ascii=ascii) for condition in conditions)
    return f"{left}{arrow}{rule.action.upper()}{arrow}{predictions.text(ascii=ascii)}"


def rule_line(rule: Rule, *, ascii: bool = False) -> str:
    """The rule as one line of a listing: id, text, and its record.

    >>> from sbl.learner import Learner
    >>> from sbl.percepts import Scene
    >>> learner = Learner()
    >>> small, big = (Scene.from_json({"Red": {"size": s, "x": 32, "y": 10}}) for s in (100, 150))
    >>> _ = learner.observe(small, "forward", big)
    >>> rule_line(learner.rules[0], ascii=True)
    '    1  (Red,%,0) -> FORWARD -> (Red,up)  [0 ok, 0 failed]'
    """
    counts = f"[{rule.successes} ok, {rule.failures} failed]"
    return f"{rule.id:>5}  {rule.text(ascii=ascii)}  {counts}"


#: The key to the notation of a rule listing (``rules.txt``): each line starts with ``#``.
RULES_KEY: Final[str] = """\
# Prediction rules learned by Surprise-Based Learning (Ranasinghe & Shen, ICDL 2009), one a line:
#   ID  CONDITION → ACTION → PREDICTION  [N ok, M failed]
# ID: the rule's number in model.json; [N ok, M failed]: how often its prediction came true and
# how often not since it was made. The condition is tested on the scene before the action, the
# prediction on the change the action makes.
# A condition atom is (PERCEPT,OPERATOR,VALUE); VALUE is the threshold the robot learned:
#   (Red,%,0)      Red is seen                 (Red,~,0)      Red is not seen
#   (Red,↑,900)    Red's size is above 900 px  (Red,↓,900)    below 900 px
#   (Red,↑=,900)   at least 900 px             (Red,↓=,900)   at most 900 px
#   (Red,=,900)    900 px, within the noise    (range,↓,0.5)  a sensor's value below 0.5
#   (Red,x↑,32)    Red's centre is right of image column 32; (Red,y↑,10) below row 10 (y grows
#                  downward, x to the right; sizes and positions in camera pixels)
# A prediction atom is (PERCEPT,CHANGE):
#   (Red,%)  Red is seen after   (Red,~)  Red is gone after
#   (Red,↑)  its size grows      (Red,↓)  shrinks   (Red,=)  stays (within the noise)
#   (Red,↑=) does not shrink     (Red,↓=) does not grow
#   (Red,x↑) it moves right      (Red,x↓) left      (Red,y↑) down   (Red,y↓) up
#   (Red,x=) it stays put across, (Red,x↑=) does not move left, (Red,x↓=) not right;
#   y=, y↑=, y↓= the same up and down. In a condition, (Red,x↓=,32) etc. compare with a value.
# ¬ not, ∧ and, ∨ or. ASCII listings (sbl learn --ascii) write ! ^ v -> and up, down, x+, x-.
# Example: 7  (Red,%,0) ∧ (Red,↓,1250) → FORWARD → (Red,↑)  [8 ok, 0 failed]
#   rule 7: where Red is seen and is smaller than 1250 px, moving forward makes it bigger;
#   that came true all 8 times it was tested.
"""


def rules_text(rules: Sequence[Rule], *, ascii: bool = False) -> str:
    """A rule listing as ``rules.txt`` holds it: :data:`RULES_KEY`, then one :func:`rule_line` each.

    >>> lines = rules_text([]).splitlines()
    >>> lines[0].startswith("# Prediction rules"), all(line.startswith("#") for line in lines)
    (True, True)
    """
    return RULES_KEY + "".join(rule_line(rule, ascii=ascii) + "\n" for rule in rules)


def complementary(rule: Rule, sibling: Rule) -> bool:
    """Whether the pair's conditions are ``C0 ∧ φ`` and ``C0 ∧ ¬(φ)`` (eqs. 5–10), either way.

    ``¬(φ)`` is :func:`~sbl.learner.expressions.complement`'s, the one way a complement is made.
    """
    if rule.c0 != sibling.c0:
        return False
    for first, second in ((rule, sibling), (sibling, rule)):
        phi = first.conditions[1:]
        if phi and second.conditions[1:] == complement(phi):
            return True
    return False


@dataclass(frozen=True, slots=True)
class AbstractRule:
    """``C0 → ACTION → prediction`` (eq. 11): the feature transition a planner chains.

    Attributes:
        c0: The prerequisite.
        action: The action.
        prediction: ``P_X`` of a pair, or ``P0`` of a single rule.
        source: The id of the rule it was abstracted from (for a pair, its ``b`` rule, whose
            ``effects`` measure ``P_X``).
    """

    c0: Condition
    action: str
    prediction: Prediction
    source: int

    def __str__(self) -> str:
        return format_rule(self)
