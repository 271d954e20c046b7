"""What ``sbl learn`` prints of a learner, from a JSON-lines log or from a ROS bag alike."""

from __future__ import annotations

from typing import Any

from sbl.learner.learner import Learner
from sbl.learner.rules import rules_json

__all__ = ["learned_json", "learned_line"]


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
