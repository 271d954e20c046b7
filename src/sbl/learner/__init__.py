"""The SBL learner: prediction rules learned from surprises (§IV of the paper).

``Learner.observe(before, action, after)`` is one learning step; ``learner.rules`` is the model;
``replay(learner, entries)`` observes a recorded run; ``learner.state()`` is everything the
learner knows, as one :class:`LearnerState` (``Learner.from_state`` rebuilds it, ``save`` and
``load`` keep it in a file); ``rule_line(rule)`` is a rule as ``sbl`` lists it,
``rules_text(rules)`` a listing with the key to its notation (``rules.txt``).

Modules, one job each: ``config`` (thresholds), ``operators`` and ``expressions`` (the rules'
language), ``rules`` (a rule and its statistics), ``analysis`` (changes and causes),
``relevance`` (the relevance table), ``learner`` (the learning cycle), ``state`` (its snapshot),
``model_io`` (the file format), ``checks`` (invariants).

How we read the places where the paper leaves a choice:

* **C0 and P0** (eq. 4): one rule per observed change of a relevant feature that no matching rule
  with the same ``C0`` percept speaks of. ``C0`` is ``(X,%,0)``, or ``(X,~,0)`` when the change is
  ``X`` appearing; ``P0`` is the change (``(X,↑)``, ``(X,y↓)``, ``(X,~)``, ``(X,%)``).
* **Causes** (§IV.II): conditions true in the rule's base-condition-scene and false in the
  surprised-condition-scene; presence/absence, or a value threshold at the midpoint of the two
  observed values. Only features that have changed at some step and are relevant to the action
  are used. Ranked novel (percept not in the rule's conditions) before ordinary, existence before
  values, larger differences (normalised by the feature's observed range) first, then by name;
  ordinary causes are used only when there is no novel one; at most ``max_causes`` are taken.
* **P_X** (eqs. 5–6): for a presence/absence cause, the state of its percept in the
  surprised-consequence-scene (Fig. 3: ``(White,~)``); for a value cause, the observed change of
  its feature in the surprised step (Fig. 4: ``(Red,↑)``), ``=`` when it did not change beyond
  the dead-band, ``(X,~)`` when the percept vanished.
* **Pairs**: rule ``a`` (``C0 ∧ C_X → P0 ∨ ¬P_X``) keeps the old rule's base scenes and effects;
  rule ``b`` (``C0 ∧ ¬C_X → ¬P0 ∧ P_X``) takes the surprised step as its base. Refinement
  (eqs. 9–10) appends ``C_Y`` to the surprised rule and sets its sibling to ``C0 ∧ ¬(φ ∧ C_Y)``.
* **Forgetting** (§IV.D): a pair whose first use after its creation fails is rejected (a
  contradiction, as F5.1/F5.2); any rule is rejected, with its sibling, after
  ``max_consecutive_failures`` failures in a row.
* **Relevance** (§IV.E): rows keyed by (``P0``'s feature, action), so ``White.y`` can be
  irrelevant to turning while ``White.size`` stays relevant to going forward. A row becomes
  irrelevant when all its rules are rejected, or after ``contradictions_to_irrelevant``
  contradictions (its remaining rules are then forgotten); every row of an action is revived after
  ``forced_relevance_after`` executions in a row in which no relevant feature changed.
* **Sensors relevance rules out** (issue 31): a contradiction counts against the pair's row and
  against the row of every scalar sensor (``X.value``) its conditions after ``C0`` name (``C_X``
  was incorrect), even when the pair was forgotten earlier in the step. When a sensor's row turns
  irrelevant, every pair of that action naming the sensor (in ``C_X``, a ``C_Y`` or ``P_X``) is
  forgotten with its sibling, so no rule names a sensor judged irrelevant to its action; a
  sensor's row revived by forced relevance is on probation (one contradiction, or a failure of
  one of its single rules, and it is irrelevant again). Blob features keep the paper's reading:
  blamed as a pair's own row only.
* **Abstracted rules** (eq. 11): ``C0 → A → P_X`` once per pair (its ``source`` is the pair's
  ``b`` rule, whose effects measure ``P_X``), and every single rule as it is.
"""

from sbl.learner.config import LearnerConfig
from sbl.learner.expressions import Condition, Prediction
from sbl.learner.learner import Learner, StepReport, Surprise, replay
from sbl.learner.operators import Op, Tolerance
from sbl.learner.rules import (
    RULES_KEY,
    AbstractRule,
    ChangeStats,
    Rule,
    format_rule,
    rule_line,
    rules_json,
    rules_text,
)
from sbl.learner.state import LearnerState

__all__ = [
    "RULES_KEY",
    "AbstractRule",
    "ChangeStats",
    "Condition",
    "Learner",
    "LearnerConfig",
    "LearnerState",
    "Op",
    "Prediction",
    "Rule",
    "StepReport",
    "Surprise",
    "Tolerance",
    "format_rule",
    "replay",
    "rule_line",
    "rules_json",
    "rules_text",
]
