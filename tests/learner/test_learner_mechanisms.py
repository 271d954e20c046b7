"""One test or a few per mechanism of the learner."""

from __future__ import annotations

from collections.abc import Callable
from itertools import pairwise

import pytest
from learner_paper_logs import FIG3, FIG4, scene

from sbl.errors import ConfigError
from sbl.learner import ChangeStats, Learner, LearnerConfig, Op, replay
from sbl.learner.analysis import (
    Cause,
    difference_candidates,
    observed_changes,
    observed_consequence,
    select_causes,
)
from sbl.learner.expressions import (
    CondAnd,
    Condition,
    CondNot,
    PredAnd,
    Prediction,
    PredNot,
    PredOr,
    complement,
    condition_depth,
    format_number,
)
from sbl.learner.operators import DeadBand, compare_change, compare_value, symbol
from sbl.percepts import Feature, Scene
from sbl.runlog import LogEntry

TOL = LearnerConfig().tolerance
RED_SIZE = Feature("Red", "size")


def causes(
    base: Scene,
    surprised: Scene,
    mentioned: frozenset[str],
    limit: int,
    usable: Callable[[Feature], bool] = lambda feature: True,
) -> tuple[Cause, ...]:
    """The causes the learner would pick, the way it picks them (no ranges seen yet)."""
    candidates = difference_candidates(base, surprised, usable=usable, ranges={}, tolerance=TOL)
    return select_causes(candidates, mentioned, limit)


# -- operators and tolerance ------------------------------------------------------------------


def test_dead_band_absolute_and_relative() -> None:
    band = DeadBand(abs_tol=2.0, rel_tol=0.05)
    assert band.width(10.0) == 2.0 and band.width(100.0) == 5.0
    assert not compare_change(Op.GT, 100.0, 105.0, band)
    assert compare_change(Op.GT, 100.0, 105.1, band)
    assert compare_change(Op.LT, 100.0, 94.0, band)
    assert compare_change(Op.EQ, 100.0, 104.0, band) and not compare_change(Op.EQ, 100, 106, band)
    assert compare_change(Op.GE, 100.0, 96.0, band) and not compare_change(Op.GE, 100, 94, band)
    assert compare_change(Op.LE, 100.0, 104.0, band) and not compare_change(Op.LE, 100, 106, band)


def test_condition_value_operators() -> None:
    band = DeadBand(1.0, 0.0)
    assert compare_value(Op.LT, 1.0, 2.0, band) and not compare_value(Op.LT, 2.0, 2.0, band)
    assert compare_value(Op.LE, 2.0, 2.0, band)
    assert compare_value(Op.EQ, 2.9, 2.0, band) and not compare_value(Op.EQ, 3.1, 2.0, band)
    assert compare_value(Op.GE, 2.0, 2.0, band) and compare_value(Op.GT, 2.1, 2.0, band)
    with pytest.raises(ValueError):
        compare_value(Op.PRESENT, 1.0, 0.0, band)


def test_symbols_paper_and_ascii() -> None:
    assert [symbol(op, "size") for op in (Op.LT, Op.LE, Op.EQ, Op.GE, Op.GT)] == [
        "↓",
        "↓=",
        "=",
        "↑=",
        "↑",
    ]
    assert symbol(Op.GT, "x") == "x↑" and symbol(Op.LT, "y") == "y↓"
    assert symbol(Op.GT, "x", ascii=True) == "x+" and symbol(Op.GT, "value", ascii=True) == "up"
    assert symbol(Op.PRESENT, "exists") == "%" and symbol(Op.ABSENT, "exists") == "~"


def test_presence_and_absence() -> None:
    here = scene(Red=(10, 1, 1))
    gone = scene()
    present = Condition(Feature("Red", "exists"), Op.PRESENT)
    assert present.holds(here, TOL) and not present.holds(gone, TOL)
    assert Condition(Feature("Red", "exists"), Op.ABSENT).holds(gone, TOL)
    assert Prediction(Feature("Red", "exists"), Op.ABSENT).holds(here, gone, TOL)
    # A value test of an absent percept is false, so its negation is true.
    below = Condition(RED_SIZE, Op.LT, 100.0)
    assert not below.holds(gone, TOL) and CondNot(below).holds(gone, TOL)
    assert not Prediction(RED_SIZE, Op.GT).holds(here, gone, TOL)


