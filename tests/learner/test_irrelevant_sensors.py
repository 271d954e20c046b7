"""Extra sensors: the shortcuts that make them cheap change nothing that is learned."""

from __future__ import annotations

from itertools import pairwise

from hypothesis import given
from hypothesis import strategies as st
from learner_paper_logs import synthetic_walk

from sbl.learner import Learner, LearnerConfig, replay
from sbl.learner.analysis import (
    Difference,
    _attrs,
    difference_candidates,
    differing,
    feature,
    observed_changes,
)
from sbl.learner.checks import check_learner
from sbl.learner.expressions import Prediction, condition_atoms, prediction_atoms
from sbl.learner.operators import Op, changed, direction
from sbl.learner.rules import Rule
from sbl.percepts import Blob, Feature, Scene, Sensor
from sbl.runlog import LogEntry

TOLERANCE = LearnerConfig().tolerance

blobs = st.builds(
    Blob,
    size=st.sampled_from([0.0, 100.0, 101.0, 300.0]),
    x=st.sampled_from([1.0, 1.5, 30.0]),
    y=st.sampled_from([2.0, 2.5, 40.0]),
)
percepts = st.one_of(blobs, st.builds(Sensor, st.sampled_from([0.0, 0.5, 0.505, 1.0])))
# Few names and few values, so that equal, nearly equal and missing percepts all occur.
scenes = st.dictionaries(st.sampled_from(["Red", "Green", "c1", "c2", "range"]), percepts).map(
    Scene
)


def every_change(before: Scene, after: Scene) -> tuple[Prediction, ...]:
    """observed_changes as it was: every name of both scenes compared attribute by attribute."""
    found = []
    for name in sorted(before.keys() | after.keys()):
        old, new = before.get(name), after.get(name)
        if old is None or new is None:
            found.append(
                Prediction(feature(name, "exists"), Op.PRESENT if old is None else Op.ABSENT)
            )
            continue
        for attr in _attrs(old, new):
            a, b = old.get(attr), new.get(attr)
            assert a is not None and b is not None
            step = direction(TOLERANCE.band(attr), a, b)
            if step:
                found.append(Prediction(feature(name, attr), Op.GT if step > 0 else Op.LT))
    return tuple(found)


@given(before=scenes, after=scenes)
def test_only_differing_percepts_can_change(before: Scene, after: Scene) -> None:
    assert observed_changes(before, after, TOLERANCE) == every_change(before, after)
    names = differing(before, after)
    assert names == sorted(names)
    assert set(names) == {n for n in before.keys() | after.keys() if before.get(n) != after.get(n)}


@given(base=scenes, surprised=scenes)
def test_causes_are_the_same_whether_or_not_equal_percepts_are_skipped(
    base: Scene, surprised: Scene
) -> None:
    found = difference_candidates(
        base, surprised, usable=lambda f: f.percept != "c2", ranges={}, tolerance=TOLERANCE
    )
    expected = []
    for name in base.keys() | surprised.keys():
        old, new = base.get(name), surprised.get(name)
        if name == "c2":
            continue
        if old is None or new is None:
            op = Op.PRESENT if new is None else Op.ABSENT
            expected.append(
                Difference((0, -1.0, name, "exists"), feature(name, "exists"), op, 0.0, 1.0)
            )
            continue
        for attr in _attrs(old, new):
            a, b = old.get(attr), new.get(attr)
            assert a is not None and b is not None
            if changed(TOLERANCE.band(attr), a, b):
                diff = 1.0  # no ranges given: the two values are the range
                op = Op.LT if a < b else Op.GT
                expected.append(
                    Difference((1, -diff, name, attr), feature(name, attr), op, (a + b) / 2, diff)
                )
    assert found == tuple(sorted(expected, key=lambda d: d.rank))


