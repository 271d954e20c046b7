"""The learner's thresholds, one frozen :class:`LearnerConfig` validated as it is built."""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import asdict, dataclass, fields
from typing import Any

from sbl.errors import ConfigError
from sbl.learner.operators import DeadBand, Tolerance

__all__ = ["LATER_FIELDS", "LearnerConfig"]

#: Fields added after the first saved models, with their defaults (written only when different).
LATER_FIELDS: dict[str, object] = {"max_rules": 20000, "record_outcomes": False}


@dataclass(frozen=True, slots=True)
class LearnerConfig:
    """Every threshold of the learner. Defaults follow the paper where it gives one."""

    size_abs_tol: float = 2.0
    """A blob's size changes only by more than this many pixels (absolute dead-band)."""
    size_rel_tol: float = 0.05
    """…and by more than this fraction of its size before (relative dead-band)."""
    location_abs_tol: float = 1.0
    """A blob's x or y changes only by more than this many pixels."""
    location_rel_tol: float = 0.0
    """…and by more than this fraction of the coordinate before (0: locations are absolute)."""
    value_abs_tol: float = 0.01
    """A scalar sensor (range, extra sensors) changes only by more than this."""
    value_rel_tol: float = 0.02
    """…and by more than this fraction of its reading before."""
    max_consecutive_failures: int = 3
    """A rule (and its sibling) is rejected after this many failures in a row (§IV.D: 3)."""
    contradictions_to_irrelevant: int = 3
    """Scenario 3: after this many contradictions (pairs failing on their first use) for one
    (feature, action) row, the feature is irrelevant to the action ("many")."""
    forced_relevance_after: int = 5
    """Scenario 4: after this many executions of an action in a row in which no relevant
    feature changed, every feature is made relevant to it again."""
    max_causes: int = 2
    """The most causes taken per surprise: one complementary pair (or one refinement) each.
    2 predicted better than 1 or 3 on 5,000-step arena walks (F1 of the abstracted rules'
    predictions on the last fifth, ``benchmarks/learner_speed.py --quality``)."""
    max_refinements: int = 48
    """A pair refined this many times is not refined further: it keeps its conditions and lives
    or dies by its record. Bounds how deep a condition can nest (each refinement of the other
    rule of a pair wraps it in one more negation), and so the cost of matching it and the
    recursion depth. The value 48 is a generous bound, not a tuned one: no benchmark here
    compares bounds."""
    max_condition_atoms: int = 10
    """A refinement that would give a condition more atoms than this is not made: the pair keeps
    its conditions and lives or dies by its record, and every printed rule stays readable."""
    surprise_min_probability: float = 0.0
    """A failed prediction is a surprise when the rule's success rate before it was at least this
    (0.0: every failure is a surprise, as in the paper's experiments)."""
    max_rules: int = 20000
    """The most rules the model keeps. A rule that would be made beyond it (a new single rule,
    or a complementary pair of a split) is refused, and counted (``Learner.capped_count``).
    A bound on memory and on the cost of a step, not a learning rule: the default arena keeps
    a few hundred rules (at most 650 or so with 100 random sensors, ``benchmarks/
    irrelevant_sensors.py``), so the default never bites on ordinary runs."""

    record_outcomes: bool = False
    """Whether every rule also records what its action did to each percept in view where the
    rule matched (``Rule.outcomes``, what :class:`sbl.planner.outcomes.OutcomeModel` predicts
    from). Off by default: the planner's default model does not use them, and recording them
    triples the cost of a step (``benchmarks/model_prediction.py`` measures both models)."""

    def __post_init__(self) -> None:
        if not isinstance(self.record_outcomes, bool):
            raise ConfigError(
                "learner config record_outcomes: expected true or false, "
                f"got {self.record_outcomes!r}"
            )
        for item in fields(self):
            value = getattr(self, item.name)
            if item.name == "record_outcomes":
                continue
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not 0 <= value < math.inf  # NaN fails this too
            ):
                raise ConfigError(
                    f"learner config {item.name}: expected a finite number >= 0, got {value!r}"
                )
        for name in (
            "max_consecutive_failures",
            "contradictions_to_irrelevant",
            "max_causes",
            "max_refinements",
            "max_condition_atoms",
            "max_rules",
        ):
            if not isinstance(getattr(self, name), int) or getattr(self, name) < 1:
                raise ConfigError(f"learner config {name}: expected an integer >= 1")
        if not isinstance(self.forced_relevance_after, int) or self.forced_relevance_after < 1:
            raise ConfigError("learner config forced_relevance_after: expected an integer >= 1")
        if self.surprise_min_probability > 1:
            raise ConfigError("learner config surprise_min_probability: expected at most 1")

    @property
    def tolerance(self) -> Tolerance:
        """The dead-bands as the operators use them."""
        return Tolerance(
            size=DeadBand(self.size_abs_tol, self.size_rel_tol),
            location=DeadBand(self.location_abs_tol, self.location_rel_tol),
            value=DeadBand(self.value_abs_tol, self.value_rel_tol),
        )

    def to_json(self) -> dict[str, Any]:
        """The fields as a JSON object.

        A field added after models were first saved (:data:`LATER_FIELDS`) is written only when
        it differs from its default: a model saved with the defaults reads the same bytes as
        before the field existed, and reading fills in the default.
        """
        raw = asdict(self)
        for name, default in LATER_FIELDS.items():
            if raw[name] == default:
                del raw[name]
        return raw

    @classmethod
    def from_json(cls, raw: Any, *, where: str = "config") -> LearnerConfig:
        """Validate and build a config; unknown or ill-typed fields raise :class:`ConfigError`."""
        if not isinstance(raw, Mapping):
            raise ConfigError(f"{where}: expected an object, got {raw!r}")
        known = {item.name for item in fields(cls)}
        for key in raw:
            if key not in known:
                raise ConfigError(f"{where}: unknown learner config field {key!r}")
        try:
            return cls(**raw)
        except ConfigError as exc:
            raise ConfigError(f"{where}: {exc}") from exc
