"""Prediction rules (eq. 1): conditions → action → predictions, with their counters and effects.

A :class:`Rule` is a small mutable record: its expressions are frozen values, its counters grow as
it is used, and refinement (eqs. 9–10) replaces its ``conditions`` by a new tuple. ``conditions[0]``
is always ``C0``, the prerequisite: the presence (or absence) of the percept whose change the rule
was created for; later conditions follow in the order they were added.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field, replace
from typing import Any, Final, Literal

from sbl.learner.analysis import feature as shared_feature
from sbl.learner.expressions import (
    Condition,
    ConditionExpr,
    Prediction,
    PredictionExpr,
    complement,
    prediction_atoms,
)
from sbl.learner.operators import Tolerance
from sbl.percepts import BLOB_ATTRIBUTES, SENSOR_ATTRIBUTES, Blob, Feature, Percept, Scene

__all__ = [
    "RULES_KEY",
    "AbstractRule",
    "ChangeStats",
    "OwnFit",
    "Rule",
    "RuleKind",
    "apply_change",
    "complementary",
    "evidence",
    "format_rule",
    "outcome_change",
    "rule_line",
    "rules_json",
    "rules_text",
]

RuleKind = Literal["single", "a", "b"]
"""``single``: eq. 4; ``a``: the pair's rule that keeps the old prediction (eqs. 5, 7, 9);
``b``: the pair's rule for the surprised situation, predicting ``P_X`` (eqs. 6, 8, 10)."""


