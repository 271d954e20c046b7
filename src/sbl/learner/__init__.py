"""The SBL learner: prediction rules learned from surprises (§IV of the paper).

``Learner.observe(before, action, after)`` is one learning step; ``learner.rules`` the model.
"""

from sbl.learner.expressions import Condition, Prediction
from sbl.learner.learner import Learner, LearnerConfig, StepReport, Surprise
from sbl.learner.operators import Op, Tolerance
from sbl.learner.rules import AbstractRule, ChangeStats, Rule, format_rule

__all__ = [
    "AbstractRule",
    "ChangeStats",
    "Condition",
    "Learner",
    "LearnerConfig",
    "Op",
    "Prediction",
    "Rule",
    "StepReport",
    "Surprise",
    "Tolerance",
    "format_rule",
]
