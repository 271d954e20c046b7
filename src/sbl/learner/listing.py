"""What ``sbl learn`` prints of a learner, from a JSON-lines log or from a ROS bag alike."""

from __future__ import annotations

from typing import Any

from sbl.learner.learner import Learner
from sbl.learner.rules import rule_line, rules_json

__all__ = ["learned_json", "learned_line", "rule_lines"]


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