def test_operator_must_fit_the_attribute() -> None:
    with pytest.raises(ValueError):
        Condition(RED_SIZE, Op.PRESENT)
    with pytest.raises(ValueError):
        Prediction(Feature("Red", "exists"), Op.GT)


def test_printing() -> None:
    white = Condition(Feature("White", "exists"), Op.PRESENT)
    red = Condition(RED_SIZE, Op.LT, 1250.0)
    assert CondNot(white).text() == "¬(White,%,0)"
    assert CondNot(CondAnd((white, red))).text() == "¬((White,%,0) ∧ (Red,↓,1250))"
    assert CondNot(CondAnd((white, red))).text(ascii=True) == "!((White,%,0) ^ (Red,down,1250))"
    assert Condition(Feature("Red", "x"), Op.LT, 32.0).text() == "(Red,x↓,32)"
    assert Condition(Feature("range", "value"), Op.GT, 0.5).text() == "(range,↑,0.5)"
    up = Prediction(RED_SIZE, Op.GT)
    white_absent = Prediction(Feature("White", "exists"), Op.ABSENT)
    assert PredNot(white_absent).text() == "(White,%)"
    assert PredNot(up).text() == "¬(Red,↑)"
    assert PredOr((up, PredNot(white_absent))).text() == "(Red,↑) ∨ (White,%)"
    assert PredNot(PredOr((up, white_absent))).text() == "¬((Red,↑) ∨ (White,~))"
    assert PredAnd((PredNot(up), white_absent)).text(ascii=True) == "!(Red,up) ^ (White,~)"
    assert Prediction(Feature("range", "value"), Op.LT).text() == "(range,↓)"
    assert format_number(2.0) == "2" and format_number(0.123456) == "0.1235"


def test_config_is_validated() -> None:
    with pytest.raises(ConfigError):
        LearnerConfig(max_causes=0)
    with pytest.raises(ConfigError):
        LearnerConfig(size_abs_tol=-1.0)
    with pytest.raises(ConfigError):
        LearnerConfig.from_json({"nonsense": 1})
    assert LearnerConfig.from_json(LearnerConfig().to_json()) == LearnerConfig()


# -- creation ---------------------------------------------------------------------------------


def test_changes_observed_with_every_operator() -> None:
    before = scene(Red=(100, 10, 10), Blue=(50, 5, 5), range=0.5)
    after = scene(Red=(101, 20, 8), Green=(30, 1, 1), range=0.3)
    texts = [change.text() for change in observed_changes(before, after, TOL)]
    assert texts == ["(Blue,~)", "(Green,%)", "(Red,x↑)", "(Red,y↓)", "(range,↓)"]


def test_appearing_percept_gets_absence_as_c0() -> None:
    learner = Learner()
    learner.observe(scene(range=0.5), "left", scene(Green=(30, 1, 1), range=0.5))
    assert [str(rule) for rule in learner.rules] == ["(Green,~,0) → LEFT → (Green,%)"]


def test_no_duplicates() -> None:
    learner = Learner()
    before, after = scene(Red=(100, 10, 10)), scene(Red=(150, 10, 10))
    learner.observe(before, "forward", after)
    report = learner.observe(before, "forward", after)
    assert report.created == () and report.succeeded == (1,)
    assert len(learner.rules) == 1
    # Another action keeps its own rules.
    assert learner.observe(before, "back", after).created == (2,)


def test_no_change_no_rule() -> None:
    learner = Learner()
    report = learner.observe(scene(Red=(100, 10, 10)), "forward", scene(Red=(101, 10.5, 10)))
    assert report.changes == () and learner.rules == []


# -- analysis ---------------------------------------------------------------------------------


def test_novel_causes_before_ordinary() -> None:
    base = scene(Red=(100, 10, 10), Blue=(50, 5, 5))
    surprised = scene(Red=(200, 10, 10), Blue=(90, 5, 5))
    found = causes(base, surprised, frozenset({"Red"}), 2)
    assert [cause.condition.text() for cause in found] == ["(Blue,↓,70)"]
    only_ordinary = causes(base, surprised, frozenset({"Red", "Blue"}), 2)
    assert [c.condition.text() for c in only_ordinary] == ["(Blue,↓,70)", "(Red,↓,150)"]
    assert not only_ordinary[0].novel


