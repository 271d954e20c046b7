"""Invariants of a learned model, checked one by one with readable messages (like ``check_env``).

>>> from sbl.learner import Learner
>>> check_learner(Learner())
[]
"""

from __future__ import annotations

from sbl.learner.expressions import Condition, complement
from sbl.learner.learner import Learner
from sbl.learner.operators import Op
from sbl.learner.rules import Rule

__all__ = ["check_learner"]


def check_learner(learner: Learner) -> list[str]:
    """Every broken invariant of ``learner``, one message each; empty when it is sound."""
    problems: list[str] = []
    rules = learner.rules
    problems += _check_ids(learner, rules)
    for rule in rules:
        problems += [f"rule {rule.id}: {message}" for message in _check_rule(learner, rule)]
    return problems


def _check_ids(learner: Learner, rules: list[Rule]) -> list[str]:
    problems = []
    ids = [rule.id for rule in rules]
    if ids != sorted(set(ids)):
        problems.append(f"rule ids are not increasing: {ids}")
    if ids and ids[-1] >= learner._next_id:
        problems.append(f"rule id {ids[-1]} is not below next_id {learner._next_id}")
    indexed = sorted(rid for by_id in learner._by_action.values() for rid in by_id)
    if indexed != ids:
        problems.append("the by-action index does not hold exactly the active rules")
    keyed = sorted(rid for by_id in learner._by_key.values() for rid in by_id)
    if keyed != ids:
        problems.append("the by-row index does not hold exactly the active rules")
    return problems


def _check_rule(learner: Learner, rule: Rule) -> list[str]:
    problems = []
    c0 = rule.conditions[0]
    if not isinstance(c0, Condition) or c0.op not in (Op.PRESENT, Op.ABSENT):
        problems.append("its first condition is not a presence or absence (C0)")
    elif c0.feature.percept != rule.p0.feature.percept:
        problems.append(f"C0 {c0.text()} is about another percept than P0 {rule.p0.text()}")
    if not rule.matches(rule.base_condition_scene):
        problems.append("it does not match its base-condition-scene")
    if not rule.predicts_ok(rule.base_condition_scene, rule.base_consequence_scene):
        problems.append("its prediction does not hold of its base scenes")
    if not learner.relevance.is_relevant(*rule.key):
        problems.append(f"it belongs to an irrelevant row {rule.key[0]}:{rule.key[1]}")
    if min(rule.successes, rule.failures, rule.consecutive_failures) < 0:
        problems.append("a counter is negative")
    if rule.consecutive_failures > rule.failures:
        problems.append("more consecutive failures than failures")
    for feature, stats in sorted(rule.effects.items()):
        if stats.n < 1 or not 0 <= stats.n_delta <= stats.n:
            problems.append(f"effects of {feature}: counts n={stats.n}, n_delta={stats.n_delta}")
    if rule.sibling is None:
        if rule.kind != "single" or rule.px is not None:
            problems.append(f"a {rule.kind} rule without a sibling")
        return problems
    sibling = learner._rules.get(rule.sibling)
    if sibling is None or sibling.sibling != rule.id:
        problems.append(f"sibling {rule.sibling} is not its pair")
        return problems
    if {rule.kind, sibling.kind} != {"a", "b"}:
        problems.append(f"a pair of kinds {rule.kind} and {sibling.kind}")
    if (rule.c0, rule.p0, rule.px, rule.action) != (
        sibling.c0,
        sibling.p0,
        sibling.px,
        sibling.action,
    ):
        problems.append("C0, P0, P_X or the action differ from its sibling's")
    if rule.refinements != sibling.refinements:
        problems.append("its refinement count differs from its sibling's")
    phi, other = rule.conditions[1:], sibling.conditions[1:]
    if not (phi and other == complement(phi)) and not (other and phi == complement(other)):
        problems.append(f"its condition is not the complement of rule {sibling.id}'s")
    return problems
