"""What ``sbl learn`` prints of a learner, and which rules ``sbl rules`` lists, in what order.

``sbl learn`` prints the same of a JSON-lines log as of a ROS bag; ``sbl rules`` filters and sorts
a model's rules (:func:`select_rules`).
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from typing import Any, Literal

from sbl.errors import ConfigError
from sbl.learner.expressions import condition_atoms, prediction_atoms
from sbl.learner.learner import Learner
from sbl.learner.rules import Rule, evidence, rule_line, rules_json

__all__ = ["SORTS", "learned_json", "learned_line", "rule_lines", "rule_percepts", "select_rules"]

#: The orders ``sbl rules --sort`` knows: by evidence (most tested first, then by id), or by id.
SORTS: tuple[str, ...] = ("evidence", "id")


def learned_json(learner: Learner, *, ascii: bool = False) -> dict[str, Any]:
    """The keys of ``sbl learn --json`` that every input has: the rules and the learner's counts.

    >>> learned_json(Learner())
    {'rules': [], 'rejected': 0, 'surprises': 0}
    """
    return {
        "rules": rules_json(learner.rules, ascii=ascii),
        "rejected": learner.rejected_count,
        "surprises": learner.surprise_count,
    }


def learned_line(learner: Learner) -> str:
    """The summary line of ``sbl learn``'s text: how many rules, rejections, surprises, steps.

    >>> learned_line(Learner())
    '0 rules, 0 rejected, 0 surprises, 0 steps'
    """
    return (
        f"{len(learner.rules)} rules, {learner.rejected_count} rejected, "
        f"{learner.surprise_count} surprises, {learner.steps} steps"
    )


def rule_lines(learner: Learner, *, ascii: bool = False, encoding: str | None = None) -> list[str]:
    """The rules of ``sbl learn``'s text, one line each (:func:`~sbl.learner.rule_line`).

    In the ASCII notation if ``ascii``, and also where the other cannot be written in
    ``encoding`` (standard output's: a Windows pipe's cp1252 has no arrow), so that a listing
    never fails on its symbols and keeps one notation throughout.

    >>> from sbl.percepts import Scene
    >>> learner = Learner()
    >>> small, big = (Scene.from_json({"Red": {"size": s, "x": 32, "y": 10}}) for s in (100, 150))
    >>> _ = learner.observe(small, "forward", big)
    >>> rule_lines(learner, encoding="cp1252")
    ['    1  (Red,%,0) -> FORWARD -> (Red,up)  [0 ok, 0 failed]']
    """
    lines = [rule_line(rule, ascii=ascii) for rule in learner.rules]
    if ascii or encoding is None:
        return lines
    try:
        "".join(lines).encode(encoding)
    except UnicodeEncodeError:
        return [rule_line(rule, ascii=True) for rule in learner.rules]
    except LookupError:  # an encoding Python does not know: its stream's own errors apply
        pass
    return lines


def rule_percepts(rule: Rule) -> frozenset[str]:
    """The percepts a rule speaks of, in its condition or its prediction."""
    atoms = [a.feature for c in rule.conditions for a in condition_atoms(c)]
    atoms += [a.feature for a in prediction_atoms(rule.predictions)]
    return frozenset(feature.percept for feature in atoms)


def select_rules(
    rules: Sequence[Rule],
    *,
    actions: Collection[str] = (),
    percepts: Collection[str] = (),
    min_tested: int = 0,
    sort: Literal["evidence", "id"] = "id",
) -> list[Rule]:
    """The rules chosen by action, percept and evidence, sorted by evidence or by id.

    A rule is chosen when it is about one of ``actions``, speaks of one of ``percepts`` (in its
    condition or its prediction) and was tested at least ``min_tested`` times; an empty
    collection does not filter. ``sort="evidence"`` puts the most tested first (ties by id). An
    action is matched without regard to case (rules print it as ``FORWARD``).

    Raises:
        ConfigError: an action or percept no rule speaks of (a typo would list nothing).

    >>> from sbl.percepts import Scene
    >>> learner = Learner()
    >>> small, big = (Scene.from_json({"Red": {"size": s, "x": 32, "y": 10}}) for s in (100, 150))
    >>> _ = learner.observe(small, "forward", big)
    >>> [rule.id for rule in select_rules(learner.rules, actions=["FORWARD"], percepts=["Red"])]
    [1]
    >>> select_rules(learner.rules, percepts=["Blue"])
    Traceback (most recent call last):
    sbl.errors.ConfigError: --percept Blue: no rule speaks of it (the rules' percepts: Red)
    """
    known_actions = sorted({rule.action for rule in rules})
    by_lower = {action.lower(): action for action in known_actions}
    wanted_actions = set()
    for action in actions:
        if action.lower() not in by_lower:
            raise ConfigError(
                f"--action {action}: no rule is about it (the rules' actions: "
                f"{', '.join(known_actions) or 'none'})"
            )
        wanted_actions.add(by_lower[action.lower()])
    known_percepts = sorted(frozenset().union(*map(rule_percepts, rules)))
    for percept in percepts:
        if percept not in known_percepts:
            raise ConfigError(
                f"--percept {percept}: no rule speaks of it (the rules' percepts: "
                f"{', '.join(known_percepts) or 'none'})"
            )
    if min_tested < 0:
        raise ConfigError(f"--min-tested must be at least 0, got {min_tested}")
    if sort not in SORTS:
        raise ConfigError(f"--sort {sort}: expected one of {', '.join(SORTS)}")
    chosen = [
        rule
        for rule in rules
        if (not wanted_actions or rule.action in wanted_actions)
        and (not percepts or rule_percepts(rule) & set(percepts))
        and evidence(rule) >= min_tested
    ]
    if sort == "evidence":
        return sorted(chosen, key=lambda rule: (-evidence(rule), rule.id))
    return sorted(chosen, key=lambda rule: rule.id)