def test_cause_ranking_existence_then_difference_then_name() -> None:
    base = scene(Red=(100, 10, 10), Blue=(50, 5, 5), Green=(10, 1, 1))
    surprised = scene(Red=(100, 30, 12), Blue=(50, 25, 5))
    found = causes(base, surprised, frozenset(), 5)
    # Ties of normalised difference (1.0 each) break by name.
    assert [c.condition.text() for c in found] == [
        "(Green,%,0)",
        "(Blue,x↓,15)",
        "(Red,x↓,20)",
        "(Red,y↓,11)",
    ]


def test_irrelevant_feature_is_no_cause() -> None:
    base = scene(Red=(100, 10, 10), Blue=(50, 5, 5))
    surprised = scene(Red=(100, 10, 10), Blue=(90, 5, 5))
    found = causes(
        base,
        surprised,
        frozenset({"Red"}),
        2,
        usable=lambda feature: feature != Feature("Blue", "size"),
    )
    assert found == ()


def test_no_cause_reported_as_such() -> None:
    learner = Learner()
    before, after = scene(Red=(100, 10, 10)), scene(Red=(150, 10, 10))
    learner.observe(before, "forward", after)
    report = learner.observe(before, "forward", before)
    (surprise,) = report.surprises
    assert surprise.no_cause and surprise.rule == 1 and report.pairs == ()
    assert [rule.id for rule in learner.rules] == [1]


def test_px_for_a_value_cause_without_change_is_equality() -> None:
    cause = Condition(RED_SIZE, Op.LT, 850.0)
    same = scene(Red=(900, 1, 1))
    assert observed_consequence(cause, same, same, TOL).text() == "(Red,=)"
    assert observed_consequence(cause, same, scene(), TOL).text() == "(Red,~)"


# -- pairs, refinement, rejection -------------------------------------------------------------


def test_refinement_of_the_surprised_rule_and_its_sibling() -> None:
    learner = Learner(LearnerConfig(max_causes=1))
    replay(learner, FIG3)
    a, b = learner.rule(7), learner.rule(8)
    # B = (Red,%,0) ∧ ¬(White,%,0) predicts Red does not grow; here it grows while Blue shows.
    red_only = scene(Red=(1300, 40, 14), range=0.8)
    assert 8 in learner.observe(red_only, "forward", red_only).succeeded  # first use: tested
    before = scene(Red=(1300, 40, 14), Blue=(400, 60, 12), range=0.8)
    report = learner.observe(before, "forward", scene(Red=(1500, 40, 18), range=0.8))
    assert 8 in report.failed and report.refined == ((8, 7),)
    assert str(b) == "(Red,%,0) ∧ ¬(White,%,0) ∧ (Blue,~,0) → FORWARD → ¬(Red,↑) ∧ (White,~)"
    assert str(a) == "(Red,%,0) ∧ ¬(¬(White,%,0) ∧ (Blue,~,0)) → FORWARD → (Red,↑) ∨ (White,%)"
    assert a.matches(before) and not b.matches(before)
    # Refined again, from the other side: now A is surprised and gains C_Y.
    report = learner.observe(before, "forward", before)
    assert 7 in report.failed and report.refined == ((7, 8),)
    # Both Blue's and White's existence differ (ordinary causes now): ties break by name.
    blue_absent = Condition(Feature("Blue", "exists"), Op.ABSENT)
    assert len(a.conditions) == 3 and a.conditions[2] == blue_absent
    # B is C0 ∧ ¬(φ_A), simplified by De Morgan so that no negation nests in a negated group.
    assert b.conditions[1:] == complement(a.conditions[1:])
    assert str(b).startswith("(Red,%,0) ∧ ((¬(White,%,0) ∧ (Blue,~,0)) ∨ ¬(Blue,~,0)) →")
    assert max(condition_depth(c) for c in b.conditions) == 0
    assert not a.matches(before) and b.matches(before)
    negation = CondNot(CondAnd(a.conditions[1:]))
    for probe in (before, red_only, scene(Red=(1300, 40, 14), White=(900, 30, 40))):
        assert b.matches(probe) == (b.c0.holds(probe, TOL) and negation.holds(probe, TOL))