def test_scenes_shared_or_copied_learn_the_same_model() -> None:
    # The learner notes value ranges once a scene when the runner hands it the last step's
    # ``after`` as the next ``before``; scenes rebuilt every step must give the same model.
    walk = synthetic_walk(seed=5, steps=300)
    shared, rebuilt = Learner(), Learner()
    replay(shared, walk)
    for here, following in pairwise(walk):
        if here.action is not None:
            before, after = Scene(dict(here.scene.items())), Scene(dict(following.scene.items()))
            rebuilt.observe(before, here.action, after)
    assert shared.dumps() == rebuilt.dumps()


def test_constant_sensors_change_nothing_in_the_model() -> None:
    walk = synthetic_walk(seed=2, steps=300)
    extra = {f"const{k}": Sensor(0.5) for k in range(30)}
    plain, padded = Learner(), Learner()
    replay(plain, walk)
    replay(padded, [LogEntry(Scene({**e.scene, **extra}), e.action) for e in walk])
    assert [str(r) for r in plain.rules] == [str(r) for r in padded.rules]
    assert plain.surprise_count == padded.surprise_count


def test_a_surprise_prints_its_rule_as_it_read_when_surprised() -> None:
    learner = Learner()
    seen = 0
    for here, following in pairwise(synthetic_walk(seed=4, steps=200)):
        if here.action is None:
            continue
        texts = {rule.id: rule.text() for rule in learner.rules}  # before this step changes them
        for surprise in learner.observe(here.scene, here.action, following.scene).surprises:
            assert surprise.rule_text == texts[surprise.rule]
            seen += 1
    assert seen > 20


RANGE = Feature("range", "value")


def _sensor_features(rule: Rule) -> set[Feature]:
    named = {a.feature for c in rule.conditions[1:] for a in condition_atoms(c)}
    named |= {a.feature for a in prediction_atoms(rule.predictions)}
    return {f for f in named if f.attr == "value"}


def test_no_kept_rule_names_a_sensor_judged_irrelevant_for_its_action() -> None:
    # Issue 31: when feature relevance judges a sensor irrelevant to an action, the pairs of that
    # action that discriminate on it (C_X, a refinement's C_Y, P_X) are forgotten with it.
    learner = Learner()
    judged, forgotten_naming = 0, 0
    for here, following in pairwise(synthetic_walk(seed=3, steps=600, sensors=5)):
        if here.action is None:
            continue
        naming = {r.id for r in learner.rules if _sensor_features(r) - {RANGE}}
        report = learner.observe(here.scene, here.action, following.scene)
        judged += sum(1 for feat, _ in report.irrelevant if feat.attr == "value")
        if report.irrelevant:
            forgotten_naming += len(naming & set(report.rejected))
        for rule in learner.rules:
            for feat in _sensor_features(rule):
                assert learner.relevance.is_relevant(feat, rule.action), (rule.text(), feat)
    assert judged > 10 and forgotten_naming > 0  # the walk does exercise it
    assert check_learner(learner) == []


def test_a_pair_split_on_a_sensor_judged_irrelevant_leaves_its_parent_rule() -> None:
    # What forgetting keeps: a pair whose cause C_X is a sensor judged irrelevant goes, and the
    # single rule it was split from, C0 -> A -> P0, is back (once, whatever the pairs of it).
    learner = Learner()
    restored = 0
    for here, following in pairwise(synthetic_walk(seed=3, steps=600, sensors=5)):
        if here.action is None:
            continue
        splits = {
            r.id: (r.action, r.c0, r.p0)
            for r in learner.rules
            if r.kind == "a"
            and _sensor_features(r) & {a.feature for a in condition_atoms(r.conditions[1])}
        }
        report = learner.observe(here.scene, here.action, following.scene)
        if not report.irrelevant:
            continue
        gone = {splits[i] for i in report.rejected if i in splits}
        for action, c0, p0 in gone:
            singles = [
                r
                for r in learner.rules
                if r.kind == "single" and (r.action, r.c0, r.p0) == (action, c0, p0)
            ]
            assert len(singles) <= 1
            restored += len(singles)
    assert restored > 0
    assert check_learner(learner) == []
