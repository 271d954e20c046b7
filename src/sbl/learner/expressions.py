"""Conditions and predictions of rules: small frozen values, each with a one-line meaning.

A :class:`Condition` ``(feature, op, value)`` is a test on one scene (eq. 2); a
:class:`Prediction` ``(feature, op)`` is a test on the change from the scene before an action to
the one after it (eq. 3). They combine with :class:`CondNot` / :class:`CondAnd` and
:class:`PredNot` / :class:`PredAnd` / :class:`PredOr`, as eqs. 5–10 need.

Printing follows the paper: ``(Red,%,0)``, ``(Red,↓,1250)`` (Red's size below 1250),
``(Red,x↓,32)``, ``(range,↑,0.5)``; predictions ``(Red,↑)``, ``(Red,y↑)``, ``(White,%)``. In a
prediction, the negation of a presence or absence prints as its opposite (``¬(White,~)`` is
``(White,%)``). The ASCII form writes ``^`` for ∧, ``v`` for ∨, ``!`` for ¬, ``up``/``down`` for
↑/↓ on sizes and values and ``x+``/``x-`` on locations.

>>> from sbl.percepts import Feature
>>> red_big = Condition(Feature("Red", "size"), Op.LT, 1250.5)
>>> red_big.text(), red_big.text(ascii=True)
('(Red,↓,1250)', '(Red,down,1250)')
>>> PredNot(Prediction(Feature("White", "exists"), Op.ABSENT)).text()
'(White,%)'
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from sbl.errors import ModelError
from sbl.learner.operators import (
    EXISTENCE_OPS,
    Op,
    Tolerance,
    compare_change,
    compare_value,
    symbol,
)
from sbl.percepts import Feature, Scene

__all__ = [
    "CondAnd",
    "CondNot",
    "CondOr",
    "Condition",
    "ConditionExpr",
    "PredAnd",
    "PredNot",
    "PredOr",
    "Prediction",
    "PredictionExpr",
    "complement",
    "condition_atoms",
    "condition_depth",
    "evaluate",
    "format_number",
    "prediction_atoms",
]


def format_number(value: float) -> str:
    """A compact number: integers without ``.0``, otherwise four significant digits.

    >>> format_number(1250.0), format_number(0.5), format_number(12345.6), format_number(1/3)
    ('1250', '0.5', '12346', '0.3333')
    """
    if math.isfinite(value) and value == int(value):
        return str(int(value))
    text = f"{value:.4g}"
    if "e" in text and abs(value) >= 1:
        return str(round(value))
    return text


def _check(feature: Feature, op: Op) -> None:
    if (feature.attr == "exists") != (op in EXISTENCE_OPS):
        raise ModelError(f"operator {op.value!r} does not apply to feature {feature}")


@dataclass(frozen=True, slots=True)
class Condition:
    """``(feature, op, value)``: the percept is present or absent, or its value compares so.

    ``ModelError`` if ``op`` does not fit the feature (``%``/``~`` go with ``exists`` only).
    """

    feature: Feature
    op: Op
    value: float = 0.0

    def __post_init__(self) -> None:
        _check(self.feature, self.op)

    def holds(self, scene: Scene, tolerance: Tolerance) -> bool:
        """Whether the condition is true of ``scene`` (a value test of an absent percept is not)."""
        if self.op is Op.PRESENT:
            return self.feature.percept in scene
        if self.op is Op.ABSENT:
            return self.feature.percept not in scene
        value = scene.value(self.feature)
        band = tolerance.band(self.feature.attr)
        return value is not None and compare_value(self.op, value, self.value, band)

    def text(self, *, ascii: bool = False) -> str:
        """``(Red,↓,1250)``; existence tests print their value as ``0``, as in the paper."""
        op = symbol(self.op, self.feature.attr, ascii=ascii)
        return f"({self.feature.percept},{op},{format_number(self.value)})"


@dataclass(frozen=True, slots=True)
class CondNot:
    """``¬term``: true where ``term`` is false."""

    term: ConditionExpr

    def holds(self, scene: Scene, tolerance: Tolerance) -> bool:
        """Whether ``term`` is false of ``scene``."""
        return not self.term.holds(scene, tolerance)

    def text(self, *, ascii: bool = False) -> str:
        """``¬(White,%,0)``, or ``¬((A) ∧ (B))`` for a group."""
        inner = self.term.text(ascii=ascii)
        neg = "!" if ascii else "¬"
        return neg + (inner if isinstance(self.term, Condition) else f"({inner})")


@dataclass(frozen=True, slots=True)
class CondAnd:
    """``t1 ∧ t2 ∧ …``: true where every term is."""

    terms: tuple[ConditionExpr, ...]

    def holds(self, scene: Scene, tolerance: Tolerance) -> bool:
        """Whether every term is true of ``scene``."""
        return all(term.holds(scene, tolerance) for term in self.terms)

    def text(self, *, ascii: bool = False) -> str:
        """The terms joined by ``∧`` (``^``)."""
        return (" ^ " if ascii else " ∧ ").join(term.text(ascii=ascii) for term in self.terms)


@dataclass(frozen=True, slots=True)
class CondOr:
    """``t1 ∨ t2 ∨ …``: true where some term is.

    It is the complement of a conjunction that holds a negated group, by De Morgan, so that no
    negation nests inside another negation's group.
    """

    terms: tuple[ConditionExpr, ...]

    def holds(self, scene: Scene, tolerance: Tolerance) -> bool:
        """Whether some term is true of ``scene``."""
        return any(term.holds(scene, tolerance) for term in self.terms)

    def text(self, *, ascii: bool = False) -> str:
        """``((A) ∨ (B ∧ C))``: the terms joined by ``∨`` (``v``), always in parentheses."""
        parts = []
        for term in self.terms:
            inner = term.text(ascii=ascii)
            parts.append(f"({inner})" if isinstance(term, CondAnd) else inner)
        return "(" + (" v " if ascii else " ∨ ").join(parts) + ")"


ConditionExpr = Condition | CondNot | CondAnd | CondOr


def evaluate(
    expr: ConditionExpr, scene: Scene, tolerance: Tolerance, memo: dict[int, bool]
) -> bool:
    """``expr.holds(scene, tolerance)``, with each atom's truth kept in ``memo``.

    ``memo`` is one scene's, by the atom's identity: the rules of a lineage share their atoms, so
    matching them all tests each atom once.
    """
    if isinstance(expr, Condition):
        key = id(expr)
        truth = memo.get(key)
        if truth is None:
            truth = memo[key] = expr.holds(scene, tolerance)
        return truth
    if isinstance(expr, CondNot):
        return not evaluate(expr.term, scene, tolerance, memo)
    if isinstance(expr, CondAnd):
        return all(evaluate(term, scene, tolerance, memo) for term in expr.terms)
    return any(evaluate(term, scene, tolerance, memo) for term in expr.terms)


def _literal(expr: ConditionExpr) -> bool:
    return isinstance(expr, Condition) or (
        isinstance(expr, CondNot) and isinstance(expr.term, Condition)
    )


def _negated(expr: ConditionExpr) -> tuple[ConditionExpr, ...]:
    """The negation of ``expr`` as conjuncts, with no negation nested in a negated group."""
    if isinstance(expr, Condition):
        return (CondNot(expr),)
    if isinstance(expr, CondNot):  # ¬¬x is x; a group of x becomes conjuncts
        return expr.term.terms if isinstance(expr.term, CondAnd) else (expr.term,)
    if isinstance(expr, CondOr):  # ¬(a ∨ b) is ¬a ∧ ¬b
        return tuple(term for inner in expr.terms for term in _negated(inner))
    if all(_literal(term) for term in expr.terms):
        return (CondNot(expr),)
    # ¬(a ∧ b) is ¬a ∨ ¬b, once a negated group would otherwise nest inside this one.
    options = tuple(
        parts[0] if len(parts) == 1 else CondAnd(parts)
        for parts in (_negated(term) for term in expr.terms)
    )
    return (CondOr(options),)


def complement(phi: tuple[ConditionExpr, ...]) -> tuple[ConditionExpr, ...]:
    """The conjuncts of ``¬(φ)`` for the conjunction ``φ`` (eqs. 6, 8, 10), simplified.

    The one maker of complements: the learner's pairs and refinements, and the check that a
    loaded pair is complementary (:func:`sbl.learner.rules.complementary`), all use it.

    ``¬(a)`` for one atom and ``¬(a ∧ b)`` for literals print as in the paper; a double negation
    is removed, and a group that holds a negated group is turned by De Morgan into an ``∨`` of
    the negated terms, so that a condition never nests one negation inside another's group.

    >>> from sbl.percepts import Feature
    >>> white = Condition(Feature("White", "exists"), Op.PRESENT)
    >>> red = Condition(Feature("Red", "size"), Op.LT, 1250.5)
    >>> [c.text() for c in complement((white,))]
    ['¬(White,%,0)']
    >>> [c.text() for c in complement((CondNot(white), red))]
    ['¬(¬(White,%,0) ∧ (Red,↓,1250))']
    >>> [c.text() for c in complement((CondNot(CondAnd((white, red))), red))]
    ['(((White,%,0) ∧ (Red,↓,1250)) ∨ ¬(Red,↓,1250))']
    """
    if not phi:
        raise ModelError("complement: an empty condition has no complement here")
    return _negated(phi[0] if len(phi) == 1 else CondAnd(phi))


def condition_depth(expr: ConditionExpr) -> int:
    """How many negations nest inside another negation in ``expr`` (0 for ``¬(a)``)."""

    def depth(e: ConditionExpr) -> int:  # negations on the deepest path
        if isinstance(e, Condition):
            return 0
        if isinstance(e, CondNot):
            return 1 + depth(e.term)
        return max(depth(term) for term in e.terms)

    return max(0, depth(expr) - 1)


@dataclass(frozen=True, slots=True)
class Prediction:
    """``(feature, op)``: afterwards the percept is present or absent, or its value changed so.

    ``ModelError`` if ``op`` does not fit the feature (``%``/``~`` go with ``exists`` only).
    """

    feature: Feature
    op: Op

    def __post_init__(self) -> None:
        _check(self.feature, self.op)

    def holds(self, before: Scene, after: Scene, tolerance: Tolerance) -> bool:
        """Whether ``before -> after`` shows the predicted state or change."""
        if self.op is Op.PRESENT:
            return self.feature.percept in after
        if self.op is Op.ABSENT:
            return self.feature.percept not in after
        old, new = before.value(self.feature), after.value(self.feature)
        band = tolerance.band(self.feature.attr)
        return old is not None and new is not None and compare_change(self.op, old, new, band)

    def text(self, *, ascii: bool = False) -> str:
        """``(Red,↑)``, ``(Red,y↑)``, ``(White,%)``."""
        return f"({self.feature.percept},{symbol(self.op, self.feature.attr, ascii=ascii)})"


@dataclass(frozen=True, slots=True)
class PredNot:
    """``¬term``: true where ``term`` is false."""

    term: PredictionExpr

    def holds(self, before: Scene, after: Scene, tolerance: Tolerance) -> bool:
        """Whether ``term`` is false of ``before -> after``."""
        return not self.term.holds(before, after, tolerance)

    def text(self, *, ascii: bool = False) -> str:
        """``¬(Red,↑)``; the negation of a presence prints as the absence and vice versa."""
        term = self.term
        if isinstance(term, Prediction) and term.op in EXISTENCE_OPS:
            opposite = Op.ABSENT if term.op is Op.PRESENT else Op.PRESENT
            return Prediction(term.feature, opposite).text(ascii=ascii)
        inner = term.text(ascii=ascii)
        neg = "!" if ascii else "¬"
        return neg + (inner if isinstance(term, Prediction | PredNot) else f"({inner})")


def _grouped(term: PredictionExpr, ascii: bool) -> str:
    inner = term.text(ascii=ascii)
    return inner if isinstance(term, Prediction | PredNot) else f"({inner})"


@dataclass(frozen=True, slots=True)
class PredAnd:
    """``t1 ∧ t2 ∧ …``: true where every term is."""

    terms: tuple[PredictionExpr, ...]

    def holds(self, before: Scene, after: Scene, tolerance: Tolerance) -> bool:
        """Whether every term holds of ``before -> after``."""
        return all(term.holds(before, after, tolerance) for term in self.terms)

    def text(self, *, ascii: bool = False) -> str:
        """The terms joined by ``∧`` (``^``), compound terms in parentheses."""
        return (" ^ " if ascii else " ∧ ").join(_grouped(term, ascii) for term in self.terms)


@dataclass(frozen=True, slots=True)
class PredOr:
    """``t1 ∨ t2 ∨ …``: true where some term is."""

    terms: tuple[PredictionExpr, ...]

    def holds(self, before: Scene, after: Scene, tolerance: Tolerance) -> bool:
        """Whether some term holds of ``before -> after``."""
        return any(term.holds(before, after, tolerance) for term in self.terms)

    def text(self, *, ascii: bool = False) -> str:
        """The terms joined by ``∨`` (``v``), compound terms in parentheses."""
        return (" v " if ascii else " ∨ ").join(_grouped(term, ascii) for term in self.terms)


PredictionExpr = Prediction | PredNot | PredAnd | PredOr


def prediction_atoms(expr: PredictionExpr) -> tuple[Prediction, ...]:
    """Every atom of ``expr``, left to right."""
    if isinstance(expr, Prediction):
        return (expr,)
    if isinstance(expr, PredNot):
        return prediction_atoms(expr.term)
    return tuple(atom for term in expr.terms for atom in prediction_atoms(term))


def condition_atoms(expr: ConditionExpr) -> tuple[Condition, ...]:
    """Every atom of ``expr``, left to right."""
    if isinstance(expr, Condition):
        return (expr,)
    if isinstance(expr, CondNot):
        return condition_atoms(expr.term)
    return tuple(atom for term in expr.terms for atom in condition_atoms(term))
