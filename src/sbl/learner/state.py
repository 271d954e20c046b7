"""The learner's public state: everything it needs to go on exactly as before, as one value.

:meth:`Learner.state() <sbl.learner.Learner.state>` takes a :class:`LearnerState` and
:meth:`Learner.from_state() <sbl.learner.Learner.from_state>` rebuilds a learner from one; saving
(:mod:`sbl.learner.model_io`) and the invariant checks (:mod:`sbl.learner.checks`) work on it and
on nothing private. A state holds its own copies of the rules and the relevance table: changing
the learner afterwards does not change the state, and rebuilding copies them again.

:meth:`LearnerState.problems` is the one place where the structure of a state is judged (ids,
actions, pairs and their complementary conditions); loading refuses a state that has any.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from sbl.learner.relevance import RelevanceRow, RelevanceTable
from sbl.learner.rules import Rule, complementary
from sbl.percepts import Feature

__all__ = ["LearnerState", "copy_relevance"]


def copy_relevance(table: RelevanceTable) -> RelevanceTable:
    """An independent copy of ``table`` (its rows copied too)."""
    return RelevanceTable(
        rows={
            key: RelevanceRow(row.relevant, row.rejected, row.contradictions)
            for key, row in table.rows.items()
        },
        changed=set(table.changed),
        quiet=dict(table.quiet),
    )


@dataclass(frozen=True, slots=True, kw_only=True)
class LearnerState:
    """A snapshot of a learner, its configuration apart.

    Attributes:
        steps: Observations so far.
        next_id: The id the next rule made will get (every active rule's id is below it).
        rejected_count: Rules forgotten so far.
        surprise_count: Surprises so far.
        capped_count: Rules refused because the model held ``max_rules`` already.
        actions: Every action observed, sorted.
        ranges: The observed (lowest, highest) value of each feature, to normalise differences.
        relevance: The feature-relevance table.
        rules: The active rules, in id order.
    """

    steps: int = 0
    next_id: int = 1
    rejected_count: int = 0
    surprise_count: int = 0
    capped_count: int = 0
    actions: tuple[str, ...] = ()
    ranges: Mapping[Feature, tuple[float, float]] = field(default_factory=dict)
    relevance: RelevanceTable = field(default_factory=RelevanceTable)
    rules: tuple[Rule, ...] = ()

    def problems(self) -> list[tuple[int | None, str]]:
        """Every broken structural invariant: ``(rule id or None, message)``, in rule order.

        The rules' ids increase and stay below ``next_id``; each rule's action is one of
        ``actions``; a single rule has no sibling and no ``P_X``; a rule of a pair has a sibling
        that names it back, of the other kind (``a``/``b``), with the same ``C0``, ``P0``, ``P_X``,
        action and refinement count, and a complementary condition.
        """
        found: list[tuple[int | None, str]] = []
        by_id = {rule.id: rule for rule in self.rules}
        last = 0
        for rule in self.rules:
            here = f"rule {rule.id}"
            if rule.id <= last:
                found.append((rule.id, f"{here}: ids must increase (after {last})"))
            if rule.id >= self.next_id:
                found.append((rule.id, f"{here}: its id is not below next_id {self.next_id}"))
            last = max(last, rule.id)
            if rule.action not in self.actions:
                found.append((rule.id, f"{here}: action {rule.action!r} is not in the actions"))
            found += [(rule.id, f"{here}: {message}") for message in _pair_problems(rule, by_id)]
        return found


def _pair_problems(rule: Rule, by_id: Mapping[int, Rule]) -> list[str]:
    if rule.sibling is None:
        if rule.kind != "single" or rule.px is not None:
            return [f"a {rule.kind} rule without a sibling"]
        return []
    if rule.kind == "single":
        return ["a single rule has no sibling"]
    sibling = by_id.get(rule.sibling)
    if sibling is None or sibling.sibling != rule.id:
        return [f"sibling {rule.sibling} is not its pair"]
    problems = []
    if {rule.kind, sibling.kind} != {"a", "b"}:
        problems.append(f"a pair of kinds {rule.kind} and {sibling.kind}")
    mine = (rule.c0, rule.p0, rule.px, rule.action)
    if mine != (sibling.c0, sibling.p0, sibling.px, sibling.action):
        problems.append("C0, P0, P_X or the action differ from its sibling's")
    if rule.refinements != sibling.refinements:
        problems.append("its refinement count differs from its sibling's")
    if not complementary(rule, sibling):
        problems.append(f"its condition is not the complement of rule {sibling.id}'s")
    return problems