def test_rejection_after_three_failures_in_a_row() -> None:
    learner = Learner()
    before, after = scene(Red=(100, 10, 10)), scene(Red=(150, 10, 10))
    learner.observe(before, "forward", after)
    reports = [learner.observe(before, "forward", before) for _ in range(3)]
    assert [r.rejected for r in reports] == [(), (), (1,)]
    assert learner.rules == [] and learner.rejected_count == 1
    assert reports[-1].irrelevant == ((RED_SIZE, "forward"),)
    # Scenario 2: the feature is now irrelevant for forward, so no new rule is made for it ...
    assert learner.observe(before, "forward", after).created == ()
    # ... but it still is for another action.
    assert learner.observe(before, "back", after).created != ()


def test_pair_rejected_after_three_failures_once_tested() -> None:
    learner = Learner(LearnerConfig(max_causes=1))
    replay(learner, FIG3)
    red_only = scene(Red=(1300, 40, 14), range=0.8)
    # B's first use succeeds (Red does not grow, White stays away): the pair is tested.
    assert learner.observe(red_only, "forward", red_only).succeeded[-1] == 8
    grows = scene(Red=(1600, 40, 14), range=0.8)
    reports = [learner.observe(red_only, "forward", grows) for _ in range(3)]
    assert [8 in r.failed for r in reports] == [True, True, True]
    assert reports[-1].rejected == (8, 7)


def test_abstracted_rules() -> None:
    learner = Learner()
    replay(learner, FIG3)
    abstracted = {rule.source: str(rule) for rule in learner.abstracted_rules()}
    assert abstracted[8] == "(Red,%,0) → FORWARD → (White,~)"
    assert abstracted[2] == "(Red,%,0) → FORWARD → (Red,y↑)"
    assert 7 not in abstracted and len(abstracted) == len(learner.rules) - 1


def test_effects_are_running_means_over_successes() -> None:
    learner = Learner()
    replay(learner, FIG3)
    f2 = learner.rule(2)
    assert f2.successes == 1 and f2.failures == 0
    red_y, red_size = f2.effects[Feature("Red", "y")], f2.effects[RED_SIZE]
    assert (red_y.n, red_y.mean_delta, red_y.mean_after) == (2, 4.0, 16.0)
    assert (red_size.n, red_size.mean_delta, red_size.mean_after) == (2, 150.0, 1300.0)
    assert Feature("White", "y") not in f2.effects
    exists = f2.effects[Feature("Red", "exists")]
    assert (exists.n, exists.mean_delta, exists.mean_after) == (2, 0.0, 1.0)
    b = learner.rule(8)
    red, white = b.effects[RED_SIZE], b.effects[Feature("White", "exists")]
    assert (red.n, red.mean_delta, red.mean_after) == (1, 0.0, 1300.0)
    assert (white.n, white.mean_delta, white.mean_after) == (1, 0.0, 0.0)


def test_expected_change_follows_the_starting_value() -> None:
    # A blob that grows by a tenth of its size: the change regresses on the size it starts from.
    stats = ChangeStats(0, 0.0, 0.0, 0)
    for size in (100.0, 200.0, 300.0, 400.0, 500.0):
        stats = stats.updated(size, size * 1.1)
    assert stats.mean_delta == pytest.approx(30.0)
    assert stats.expected_delta(300.0) == pytest.approx(30.0)
    assert 30.0 < stats.expected_delta(450.0) < 45.0
    assert stats.expected_delta(10_000.0) == stats.expected_delta(300.0 + 2 * (20_000.0**0.5))


def test_effects_of_an_appearing_percept_keep_where_it_appeared() -> None:
    learner = Learner()
    for x in (60.0, 62.0):
        learner.observe(scene(range=0.5), "left", scene(Green=(30, x, 20), range=0.5))
    (rule,) = learner.rules
    assert rule.successes == 1
    assert rule.effects[Feature("Green", "x")] == ChangeStats(2, 0.0, 61.0, n_delta=0)
    assert rule.effects[Feature("Green", "exists")] == ChangeStats(2, 1.0, 1.0)


