"""One learning step of SBL (Fig. 2): predict, observe, detect surprises, analyse, adapt.

>>> from sbl.percepts import Scene
>>> before = Scene.from_json({"Red": {"size": 100, "x": 32, "y": 10}})
>>> after = Scene.from_json({"Red": {"size": 150, "x": 32, "y": 14}})
>>> learner = Learner()
>>> report = learner.observe(before, "forward", after)
>>> [str(rule) for rule in learner.rules]
['(Red,%,0) → FORWARD → (Red,↑)', '(Red,%,0) → FORWARD → (Red,y↑)']
>>> report = learner.observe(after, "forward", after)  # Red did not grow: a surprise
>>> [cause.text() for cause in report.surprises[0].causes], len(report.pairs)
(['(Red,↓,125)', '(Red,y↓,12)'], 4)

Why more than 400 lines: :class:`Learner` is one cycle over private indexes (rules by id, by
action, by relevance row) that every part of a step reads and changes; cut into modules, those
parts would share the indexes across modules. What is not the cycle lives elsewhere: thresholds
in ``config``, reports in ``reports``, the snapshot in ``state``, the file format in ``model_io``.
"""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import dataclass, field
from itertools import pairwise
from typing import Any

from sbl.errors import ModelError, SceneError
from sbl.learner import model_io
from sbl.learner.analysis import (
    Cause,
    Difference,
    difference_candidates,
    differing,
    feature,
    observed_changes,
    observed_consequence,
    select_causes,
)
from sbl.learner.config import LearnerConfig
from sbl.learner.expressions import (
    Condition,
    ConditionExpr,
    PredAnd,
    Prediction,
    PredNot,
    PredOr,
    complement,
    condition_atoms,
    evaluate,
    prediction_atoms,
)
from sbl.learner.operators import Op, Tolerance
from sbl.learner.relevance import RelevanceTable
from sbl.learner.reports import StepReport, Surprise
from sbl.learner.rules import AbstractRule, Rule, fold_effects, fold_outcomes
from sbl.learner.state import LearnerState, copy_relevance
from sbl.percepts import Attribute, Blob, Feature, Scene, Sensor, name_problem
from sbl.runlog import LogEntry

__all__ = ["Learner", "LearnerConfig", "StepReport", "Surprise", "replay"]


@dataclass(slots=True)
class _Adaptation:
    surprises: list[Surprise] = field(default_factory=list)
    created: list[int] = field(default_factory=list)
    pairs: list[tuple[int, int]] = field(default_factory=list)
    refined: list[tuple[int, int]] = field(default_factory=list)
    rejected: list[int] = field(default_factory=list)
    irrelevant: list[tuple[Feature, str]] = field(default_factory=list)
    capped: int = 0