@dataclass(frozen=True, slots=True)
class OwnFit:
    """Running least-squares moments of one outcome on the values its percept had before.

    The inputs are the percept's own values before the action (:func:`own_inputs`: a blob's
    ``x``, ``x²`` and ``size``, a sensor's ``value``), so that a change can depend on where the
    percept starts: a blob near the image's edge leaves the view on a turn, one in the middle
    moves across it and grows as the robot nears it. Moments are kept centred (Welford's
    updates), so they stay exact over long runs.

    Attributes:
        n: Observations folded in.
        mean_in: Mean of each input.
        mean_out: Mean of the outcome.
        co_in: Co-moments of the inputs, the upper triangle row by row (``k(k+1)/2`` numbers).
        co_out: Co-moment of each input with the outcome.
        m2_out: Sum of squared deviations of the outcome from its mean.
    """

    n: int = 0
    mean_in: tuple[float, ...] = ()
    mean_out: float = 0.0
    co_in: tuple[float, ...] = ()
    co_out: tuple[float, ...] = ()
    m2_out: float = 0.0

    def updated(self, inputs: tuple[float, ...], out: float) -> OwnFit:
        """These moments with one more observation (``inputs`` of the length used so far)."""
        k = len(inputs)
        if self.n == 0:
            return OwnFit(1, inputs, out, (0.0,) * (k * (k + 1) // 2), (0.0,) * k, 0.0)
        n = self.n + 1
        d_out = out - self.mean_out
        mean_out = self.mean_out + d_out / n
        late_out = out - mean_out
        m2_out = self.m2_out + d_out * late_out
        # The learner folds one of these per matched rule, percept and feature every step:
        # the two shapes used (three inputs, one) are written out.
        if k == 3:
            (a, b, c), (ma, mb, mc) = inputs, self.mean_in
            da, db, dc = a - ma, b - mb, c - mc
            ma, mb, mc = ma + da / n, mb + db / n, mc + dc / n
            la, lb, lc = a - ma, b - mb, c - mc
            aa, ab, ac, bb, bc, cc = self.co_in
            oa, ob, oc = self.co_out
            return OwnFit(
                n,
                (ma, mb, mc),
                mean_out,
                (
                    aa + da * la,
                    ab + da * lb,
                    ac + da * lc,
                    bb + db * lb,
                    bc + db * lc,
                    cc + dc * lc,
                ),
                (oa + da * late_out, ob + db * late_out, oc + dc * late_out),
                m2_out,
            )
        if k == 1:
            d = inputs[0] - self.mean_in[0]
            m = self.mean_in[0] + d / n
            late = inputs[0] - m
            return OwnFit(
                n,
                (m,),
                mean_out,
                (self.co_in[0] + d * late,),
                (self.co_out[0] + d * late_out,),
                m2_out,
            )
        d_in = [v - m for v, m in zip(inputs, self.mean_in, strict=True)]
        mean_in = tuple(m + d / n for m, d in zip(self.mean_in, d_in, strict=True))
        late_in = [v - m for v, m in zip(inputs, mean_in, strict=True)]
        co_out = tuple(c + d * late_out for c, d in zip(self.co_out, d_in, strict=True))
        co_in = list(self.co_in)
        index = 0
        for i in range(k):
            for j in range(i, k):
                co_in[index] += d_in[i] * late_in[j]
                index += 1
        return OwnFit(n, mean_in, mean_out, tuple(co_in), co_out, m2_out)

    def _matrix(self) -> list[list[float]]:
        k = len(self.mean_in)
        matrix = [[0.0] * k for _ in range(k)]
        index = 0
        for i in range(k):
            for j in range(i, k):
                matrix[i][j] = matrix[j][i] = self.co_in[index]
                index += 1
        return matrix

    def slopes(self, shrink: float) -> tuple[float, ...]:
        """Ridge slopes, each input's penalty ``shrink / n`` of its own co-moment.

        With one input this is the least-squares slope times ``n / (n + shrink)``: while evidence
        is thin the fit stays near the mean, so it cannot follow a few noisy observations. An
        input that has not varied gets slope 0.
        """
        k = len(self.mean_in)
        if self.n < 2 or k == 0:
            return (0.0,) * k
        matrix = self._matrix()
        live = [i for i in range(k) if matrix[i][i] > 1e-9 * (1.0 + abs(self.mean_in[i])) ** 2]
        if not live:
            return (0.0,) * k
        grow = 1.0 + shrink / self.n
        system = [
            [matrix[i][j] * (grow if i == j else 1.0) for j in live] + [self.co_out[i]]
            for i in live
        ]
        solved = _solve(system)
        out = [0.0] * k
        for i, value in zip(live, solved, strict=True):
            out[i] = value
        return tuple(out)

    def residual(self, slopes: tuple[float, ...]) -> float:
        """Sum of squared residuals of the fit with ``slopes`` (about; 0.0 for a perfect fit)."""
        return max(0.0, self.m2_out - sum(b * c for b, c in zip(slopes, self.co_out, strict=True)))

    def spreads(self) -> tuple[float, ...]:
        """Two standard deviations of each input: a fit is applied no further from the mean."""
        if self.n < 2:
            return (0.0,) * len(self.mean_in)
        matrix = self._matrix()
        return tuple(
            2.0 * math.sqrt(max(matrix[i][i], 0.0) / self.n) for i in range(len(self.mean_in))
        )

    def to_list(self) -> list[float]:
        """The moments as numbers: ``[n, *mean_in, mean_out, *co_in, *co_out, m2_out]``."""
        if self.n == 0:
            return [0]
        return [
            self.n,
            *self.mean_in,
            self.mean_out,
            *self.co_in,
            *self.co_out,
            self.m2_out,
        ]

    @classmethod
    def from_list(cls, values: list[float]) -> OwnFit | None:
        """Moments written by :meth:`to_list`; None if their count fits no number of inputs."""
        if len(values) == 1 and values[0] == 0:
            return _NO_FIT
        for k in range(1, 5):
            if len(values) == 3 + 2 * k + k * (k + 1) // 2:
                t = k * (k + 1) // 2
                return cls(
                    int(values[0]),
                    tuple(values[1 : 1 + k]),
                    values[1 + k],
                    tuple(values[2 + k : 2 + k + t]),
                    tuple(values[2 + k + t : 2 + 2 * k + t]),
                    values[2 + 2 * k + t],
                )
        return None


def _solve(system: list[list[float]]) -> list[float]:
    """Gaussian elimination with partial pivoting of a small augmented system (0 where singular)."""
    k = len(system)
    rows = [row[:] for row in system]
    for col in range(k):
        pivot = max(range(col, k), key=lambda r: abs(rows[r][col]))
        if abs(rows[pivot][col]) < 1e-12:
            return [0.0] * k
        rows[col], rows[pivot] = rows[pivot], rows[col]
        for r in range(col + 1, k):
            factor = rows[r][col] / rows[col][col]
            for c in range(col, k + 1):
                rows[r][c] -= factor * rows[col][c]
    out = [0.0] * k
    for r in range(k - 1, -1, -1):
        total = rows[r][k] - sum(rows[r][c] * out[c] for c in range(r + 1, k))
        out[r] = total / rows[r][r]
    return out


_NO_FIT = OwnFit()


def own_inputs(percept: Percept) -> tuple[float, ...]:
    """What an :class:`OwnFit` regresses on: a blob's ``(x, x², size)``, a sensor's ``(value,)``.

    ``x²`` lets a change differ between the middle of the view and its edges (a blob there is
    cut off by the frame), which no straight line in ``x`` can.
    """
    if isinstance(percept, Blob):
        return (percept.x, percept.x * percept.x, percept.size)
    return (percept.value,)


def outcome_change(attr: str, before: float, after: float) -> float:
    """The change an :class:`OwnFit` of ``attr`` measures: the log ratio for sizes.

    A blob grows by a share of its size as the robot nears it, and the planner's scene distance
    compares sizes by their log ratio: in logs the change is one number for near and far.
    """
    if attr == "size":
        return math.log((after + 1.0) / (before + 1.0))
    return after - before


def apply_change(attr: str, before: float, change: float) -> float:
    """The value after ``change`` (:func:`outcome_change`'s inverse)."""
    if attr == "size":
        return (before + 1.0) * math.exp(change) - 1.0
    return before + change


@dataclass(frozen=True, slots=True)
class ChangeStats:
    """Running statistics of one feature over the observations where a rule matched.

    The first fields are over the observations where the rule's prediction *held*. For an
    attribute (``size``, ``x``, ``y``, ``value``) those are the ones where the percept was there
    after the action; the change is measured on those where it was there before too (a percept
    coming into view has a value after but no change). For ``exists`` every observation counts,
    with values 1.0 (there) and 0.0 (not there): ``mean_after`` is then how often the percept was
    there after the action.

    The outcome fields (``moved``, ``appeared_n``, ``appeared_mean``) are over *every*
    observation where the rule matched, held or not, so that they say what the action does where
    the condition holds, not what it does when the rule is right: they are what prediction uses.

    Attributes:
        n: How many observations ``mean_after`` is over.
        mean_delta: Mean of ``after - before`` (0.0 while ``n_delta`` is 0).
        mean_after: Mean of the value after the action.
        n_delta: How many observations ``mean_delta`` is over (``n`` unless given).
        mean_before: Mean of the value before, over the ``n_delta`` observations.
        m2_before: Sum of squared deviations of the value before from its mean.
        co_moment: Sum of the products of the deviations of the value before and of the change.
        moved: Where the percept was there before: for an attribute, its change
            (:func:`outcome_change`; where it was there after too), for ``exists``, whether it
            was still there (1.0 or 0.0), regressed on the percept's own values before
            (:class:`OwnFit`).
        appeared_n: Observations where the percept was not there before: for an attribute, those
            where it came into view; for ``exists``, all of them.
        appeared_mean: Over those, the attribute's mean value after (for ``exists``, how often it
            came into view).
    """

    n: int
    mean_delta: float
    mean_after: float
    n_delta: int = -1
    mean_before: float = 0.0
    m2_before: float = 0.0
    co_moment: float = 0.0
    moved: OwnFit = _NO_FIT
    appeared_n: int = 0
    appeared_mean: float = 0.0

    def __post_init__(self) -> None:
        if self.n_delta < 0:
            object.__setattr__(self, "n_delta", self.n)

    def updated(self, before: float | None, after: float) -> ChangeStats:
        """These statistics with one more observation folded in (``before`` None: no change).

        Only the fields over the observations where the prediction held change: the outcome
        fields are :meth:`with_outcome`'s.
        """
        n = self.n + 1
        mean_after = self.mean_after + (after - self.mean_after) / n
        if before is None:
            return ChangeStats(
                n,
                self.mean_delta,
                mean_after,
                self.n_delta,
                self.mean_before,
                self.m2_before,
                self.co_moment,
                self.moved,
                self.appeared_n,
                self.appeared_mean,
            )
        # Welford's updates, so that the change can be regressed on the value it starts from.
        n_delta = self.n_delta + 1
        delta = after - before
        d_before = before - self.mean_before
        mean_before = self.mean_before + d_before / n_delta
        mean_delta = self.mean_delta + (delta - self.mean_delta) / n_delta
        m2_before = self.m2_before + d_before * (before - mean_before)
        co_moment = self.co_moment + d_before * (delta - mean_delta)
        return ChangeStats(
            n,
            mean_delta,
            mean_after,
            n_delta,
            mean_before,
            m2_before,
            co_moment,
            self.moved,
            self.appeared_n,
            self.appeared_mean,
        )

    def with_outcome(self, inputs: tuple[float, ...] | None, outcome: float) -> ChangeStats:
        """These statistics with one more matched observation in the outcome fields.

        ``inputs`` are the percept's own values before (:func:`own_inputs`), None where it was
        not there; ``outcome`` is the change (or, for ``exists`` and for a percept that came into
        view, the value after).
        """
        moved, appeared_n, appeared_mean = self.moved, self.appeared_n, self.appeared_mean
        if inputs is None:
            appeared_n += 1
            appeared_mean += (outcome - appeared_mean) / appeared_n
        elif moved.n and len(inputs) != len(moved.mean_in):
            return self  # the percept changed kind (blob / sensor): no common regression
        else:
            moved = moved.updated(inputs, outcome)
        # The constructor, not dataclasses.replace: this runs for every matched rule and feature.
        return ChangeStats(
            self.n,
            self.mean_delta,
            self.mean_after,
            self.n_delta,
            self.mean_before,
            self.m2_before,
            self.co_moment,
            moved,
            appeared_n,
            appeared_mean,
        )

    def expected_delta(self, before: float) -> float:
        """The change expected from ``before``.

        It is the mean change, corrected by how it has varied with the starting value: a
        least-squares slope, shrunk while evidence is thin and applied only within two standard
        deviations of the values seen.
        """
        if self.n_delta < 3 or self.m2_before <= 1e-12:
            return self.mean_delta
        slope = self.co_moment / self.m2_before * (self.n_delta / (self.n_delta + 3.0))
        spread = 2.0 * math.sqrt(self.m2_before / self.n_delta)
        offset = min(max(before - self.mean_before, -spread), spread)
        return self.mean_delta + slope * offset


_EMPTY = ChangeStats(0, 0.0, 0.0, 0)


def fold_effects(
    effects: dict[Feature, ChangeStats], percepts: tuple[str, ...], before: Scene, after: Scene
) -> None:
    """Fold one observation where the prediction held into ``effects``."""
    for name in percepts:
        old, new = before.get(name), after.get(name)
        exists = shared_feature(name, "exists")
        effects[exists] = effects.get(exists, _EMPTY).updated(
            1.0 if old is not None else 0.0, 1.0 if new is not None else 0.0
        )
        if new is None:
            continue
        same_kind = old is not None and type(old) is type(new)
        for attr in BLOB_ATTRIBUTES if isinstance(new, Blob) else SENSOR_ATTRIBUTES:
            value = new.get(attr)
            assert value is not None
            feature = shared_feature(name, attr)
            previous = old.get(attr) if same_kind and old is not None else None
            effects[feature] = effects.get(feature, _EMPTY).updated(previous, value)


def fold_outcomes(effects: dict[Feature, ChangeStats], before: Scene, after: Scene) -> None:
    """Fold one observation where the rule matched, held or not, into the outcome fields.

    Every percept in view before or after counts, not only those the rule's predictions name:
    where its condition holds, the rule records what the action did to the whole scene (and a
    percept it has seen before that is in view neither before nor after did not come into
    view). A feature first seen here gets an entry with no observations where the prediction
    held (``n`` 0).
    """
    outcomes, names = _outcomes(before, after)
    for feature, inputs, outcome in outcomes:
        effects[feature] = effects.get(feature, _EMPTY).with_outcome(inputs, outcome)
    unseen = [f for f in effects if f.attr == "exists" and f.percept not in names]
    for feature in unseen:
        effects[feature] = effects[feature].with_outcome(None, 0.0)


_Outcome = tuple[Feature, tuple[float, ...] | None, float]
# The outcomes of the last observation folded, by the identity of its (immutable) scenes: every
# rule that matched it folds the same ones, so they are worked out once per learning step.
_last: list[tuple[Scene, Scene, tuple[tuple[_Outcome, ...], frozenset[str]]]] = []


def _outcomes(before: Scene, after: Scene) -> tuple[tuple[_Outcome, ...], frozenset[str]]:
    if _last and _last[0][0] is before and _last[0][1] is after:
        return _last[0][2]
    found: list[_Outcome] = []
    names = frozenset(before) | frozenset(after)
    for name in sorted(names):
        old, new = before.get(name), after.get(name)
        inputs = own_inputs(old) if old is not None else None
        found.append((shared_feature(name, "exists"), inputs, 1.0 if new is not None else 0.0))
        if new is None:
            continue
        same_kind = old is not None and type(old) is type(new)
        for attr in BLOB_ATTRIBUTES if isinstance(new, Blob) else SENSOR_ATTRIBUTES:
            value = new.get(attr)
            assert value is not None
            if same_kind and old is not None:
                previous = old.get(attr)
                assert previous is not None
                found.append(
                    (shared_feature(name, attr), inputs, outcome_change(attr, previous, value))
                )
            elif old is None:
                found.append((shared_feature(name, attr), None, value))
    result = (tuple(found), names)
    _last[:] = [(before, after, result)]
    return result


@dataclass(eq=False, slots=True, kw_only=True)
class Rule:
    """``C0 ∧ … → ACTION → predictions``, with what it was learned from and how it fared.

    Built with keywords only: the record has too many fields of alike types for positions.

    Attributes:
        id: Unique, increasing in creation order; never reused.
        action: The action the rule is about.
        conditions: The conjuncts of the condition, ``C0`` first.
        predictions: What the rule predicts of the change ``before -> after``.
        p0: The change the rule's lineage was created for (eq. 4); with the action it keys the
            relevance table.
        px: The newly observed consequence ``P_X`` of a pair (eqs. 5–6), ``None`` for a single rule.
        kind: ``single``, or ``a`` / ``b`` of a complementary pair.
        sibling: The id of the other rule of the pair, ``None`` for a single rule.
        base_condition_scene: The scene before the observation the rule was made from.
        base_consequence_scene: The scene after it.
        tolerance: The dead-bands its tests use.
        successes: Uses whose prediction held.
        failures: Uses whose prediction failed.
        consecutive_failures: Failures since the last success.
        untested: A pair not used since it was made: its first failure is a contradiction.
        refinements: How many times the pair has been refined (eqs. 9–10), the same for both.
        effects: Per feature (existence and attributes) of each percept its predictions name,
            the running mean change and after-value over its successful observations, its
            creation included (see :class:`ChangeStats`).
        outcomes: Per feature of every percept seen where it matched since it was made, held
            or not, what the action did (the outcome fields of :class:`ChangeStats`;
            :func:`fold_outcomes`): what :class:`sbl.planner.outcomes.OutcomeModel` pools.
    """

    id: int
    action: str
    conditions: tuple[ConditionExpr, ...]
    predictions: PredictionExpr
    p0: Prediction
    px: Prediction | None
    kind: RuleKind
    sibling: int | None
    base_condition_scene: Scene
    base_consequence_scene: Scene
    tolerance: Tolerance = field(repr=False)
    successes: int = 0
    failures: int = 0
    consecutive_failures: int = 0
    untested: bool = False
    refinements: int = 0
    effects: dict[Feature, ChangeStats] = field(default_factory=dict)
    outcomes: dict[Feature, ChangeStats] = field(default_factory=dict)

    @property
    def c0(self) -> Condition:
        """The prerequisite ``C0``, the first condition."""
        first = self.conditions[0]
        assert isinstance(first, Condition)
        return first

    @property
    def key(self) -> tuple[Feature, str]:
        """The relevance-table row this rule belongs to: (``P0``'s feature, action)."""
        return (self.p0.feature, self.action)

    _predicted_percepts: tuple[str, ...] = field(default=(), init=False, repr=False)

    def __post_init__(self) -> None:
        # Predictions never change after creation (refinement changes conditions only).
        atoms = prediction_atoms(self.predictions)
        self._predicted_percepts = tuple(sorted({atom.feature.percept for atom in atoms}))

    @property
    def predicted_percepts(self) -> tuple[str, ...]:
        """The percepts its predictions name, sorted."""
        return self._predicted_percepts

    @property
    def probability(self) -> float:
        """The empirical P(prediction | condition, action); 1.0 before any use."""
        used = self.successes + self.failures
        return 1.0 if used == 0 else self.successes / used

    def matches(self, scene: Scene) -> bool:
        """Whether every condition holds of ``scene``."""
        tolerance = self.tolerance
        return all(condition.holds(scene, tolerance) for condition in self.conditions)

    def predicts_ok(self, before: Scene, after: Scene) -> bool:
        """Whether the prediction holds of ``before -> after``."""
        return self.predictions.holds(before, after, self.tolerance)

    def copy(self, *, tolerance: Tolerance | None = None) -> Rule:
        """An independent copy (its own ``effects``), testing with ``tolerance`` if given."""
        return replace(
            self,
            tolerance=self.tolerance if tolerance is None else tolerance,
            effects=dict(self.effects),
            outcomes=dict(self.outcomes),
        )

    def text(self, *, ascii: bool = False) -> str:
        """The rule in the paper's notation (or ASCII)."""
        return format_rule(self, ascii=ascii)

    def __str__(self) -> str:
        return format_rule(self)


def format_rule(rule: Rule | AbstractRule, *, ascii: bool = False) -> str:
    """``(Red,%,0) ∧ ¬(White,%,0) → FORWARD → ¬(Red,↑) ∧ (White,~)``.

    The ASCII form is ``(Red,%,0) ^ !(White,%,0) -> FORWARD -> !(Red,up) ^ (White,~)``.
    """
    if isinstance(rule, AbstractRule):
        conditions: tuple[ConditionExpr, ...] = (rule.c0,)
        predictions: PredictionExpr = rule.prediction
    else:
        conditions, predictions = rule.conditions, rule.predictions
    conj = " ^ " if ascii else " ∧ "
    arrow = " -> " if ascii else " → "
    left = conj.join(condition.text(ascii=ascii) for condition in conditions)
    return f"{left}{arrow}{rule.action.upper()}{arrow}{predictions.text(ascii=ascii)}"


def rule_line(rule: Rule, *, ascii: bool = False) -> str:
    """The rule as one line of a listing: id, text, and its record.

    >>> from sbl.learner import Learner
    >>> from sbl.percepts import Scene
    >>> learner = Learner()
    >>> small, big = (Scene.from_json({"Red": {"size": s, "x": 32, "y": 10}}) for s in (100, 150))
    >>> _ = learner.observe(small, "forward", big)
    >>> rule_line(learner.rules[0], ascii=True)
    '    1  (Red,%,0) -> FORWARD -> (Red,up)  [0 ok, 0 failed]'
    """
    counts = f"[{rule.successes} ok, {rule.failures} failed]"
    return f"{rule.id:>5}  {rule.text(ascii=ascii)}  {counts}"


#: The key to the notation of a rule listing (``rules.txt``): each line starts with ``#``.
RULES_KEY: Final[str] = """\
# Prediction rules learned by Surprise-Based Learning (Ranasinghe & Shen, ICDL 2009), one a line:
#   ID  CONDITION → ACTION → PREDICTION  [N ok, M failed]
# ID: the rule's number in model.json; [N ok, M failed]: how often its prediction came true and
# how often not since it was made. The condition is tested on the scene before the action, the
# prediction on the change the action makes.
# A condition atom is (PERCEPT,OPERATOR,VALUE); VALUE is the threshold the robot learned:
#   (Red,%,0)      Red is seen                 (Red,~,0)      Red is not seen
#   (Red,↑,900)    Red's size is above 900 px  (Red,↓,900)    below 900 px
#   (Red,↑=,900)   at least 900 px             (Red,↓=,900)   at most 900 px
#   (Red,=,900)    900 px, within the noise    (range,↓,0.5)  a sensor's value below 0.5
#   (Red,x↑,32)    Red's centre is right of image column 32; (Red,y↑,10) below row 10 (y grows
#                  downward, x to the right; sizes and positions in camera pixels)
# A prediction atom is (PERCEPT,CHANGE):
#   (Red,%)  Red is seen after   (Red,~)  Red is gone after
#   (Red,↑)  its size grows      (Red,↓)  shrinks   (Red,=)  stays (within the noise)
#   (Red,↑=) does not shrink     (Red,↓=) does not grow
#   (Red,x↑) it moves right      (Red,x↓) left      (Red,y↑) down   (Red,y↓) up
#   (Red,x=) it stays put across, (Red,x↑=) does not move left, (Red,x↓=) not right;
#   y=, y↑=, y↓= the same up and down. In a condition, (Red,x↓=,32) etc. compare with a value.
# ¬ not, ∧ and, ∨ or. ASCII listings (sbl learn --ascii) write ! ^ v -> and up, down, x+, x-.
# Example: 7  (Red,%,0) ∧ (Red,↓,1250) → FORWARD → (Red,↑)  [8 ok, 0 failed]
#   rule 7: where Red is seen and is smaller than 1250 px, moving forward makes it bigger;
#   that came true all 8 times it was tested.
"""


def evidence(rule: Rule) -> int:
    """How many times the rule's prediction was tested since it was made: its evidence."""
    return rule.successes + rule.failures


def rules_text(rules: Sequence[Rule], *, ascii: bool = False) -> str:
    """A rule listing as ``rules.txt`` holds it: :data:`RULES_KEY`, then one :func:`rule_line` each.

    The rules that were tested come first, then those never tested (each group in id order),
    after a line saying how many there are of each; every line that is not a rule starts with
    ``#``.

    >>> lines = rules_text([]).splitlines()
    >>> lines[0].startswith("# Prediction rules"), all(line.startswith("#") for line in lines)
    (True, True)
    >>> lines[-1]
    '# 0 rules: 0 tested (listed first), 0 never tested (listed last).'
    """
    done = [rule for rule in rules if evidence(rule)]
    never = [rule for rule in rules if not evidence(rule)]
    counts = (
        f"# {len(rules)} rule{'' if len(rules) == 1 else 's'}: {len(done)} tested (listed first), "
        f"{len(never)} never tested "
        "(listed last).\n"
    )
    lines = [rule_line(rule, ascii=ascii) + "\n" for rule in done]
    if never:
        lines.append(f"# Never tested ({len(never)}): no step since they were made tested them.\n")
    lines += [rule_line(rule, ascii=ascii) + "\n" for rule in never]
    return RULES_KEY + counts + "".join(lines)


def rules_json(rules: Sequence[Rule], *, ascii: bool = False) -> list[dict[str, Any]]:
    """The rules as ``sbl learn --json`` lists them: id, action, text and record of each.

    >>> rules_json([])
    []
    """
    return [
        {
            "id": rule.id,
            "action": rule.action,
            "text": rule.text(ascii=ascii),
            "successes": rule.successes,
            "failures": rule.failures,
            "sibling": rule.sibling,
        }
        for rule in rules
    ]


def complementary(rule: Rule, sibling: Rule) -> bool:
    """Whether the pair's conditions are ``C0 ∧ φ`` and ``C0 ∧ ¬(φ)`` (eqs. 5–10), either way.

    ``¬(φ)`` is :func:`~sbl.learner.expressions.complement`'s, the one way a complement is made.
    """
    if rule.c0 != sibling.c0:
        return False
    for first, second in ((rule, sibling), (sibling, rule)):
        phi = first.conditions[1:]
        if phi and second.conditions[1:] == complement(phi):
            return True
    return False


@dataclass(frozen=True, slots=True)
class AbstractRule:
    """``C0 → ACTION → prediction`` (eq. 11): the feature transition a planner chains.

    Attributes:
        c0: The prerequisite.
        action: The action.
        prediction: ``P_X`` of a pair, or ``P0`` of a single rule.
        source: The id of the rule it was abstracted from (for a pair, its ``b`` rule, whose
            ``effects`` measure ``P_X``).
    """

    c0: Condition
    action: str
    prediction: Prediction
    source: int

    def __str__(self) -> str:
        return format_rule(self)
