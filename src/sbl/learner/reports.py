"""What one learning step did: a :class:`StepReport`, with the :class:`Surprise` s it analysed."""

from __future__ import annotations

from dataclasses import dataclass

from sbl.learner.expressions import Condition, ConditionExpr, Prediction, PredictionExpr
from sbl.percepts import Feature

__all__ = ["StepReport", "Surprise"]


@dataclass(frozen=True, slots=True)
class Surprise:
    """A surprise and its analysis.

    Attributes:
        rule: The id of the surprised rule.
        causes: The causes found, best first; empty when the analysis found none.
        conditions: The rule's conditions when it was surprised (it may be refined since).
        action: The rule's action.
        predictions: The rule's predictions.
    """

    rule: int
    causes: tuple[Condition, ...]
    conditions: tuple[ConditionExpr, ...]
    action: str
    predictions: PredictionExpr

    @property
    def rule_text(self) -> str:
        """The rule as it read when surprised, as ``Rule.text()`` prints it.

        Printed on demand: a step with many sensors has many surprises, and few are read.
        """
        left = " ∧ ".join(condition.text() for condition in self.conditions)
        return f"{left} → {self.action.upper()} → {self.predictions.text()}"

    @property
    def no_cause(self) -> bool:
        """Whether the analysis found no cause (hidden features are out of scope)."""
        return not self.causes


@dataclass(frozen=True, slots=True)
class StepReport:
    """What one :meth:`Learner.observe` did.

    Attributes:
        step: The learner's step count after this step (1 for the first).
        action: The action executed.
        changes: Every change observed, as the prediction that describes it.
        predicted: Ids of the rules that matched the scene before (they all predicted).
        succeeded: Those of them whose prediction held.
        failed: Those whose prediction failed.
        surprises: The failures taken as surprises, with their causes.
        created: Ids of single rules created for unpredicted changes (eq. 4).
        pairs: (a, b) ids of complementary pairs made (eqs. 5–6).
        refined: (surprised, sibling) ids of pairs refined (eqs. 9–10).
        rejected: Ids of rules forgotten.
        irrelevant: (feature, action) rows that became irrelevant.
        reactivated: Features made relevant again for the action (forced relevance).
        capped: Rules not made because the model held ``max_rules`` already (singles, and two
            for each pair of a split).
    """

    step: int
    action: str
    changes: tuple[Prediction, ...]
    predicted: tuple[int, ...]
    succeeded: tuple[int, ...]
    failed: tuple[int, ...]
    surprises: tuple[Surprise, ...] = ()
    created: tuple[int, ...] = ()
    pairs: tuple[tuple[int, int], ...] = ()
    refined: tuple[tuple[int, int], ...] = ()
    rejected: tuple[int, ...] = ()
    irrelevant: tuple[tuple[Feature, str], ...] = ()
    reactivated: tuple[Feature, ...] = ()
    capped: int = 0