class Learner:
    """The model of prediction rules and the learning cycle that revises it.

    Attributes:
        config: The thresholds.
        relevance: The feature-relevance table.
        steps: Observations so far.
        rejected_count: Rules forgotten so far.
        surprise_count: Surprises so far.
        capped_count: Rules refused so far because the model held ``config.max_rules``.
    """

    def __init__(self, config: LearnerConfig | None = None) -> None:
        self.config = config or LearnerConfig()
        self._tolerance = self.config.tolerance
        self._rules: dict[int, Rule] = {}
        # Rules by action, each dict in id order: matching never looks at other actions' rules.
        self._by_action: dict[str, dict[int, Rule]] = {}
        # Rules by relevance row: rejection and creation look only at a row's own rules.
        self._by_key: dict[tuple[Feature, str], dict[int, Rule]] = {}
        # Pairs by each scalar sensor's row their conditions after C0 or predictions name, and
        # those rows by pair: a sensor judged irrelevant takes these pairs with it.
        self._by_sensor: dict[tuple[Feature, str], dict[int, Rule]] = {}
        self._sensors_of: dict[int, tuple[tuple[Feature, str], ...]] = {}
        # Within one step, the differences between a base scene and the surprised scene, by the
        # base scene's identity (rules made together share one); cleared each step. Within a
        # step features only ever become irrelevant (reactivation comes last), so relevance is
        # checked again, cheaply, when causes are selected from them.
        self._candidates: dict[int, tuple[Difference, ...]] = {}
        self._next_id = 1
        self._ranges: dict[Feature, tuple[float, float]] = {}
        # The scene whose values the ranges hold already (the last step's ``after``).
        self._noted: Scene | None = None
        self.relevance = RelevanceTable()
        self.steps = 0
        self.rejected_count = 0
        self.surprise_count = 0
        self.capped_count = 0

    # -- reading the model -------------------------------------------------------------------

    @property
    def rules(self) -> list[Rule]:
        """The active rules, in id order."""
        return list(self._rules.values())

    @property
    def actions(self) -> tuple[str, ...]:
        """Every action observed so far, sorted."""
        return tuple(sorted(self._by_action))

    @property
    def tolerance(self) -> Tolerance:
        """The dead-bands the rules test with."""
        return self._tolerance

    def rule(self, rule_id: int) -> Rule:
        """The active rule with this id (``KeyError`` if there is none)."""
        return self._rules[rule_id]

    def matching(self, scene: Scene, action: str) -> list[Rule]:
        """The rules for ``action`` whose conditions hold of ``scene``, in id order.

        Where ``C0`` holds exactly one rule of a complementary pair matches (eqs. 5–10 keep one
        condition the negation of the other), so only the first of a pair is evaluated in full.
        """
        tolerance = self._tolerance
        decided: dict[int, bool] = {}
        found: list[Rule] = []
        memo: dict[int, bool] = {}
        for rule in self._by_action.get(action, {}).values():
            sibling = rule.sibling
            other = None if sibling is None else decided.get(sibling)
            if other is None:
                hit = all(evaluate(c, scene, tolerance, memo) for c in rule.conditions)
            else:
                hit = not other and evaluate(rule.c0, scene, tolerance, memo)
            if sibling is not None:
                decided[rule.id] = hit
            if hit:
                found.append(rule)
        return found

    def abstracted_rules(self) -> list[AbstractRule]:
        """Eq. 11, ``C0 → A → P_X``, once per pair (from its ``b`` rule); single rules as is."""
        found: list[AbstractRule] = []
        for rule in self._rules.values():
            if rule.kind == "single":
                found.append(AbstractRule(rule.c0, rule.action, rule.p0, rule.id))
            elif rule.kind == "b" and rule.px is not None:
                found.append(AbstractRule(rule.c0, rule.action, rule.px, rule.id))
        return found

    # -- one learning step -------------------------------------------------------------------

    def observe(self, before: Scene, action: str, after: Scene) -> StepReport:
        """Learn from one transition ``before -> action -> after``.

        Raises:
            TypeError: ``before`` or ``after`` is not a :class:`~sbl.percepts.Scene` (build one
                with ``Scene.from_json``), or ``action`` is not a string.
            SceneError: ``action`` is not a valid name (what a percept name may be, see
                :func:`sbl.percepts.name_problem`).
        """
        if type(before) is not Scene or type(after) is not Scene:
            _check_scenes(before, after)
        # An action is checked once, when it is new: observe is the hot path.
        if type(action) is not str or action not in self._by_action:
            _check_action(action)
            self._by_action.setdefault(action, {})
        tolerance = self._tolerance
        self.steps += 1
        self._candidates.clear()
        differ = differing(before, after)
        if before is not self._noted:  # the runner's ``before`` is the last step's ``after``
            self._note_ranges(before, before)
        self._note_ranges(after, differ)  # the rest of it equals ``before``, noted already
        self._noted = after
        changes = observed_changes(before, after, tolerance, differ)
        self.relevance.changed.update(change.feature for change in changes)

        matching = self.matching(before, action)
        succeeded: list[Rule] = []
        failed: list[tuple[Rule, float]] = []
        for rule in matching:
            if rule.predicts_ok(before, after):
                rule.successes += 1
                rule.consecutive_failures = 0
                fold_effects(rule.effects, rule.predicted_percepts, before, after)
                if self.config.record_outcomes:
                    fold_outcomes(rule.outcomes, before, after)
                succeeded.append(rule)
            else:
                probability = rule.probability
                rule.failures += 1
                rule.consecutive_failures += 1
                # What the action did where the rule matched, for prediction (rules.ChangeStats).
                if self.config.record_outcomes:
                    fold_outcomes(rule.outcomes, before, after)
                failed.append((rule, probability))
        for rule in succeeded:
            self._mark_tested(rule)

        done = _Adaptation()
        for rule, probability in failed:
            if rule.id not in self._rules:  # forgotten with an earlier rule of this step
                if rule.untested:  # its contradiction was observed all the same
                    self._count_contradiction(rule, done)
                continue
            if rule.untested or self._on_probation(rule):
                self._reject(rule, contradiction=True, done=done)
            elif rule.consecutive_failures >= self.config.max_consecutive_failures:
                self._reject(rule, contradiction=False, done=done)
            elif probability >= self.config.surprise_min_probability:
                self._surprise(rule, before, after, done)

        self._create(matching, changes, before, action, after, done)
        reactivated = self._force_relevance(action, changes)
        return StepReport(
            step=self.steps,
            action=action,
            changes=changes,
            predicted=tuple(rule.id for rule in matching),
            succeeded=tuple(rule.id for rule in succeeded),
            failed=tuple(rule.id for rule, _ in failed),
            surprises=tuple(done.surprises),
            created=tuple(done.created),
            pairs=tuple(done.pairs),
            refined=tuple(done.refined),
            rejected=tuple(done.rejected),
            irrelevant=tuple(done.irrelevant),
            reactivated=tuple(reactivated),
            capped=done.capped,
        )

    def _note_ranges(self, scene: Scene, names: Iterable[str]) -> None:
        ranges = self._ranges
        get = scene.get
        for name in names:
            percept = get(name)
            if percept is None:  # vanished: nothing to note
                continue
            if type(percept) is Sensor:  # one value: the loop below, inlined
                feat, value = feature(name, "value"), percept.value
                low_high = ranges.get(feat)
                if low_high is None:
                    ranges[feat] = (value, value)
                elif value < low_high[0]:
                    ranges[feat] = (value, low_high[1])
                elif value > low_high[1]:
                    ranges[feat] = (low_high[0], value)
                continue
            if isinstance(percept, Blob):
                values: tuple[tuple[Attribute, float], ...] = (
                    ("size", percept.size),
                    ("x", percept.x),
                    ("y", percept.y),
                )
            else:
                values = (("value", percept.value),)
            for attr, value in values:
                feat = feature(name, attr)
                low_high = ranges.get(feat)
                if low_high is None:
                    ranges[feat] = (value, value)
                elif value < low_high[0]:
                    ranges[feat] = (value, low_high[1])
                elif value > low_high[1]:
                    ranges[feat] = (low_high[0], value)

    def _mark_tested(self, rule: Rule) -> None:
        if rule.untested:
            rule.untested = False
            sibling = self._rules.get(rule.sibling) if rule.sibling is not None else None
            if sibling is not None:
                sibling.untested = False

    def _add(self, rule: Rule) -> None:
        self._rules[rule.id] = rule
        self._by_action.setdefault(rule.action, {})[rule.id] = rule
        self._by_key.setdefault(rule.key, {})[rule.id] = rule
        if rule.sibling is not None:
            self._index_sensors(rule)

    def _drop(self, rule: Rule) -> None:
        del self._rules[rule.id]
        del self._by_action[rule.action][rule.id]
        del self._by_key[rule.key][rule.id]
        if rule.sibling is not None:
            self._unindex_sensors(rule)

    def _index_sensors(self, rule: Rule) -> None:
        keys = tuple((feat, rule.action) for feat in _sensors_named(rule))
        if keys:
            self._sensors_of[rule.id] = keys
            for key in keys:
                self._by_sensor.setdefault(key, {})[rule.id] = rule

    def _unindex_sensors(self, rule: Rule) -> None:
        for key in self._sensors_of.pop(rule.id, ()):
            del self._by_sensor[key][rule.id]

    def _new_id(self) -> int:
        self._next_id += 1
        return self._next_id - 1

    # -- forgetting and relevance ------------------------------------------------------------

    def _reject(self, rule: Rule, *, contradiction: bool, done: _Adaptation) -> None:
        """Forget ``rule`` and its sibling; update the relevance rows (scenarios 2 and 3).

        A contradiction counts against the pair's own row (``C0`` was irrelevant to the action)
        and against the row of every scalar sensor its cause names (``C_X`` was incorrect).
        """
        doomed = [rule]
        if rule.sibling is not None and rule.sibling in self._rules:
            doomed.append(self._rules[rule.sibling])
        key = rule.key
        for gone in doomed:
            self._drop(gone)
            done.rejected.append(gone.id)
        self.rejected_count += len(doomed)
        row = self.relevance.row(*key)
        row.rejected += len(doomed)
        if contradiction:
            self._count_contradiction(rule, done)
        if row.relevant and not self._by_key.get(key):  # scenario 2
            self._make_irrelevant(key, done)

    def _on_probation(self, rule: Rule) -> bool:
        """A sensor's single rule one contradiction short of its row being irrelevant.

        Its failure is a contradiction: a sensor revived by forced relevance starts there, and is
        judged on its first failure again instead of being split into pairs afresh.
        """
        if rule.sibling is not None or rule.p0.feature.attr != "value":
            return False
        row = self.relevance.rows.get(rule.key)
        limit = self.config.contradictions_to_irrelevant - 1
        return row is not None and row.contradictions >= limit

    def _count_contradiction(self, rule: Rule, done: _Adaptation) -> None:
        """Scenario 3: one contradiction against the pair's row and its cause's sensors' rows.

        Every scalar sensor's row the pair's conditions after ``C0`` name counts it too; a row
        that reaches ``contradictions_to_irrelevant`` is irrelevant.
        """
        action = rule.action
        blamed = [rule.key]
        for condition in rule.conditions[1:]:
            for atom in condition_atoms(condition):
                key = (atom.feature, action)
                if atom.feature.attr == "value" and key not in blamed:
                    blamed.append(key)
        for key in blamed:
            row = self.relevance.row(*key)
            row.contradictions += 1
            if row.contradictions >= self.config.contradictions_to_irrelevant:
                self._make_irrelevant(key, done)  # the whole row is forgotten

    def _make_irrelevant(self, key: tuple[Feature, str], done: _Adaptation) -> None:
        """Forget the row's rules and make it irrelevant.

        For a scalar sensor's row, the pairs of its action that name it go too
        (:meth:`_forget_naming`).
        """
        row = self.relevance.row(*key)
        survivors = list(self._by_key.get(key, {}).values())
        for gone in survivors:
            self._drop(gone)
            done.rejected.append(gone.id)
        self.rejected_count += len(survivors)
        row.rejected += len(survivors)
        if row.relevant:
            row.relevant = False
            done.irrelevant.append(key)
            if key[0].attr == "value":
                self._forget_naming(key, done)

    def _forget_naming(self, key: tuple[Feature, str], done: _Adaptation) -> None:
        """Forget, with their siblings, the pairs of ``key``'s action that name its feature.

        Their ``C_X`` (or a refinement's ``C_Y``) and ``P_X`` lean on a feature judged
        irrelevant to the action. Nothing of their lineage is kept: eq. 4 makes ``C0 → A → P0``
        again the next time ``P0`` is observed and no rule predicted it. Their own rows are not
        blamed (scenario 2 counts rejections, not this).
        """
        naming = self._by_sensor.get(key, {})
        parents: list[Rule] = []
        for rule_id in sorted(naming):  # id order: a refinement re-indexes a pair at the end
            rule = naming.get(rule_id)
            if rule is None:  # gone as the sibling of an earlier one
                continue
            for gone in (rule, self._rules.get(rule.sibling)):  # type: ignore[arg-type]
                if gone is None or gone.id not in self._rules:
                    continue
                self._drop(gone)
                done.rejected.append(gone.id)
                self.rejected_count += 1
                if gone.kind == "a" and _split_on(gone, key[0]):
                    parents.append(gone)
        for split in parents:
            self._restore_parent(split, key[0].percept, done)

    def _restore_parent(self, split: Rule, sensor: str, done: _Adaptation) -> None:
        """``C0 → A → P0`` again, from the ``a`` rule of a pair split on ``sensor``.

        The split rested on a feature now judged irrelevant; what the rule knew before it (the
        ``a`` rule kept its statistics) is kept, without the sensor's. Not for a row judged
        irrelevant itself, never a duplicate, and not past ``max_rules``.
        """
        action, c0, p0 = split.action, split.c0, split.p0
        if not self.relevance.is_relevant(*split.key):  # the row itself went (P0 names it)
            return
        if any(r.c0 == c0 and r.p0 == p0 for r in self._by_key.get(split.key, {}).values()):
            return
        rule = self._single(
            action,
            c0,
            p0,
            (split.base_condition_scene, split.base_consequence_scene),
            done,
            effects={f: stats for f, stats in split.effects.items() if f.percept != sensor},
            outcomes=dict(split.outcomes),
        )
        if rule is not None:
            self._add(rule)
            done.created.append(rule.id)

    def _force_relevance(self, action: str, changes: tuple[Prediction, ...]) -> list[Feature]:
        """Scenario 4: count executions where no relevant feature changed; revive after N.

        A scalar sensor's row revived comes back on probation: its next contradiction, or a
        failure of one of its single rules, makes it irrelevant again (a sensor is judged on its
        own past, not afresh each time).
        """
        relevance = self.relevance
        if any(relevance.is_relevant(change.feature, action) for change in changes):
            relevance.quiet[action] = 0
            return []
        quiet = relevance.quiet.get(action, 0) + 1
        if quiet < self.config.forced_relevance_after:
            relevance.quiet[action] = quiet
            return []
        relevance.quiet[action] = 0
        revived = relevance.reactivate(action)
        for feat in revived:  # a sensor judged irrelevant before is on probation
            if feat.attr == "value":
                relevance.row(feat, action).contradictions = (
                    self.config.contradictions_to_irrelevant - 1
                )
        return revived

    # -- surprises ---------------------------------------------------------------------------

    def _surprise(self, rule: Rule, before: Scene, after: Scene, done: _Adaptation) -> None:
        self.surprise_count += 1
        relevance, action = self.relevance, rule.action
        mentioned = frozenset(
            atom.feature.percept
            for condition in rule.conditions
            for atom in condition_atoms(condition)
        )
        base = rule.base_condition_scene
        candidates = self._candidates.get(id(base))
        if candidates is None:
            ever_changed, row_of = relevance.changed, relevance.rows.get

            def usable(feat: Feature) -> bool:
                # ever_changed(feat) and is_relevant(feat, action), without two calls a feature
                if feat not in ever_changed:
                    return False
                row = row_of((feat, action))
                return row is None or row.relevant

            candidates = difference_candidates(
                base,
                before,
                usable=usable,
                ranges=self._ranges,
                tolerance=self._tolerance,
            )
            self._candidates[id(base)] = candidates
        causes = select_causes(
            candidates,
            mentioned,
            self.config.max_causes,
            usable=lambda feat: relevance.is_relevant(feat, action),
        )
        done.surprises.append(
            Surprise(
                rule.id,
                tuple(c.condition for c in causes),
                rule.conditions,
                rule.action,
                rule.predictions,
            )
        )
        if not causes:
            return
        if rule.sibling is None:
            self._split(rule, causes, before, after, done)
        elif rule.refinements < self.config.max_refinements:
            self._refine(rule, causes, done)

    def _split(
        self, rule: Rule, causes: tuple[Cause, ...], before: Scene, after: Scene, done: _Adaptation
    ) -> None:
        """Eqs. 5–6: the single rule is replaced by one complementary pair per cause.

        Only as many pairs as ``max_rules`` leaves room for are made; none, and the rule stays.
        """
        room = (self.config.max_rules - len(self._rules) + 1) // 2
        if room < len(causes):
            done.capped += 2 * (len(causes) - max(room, 0))
            self.capped_count += 2 * (len(causes) - max(room, 0))
            if room <= 0:
                return
            causes = causes[:room]
        self._drop(rule)
        c0, p0 = rule.c0, rule.p0
        for cause in causes:
            px = observed_consequence(cause.condition, before, after, self._tolerance)
            a_id, b_id = self._new_id(), self._new_id()
            a = Rule(
                id=a_id,
                action=rule.action,
                conditions=(c0, cause.condition),
                predictions=PredOr((p0, PredNot(px))),
                p0=p0,
                px=px,
                kind="a",
                sibling=b_id,
                base_condition_scene=rule.base_condition_scene,
                base_consequence_scene=rule.base_consequence_scene,
                tolerance=self._tolerance,
                untested=True,
                effects=dict(rule.effects),
                outcomes=dict(rule.outcomes),
            )
            # A keeps the old rule's statistics; a percept new to it is measured on its base.
            new_percepts = tuple(
                p for p in a.predicted_percepts if p not in rule.predicted_percepts
            )
            fold_effects(a.effects, new_percepts, a.base_condition_scene, a.base_consequence_scene)
            b = Rule(
                id=b_id,
                action=rule.action,
                conditions=(c0, *complement((cause.condition,))),
                predictions=PredAnd((PredNot(p0), px)),
                p0=p0,
                px=px,
                kind="b",
                sibling=a_id,
                base_condition_scene=before,
                base_consequence_scene=after,
                tolerance=self._tolerance,
                untested=True,
            )
            fold_effects(b.effects, b.predicted_percepts, before, after)
            if self.config.record_outcomes:
                fold_outcomes(b.outcomes, before, after)
            self._add(a)
            self._add(b)
            done.pairs.append((a_id, b_id))

    def _refine(self, rule: Rule, causes: tuple[Cause, ...], done: _Adaptation) -> None:
        """Eqs. 9–10: the surprised rule gains each ``C_Y``; its sibling negates the whole φ."""
        assert rule.sibling is not None
        sibling = self._rules[rule.sibling]
        phi: tuple[ConditionExpr, ...] = rule.conditions[1:]
        for cause in causes:
            phi = (*phi, cause.condition)
        if 1 + sum(len(condition_atoms(c)) for c in phi) > self.config.max_condition_atoms:
            return
        self._unindex_sensors(rule)
        self._unindex_sensors(sibling)
        rule.conditions = (rule.c0, *phi)
        sibling.conditions = (sibling.c0, *complement(phi))
        self._index_sensors(rule)
        self._index_sensors(sibling)
        rule.refinements = sibling.refinements = rule.refinements + 1
        done.refined.append((rule.id, sibling.id))

    # -- creation ----------------------------------------------------------------------------

    def _single(
        self,
        action: str,
        c0: Condition,
        p0: Prediction,
        base: tuple[Scene, Scene],
        done: _Adaptation,
        **stats: Any,
    ) -> Rule | None:
        """A new single rule ``C0 -> action -> P0`` (not yet added); None at ``max_rules``."""
        if len(self._rules) >= self.config.max_rules:
            done.capped += 1
            self.capped_count += 1
            return None
        return Rule(
            id=self._new_id(),
            action=action,
            conditions=(c0,),
            predictions=p0,
            p0=p0,
            px=None,
            kind="single",
            sibling=None,
            base_condition_scene=base[0],
            base_consequence_scene=base[1],
            tolerance=self._tolerance,
            **stats,
        )

    def _create(
        self,
        matching: list[Rule],
        changes: tuple[Prediction, ...],
        before: Scene,
        action: str,
        after: Scene,
        done: _Adaptation,
    ) -> None:
        """Eq. 4: one ``C0 → A → P0`` per relevant change no matching rule spoke of."""
        covered = {
            atom.feature
            for rule in matching
            for atom in _atoms_about(rule, rule.c0.feature.percept)
        }
        row_of = self.relevance.rows.get
        for change in changes:
            feat = change.feature
            if feat in covered:
                continue
            row = row_of((feat, action))  # is_relevant, inlined: it runs for every change
            if row is not None and not row.relevant:
                continue
            exists = feature(feat.percept, "exists")
            appeared = feat.attr == "exists" and change.op is Op.PRESENT
            c0 = Condition(exists, Op.ABSENT if appeared else Op.PRESENT, 0.0)
            if any(
                r.c0 == c0 and r.p0 == change for r in self._by_key.get((feat, action), {}).values()
            ):
                continue  # never a duplicate, even of a rule that did not match
            rule = self._single(action, c0, change, (before, after), done)
            if rule is None:
                continue
            fold_effects(rule.effects, rule.predicted_percepts, before, after)
            if self.config.record_outcomes:
                fold_outcomes(rule.outcomes, before, after)
            self._add(rule)
            done.created.append(rule.id)

    # -- state and saving --------------------------------------------------------------------

    def state(self) -> LearnerState:
        """A snapshot of everything but the config (copies: learning on does not change it)."""
        return LearnerState(
            steps=self.steps,
            next_id=self._next_id,
            rejected_count=self.rejected_count,
            surprise_count=self.surprise_count,
            capped_count=self.capped_count,
            actions=self.actions,
            ranges=dict(sorted(self._ranges.items())),
            relevance=copy_relevance(self.relevance),
            rules=tuple(rule.copy() for rule in self._rules.values()),
        )

    @classmethod
    def from_state(cls, state: LearnerState, config: LearnerConfig | None = None) -> Learner:
        """The learner ``state`` describes, with ``config``; it goes on exactly as one would.

        Raises:
            ModelError: the state breaks an invariant (:meth:`LearnerState.problems`).
        """
        problems = state.problems()
        if problems:
            raise ModelError(f"learner state: {problems[0][1]}")
        learner = cls(config)
        learner.steps = state.steps
        learner._next_id = state.next_id
        learner.rejected_count = state.rejected_count
        learner.surprise_count = state.surprise_count
        learner.capped_count = state.capped_count
        learner._by_action = {action: {} for action in state.actions}
        learner._ranges = dict(state.ranges)
        learner.relevance = copy_relevance(state.relevance)
        for rule in state.rules:
            learner._add(rule.copy(tolerance=learner._tolerance))
        return learner

    def index_problems(self) -> list[str]:
        """Whether the lookup indexes (by action, by relevance row) hold exactly the rules."""
        ids = sorted(self._rules)
        problems = []
        if sorted(rid for by_id in self._by_action.values() for rid in by_id) != ids:
            problems.append("the by-action index does not hold exactly the active rules")
        if sorted(rid for by_id in self._by_key.values() for rid in by_id) != ids:
            problems.append("the by-row index does not hold exactly the active rules")
        named = {
            ((feat, rule.action), rule.id)
            for rule in self._rules.values()
            if rule.sibling is not None
            for feat in _sensors_named(rule)
        }
        if named != {(key, rid) for key, by_id in self._by_sensor.items() for rid in by_id}:
            problems.append("the by-sensor index does not hold exactly the pairs naming sensors")
        return problems

    def to_json(self) -> dict[str, Any]:
        """The whole learner as a JSON object (``{"format": "sbl-model", "version": 1, ...}``)."""
        return model_io.to_json(self.config, self.state())

    def dumps(self) -> str:
        """The saved text of :meth:`save`: the JSON object with one rule a line."""
        return model_io.dumps(self.config, self.state())

    @classmethod
    def from_json(cls, obj: Any, *, where: str = "model") -> Learner:
        """Validate and rebuild a learner; ``ModelError`` (naming ``where``) if malformed."""
        config, state = model_io.from_json(obj, where=where)
        return cls.from_state(state, config)

    def save(self, path: str | os.PathLike[str]) -> None:
        """Write the model atomically, one rule per line (``ModelError`` if it cannot)."""
        model_io.save(path, self.config, self.state())

    @classmethod
    def load(cls, path: str | os.PathLike[str]) -> Learner:
        """Read a model written by :meth:`save`; errors name the file and line."""
        config, state = model_io.load(path)
        return cls.from_state(state, config)


