"""The feature-relevance table (§IV.E): which features the learner attends to, per action.

A row is keyed by (feature, action), the feature being the one a rule's ``P0`` names — so that
``White.y`` can become irrelevant for turning while ``White.size`` stays relevant for going forward.
A row that does not exist is relevant. The table applies the paper's four scenarios:

1. a feature that has never changed, under any action, is not used (:meth:`ever_changed`);
2. when every rule of a row has been rejected, the row is irrelevant;
3. after ``many`` contradictions (pairs failing on their first use) the row is irrelevant;
4. when no relevant feature changes in ``N`` executions of an action in a row, every row of that
   action becomes relevant again ("forced relevance").

The learner drives scenarios 2–4 (it knows the rules); this class keeps the state. For a scalar
sensor's row the learner also counts the contradictions of pairs whose cause names the sensor,
forgets those pairs when the row turns irrelevant, and revives it on probation (``Learner``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from sbl.percepts import Feature

__all__ = ["RelevanceRow", "RelevanceTable"]


@dataclass(slots=True)
class RelevanceRow:
    """One (feature, action) row.

    Attributes:
        relevant: Whether the learner attends to the feature for the action.
        rejected: Rules of this row rejected since it was last (re)activated.
        contradictions: Pairs of this row that failed on their first use, since last activated.
    """

    relevant: bool = True
    rejected: int = 0
    contradictions: int = 0


@dataclass(slots=True)
class RelevanceTable:
    """Rows by (feature, action), the features ever seen to change, and the quiet-step counters.

    Attributes:
        rows: The rows that exist (absent rows are relevant).
        changed: Every feature ever seen to change (scenario 1).
        quiet: Per action, executions in a row where no relevant feature changed (scenario 4).
    """

    rows: dict[tuple[Feature, str], RelevanceRow] = field(default_factory=dict)
    changed: set[Feature] = field(default_factory=set)
    quiet: dict[str, int] = field(default_factory=dict)

    def is_relevant(self, feature: Feature, action: str) -> bool:
        """Whether ``feature`` is attended to for ``action``."""
        row = self.rows.get((feature, action))
        return row is None or row.relevant

    def ever_changed(self, feature: Feature) -> bool:
        """Whether ``feature`` has changed at least once (scenario 1)."""
        return feature in self.changed

    def row(self, feature: Feature, action: str) -> RelevanceRow:
        """The row, created relevant if it did not exist."""
        return self.rows.setdefault((feature, action), RelevanceRow())

    def irrelevant(self, action: str | None = None) -> list[tuple[Feature, str]]:
        """The irrelevant rows (of ``action``, or all), sorted."""
        return sorted(
            key
            for key, row in self.rows.items()
            if not row.relevant and (action is None or key[1] == action)
        )

    def reactivate(self, action: str) -> list[Feature]:
        """Scenario 4: make every row of ``action`` relevant again; the features reactivated."""
        revived = [feat for feat, act in self.irrelevant(action)]
        for (_, act), row in self.rows.items():
            if act == action:
                row.relevant, row.rejected, row.contradictions = True, 0, 0
        return revived
