"""Invariants of a learned model, checked one by one with readable messages (like ``check_env``).

Only the learner's public state is read: the structure of ids, actions and pairs is
:meth:`~sbl.learner.state.LearnerState.problems`' (the same judgement loading a model applies),
the rest is checked here.

>>> from sbl.learner import Learner
>>> check_learner(Learner())
[]
"""

from __future__ import annotations

from sbl.learner.expressions import Condition
from sbl.learner.learner import Learner
from sbl.learner.operators import Op
from sbl.learner.relevance import RelevanceTable
from sbl.learner.rules import Rule

__all__ = ["check_learner"]


def check_learner(learner: Learner) -> list[str]:
    """Every broken invariant of ``learner``, one message each; empty when it is sound."""
    state = learner.state()
    problems = [message for _, message in state.problems()]
    problems += learner.index_problems()
    for rule in state.rules:
        problems += [f"rule {rule.id}: {message}" for message in _check_rule(state.relevance, rule)]
    return problems


def _check_rule(relevance: RelevanceTable, rule: Rule) -> list[str]:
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
    if not relevance.is_relevant(*rule.key):
        problems.append(f"it belongs to an irrelevant row {rule.key[0]}:{rule.key[1]}")
    if min(rule.successes, rule.failures, rule.consecutive_failures) < 0:
        problems.append("a counter is negative")
    if rule.consecutive_failures > rule.failures:
        problems.append("more consecutive failures than failures")
    for feature, stats in sorted(rule.effects.items()):
        if stats.n < 1 or not 0 <= stats.n_delta <= stats.n:
            problems.append(f"effects of {feature}: counts n={stats.n}, n_delta={stats.n_delta}")
    return problems