def test_surprise_probability_threshold() -> None:
    learner = Learner(LearnerConfig(surprise_min_probability=0.5))
    before, after = scene(Red=(100, 10, 10)), scene(Red=(150, 10, 10))
    learner.observe(before, "forward", after)
    learner.observe(before, "forward", after)  # one success
    first = learner.observe(before, "forward", before)  # P was 1.0: a surprise
    second = learner.observe(before, "forward", before)  # P was 0.5: still a surprise
    third = learner.observe(before, "forward", before)  # P was 1/3: no surprise, rejected
    assert len(first.surprises) == 1 and len(second.surprises) == 1
    assert third.surprises == () and third.rejected == (1,)


# -- relevance --------------------------------------------------------------------------------


def test_scenario1_a_feature_that_never_changed_is_no_cause() -> None:
    learner = Learner()
    learner.observe(scene(Red=(100, 10, 10), c=1.0), "forward", scene(Red=(150, 10, 10), c=1.0))
    # A jump in the log: c differs between the scenes but has never changed within a step.
    report = learner.observe(
        scene(Red=(100, 10, 10), c=5.0), "forward", scene(Red=(100, 10, 10), c=5.0)
    )
    assert report.surprises[0].no_cause


def test_scenario2_all_c0_rules_rejected() -> None:
    learner = Learner()
    reports = replay(learner, FIG4)
    assert learner.relevance.irrelevant("right") == [(Feature("White", "y"), "right")]
    assert reports[-1].irrelevant == ((Feature("White", "y"), "right"),)
    assert learner.relevance.is_relevant(Feature("White", "y"), "forward")


def test_scenario3_many_contradictions() -> None:
    steps = [
        LogEntry(scene(White=(1500, 32, 40), Red=(800, 20, 12), Blue=(300, 50, 12)), "right"),
        LogEntry(scene(White=(1500, 32, 36), Red=(900, 20, 12), Blue=(350, 50, 12)), "right"),
        LogEntry(scene(White=(1500, 32, 36), Red=(1000, 20, 12), Blue=(400, 50, 12)), "right"),
        LogEntry(scene(White=(1500, 32, 32), Red=(1100, 20, 12), Blue=(450, 50, 12))),
    ]
    gentle = Learner(LearnerConfig(max_causes=2))
    reports = replay(gentle, steps)
    assert reports[1].pairs == ((4, 5), (6, 7))
    assert reports[2].rejected == (5, 4, 7, 6)  # each pair on its own
    strict = Learner(LearnerConfig(max_causes=2, contradictions_to_irrelevant=1))
    reports = replay(strict, steps)
    # The first contradiction makes White.y irrelevant for right and forgets the other pair too.
    assert reports[2].rejected == (5, 4, 6, 7)
    assert reports[2].irrelevant == ((Feature("White", "y"), "right"),)


def test_scenario4_forced_relevance() -> None:
    learner = Learner()
    replay(learner, FIG4)
    white_y = Feature("White", "y")
    assert not learner.relevance.is_relevant(white_y, "right")
    ys = [30, 28, 26, 24, 22, 20, 18]
    quiet = [scene(White=(1500, 32, y)) for y in ys]
    reports = [learner.observe(a, "right", b) for a, b in pairwise(quiet)]
    assert [r.reactivated for r in reports[:5]] == [(), (), (), (), (white_y,)]
    assert all(r.created == () for r in reports[:5])
    assert learner.relevance.is_relevant(white_y, "right")
    assert [str(learner.rule(i)) for i in reports[5].created] == [
        "(White,%,0) → RIGHT → (White,y↓)"
    ]


def test_refinements_are_bounded() -> None:
    learner = Learner(LearnerConfig(max_causes=1, max_refinements=1))
    replay(learner, FIG3)
    red_only = scene(Red=(1300, 40, 14), range=0.8)
    learner.observe(red_only, "forward", red_only)  # the pair's first use succeeds
    blue = scene(Red=(1300, 40, 14), Blue=(400, 60, 12), range=0.8)
    first = learner.observe(blue, "forward", scene(Red=(1500, 40, 18), range=0.8))
    assert first.refined == ((8, 7),) and learner.rule(7).refinements == 1
    second = learner.observe(blue, "forward", blue)
    assert second.surprises[0].rule == 7 and second.refined == ()
    assert learner.rule(7).refinements == learner.rule(8).refinements == 1