def replay(learner: Learner, entries: Iterable[LogEntry]) -> list[StepReport]:
    """Observe every entry that has an action, with the next entry's scene as its outcome.

    This is how ``sbl learn`` replays a log: an entry without an action (a trial's last) and the
    last entry (whose outcome was never recorded) teach nothing.

    >>> from sbl.percepts import Scene
    >>> red = [Scene.from_json({"Red": {"size": s, "x": 32, "y": 10}}) for s in (100, 150)]
    >>> reports = replay(Learner(), [LogEntry(red[0], "forward"), LogEntry(red[1])])
    >>> [report.created for report in reports]
    [(1,)]
    """
    return [
        learner.observe(here.scene, here.action, following.scene)
        for here, following in pairwise(entries)
        if here.action is not None
    ]


def _check_action(action: object) -> None:
    if not isinstance(action, str):
        raise TypeError(f"observe: action must be a string, got {type(action).__name__}")
    problem = name_problem(action)
    if problem is not None:
        shown = repr(action) if len(action) <= 40 else repr(action[:40]) + "..."
        raise SceneError(f"observe: action {shown}: {problem}")


def _check_scenes(before: object, after: object) -> None:
    for name, value in (("before", before), ("after", after)):
        if not isinstance(value, Scene):
            raise TypeError(
                f"observe: {name} must be a Scene (Scene.from_json builds one from a dict), "
                f"got {type(value).__name__}"
            )


def _split_on(rule: Rule, feat: Feature) -> bool:
    """Whether the pair's cause ``C_X`` (its first condition after ``C0``) names ``feat``."""
    return len(rule.conditions) > 1 and any(
        atom.feature == feat for atom in condition_atoms(rule.conditions[1])
    )


def _sensors_named(rule: Rule) -> list[Feature]:
    """The scalar sensors' features a condition after ``C0`` or a prediction of ``rule`` names."""
    found = [
        atom.feature
        for condition in rule.conditions[1:]
        for atom in condition_atoms(condition)
        if atom.feature.attr == "value"
    ]
    found += [
        atom.feature for atom in prediction_atoms(rule.predictions) if atom.feature.attr == "value"
    ]
    return sorted(set(found))


def _atoms_about(rule: Rule, percept: str) -> list[Prediction]:
    return [atom for atom in prediction_atoms(rule.predictions) if atom.feature.percept == percept]
