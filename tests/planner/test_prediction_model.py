"""The learned model's numeric prediction: outcomes recorded by the rules, pooled per feature."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sbl.learner import Learner, LearnerConfig
from sbl.learner import rules as learner_rules
from sbl.learner.rules import OwnFit
from sbl.percepts import Blob, Feature, Scene, Sensor, apply_change, outcome_change, own_inputs
from sbl.planner import outcomes
from sbl.planner.compiled import CompiledModel
from sbl.planner.outcomes import OutcomeModel


def red(x: float, size: float = 300.0) -> Scene:
    return Scene({"Red": Blob(size, x, 20.0), "range": Sensor(0.5)})


def strip_walk(steps: int, seed: int = 0) -> Learner:
    """A red blob that ``left`` moves 8 px right and ``right`` 8 px left, within 8..56."""
    learner = Learner(LearnerConfig(record_outcomes=True))
    rng = np.random.default_rng(seed)
    x = 32.0
    for _ in range(steps):
        action = "left" if rng.random() < 0.5 else "right"
        nxt = min(56.0, x + 8.0) if action == "left" else max(8.0, x - 8.0)
        learner.observe(red(x), action, red(nxt))
        x = nxt
    return learner


def test_the_learner_and_the_planner_share_one_change_rule() -> None:
    # One definition, in sbl.percepts: the learner measures a change with it, the planner's
    # predictors apply it, so the two cannot drift apart.
    # (Read from the modules' namespaces: they import the functions, they do not export them.)
    assert vars(learner_rules)["own_inputs"] is own_inputs is vars(outcomes)["own_inputs"]
    assert vars(learner_rules)["outcome_change"] is outcome_change
    assert vars(outcomes)["apply_change"] is apply_change
    assert own_inputs(Blob(120.0, 17.0, 9.0)) == (17.0, 289.0, 120.0)
    assert own_inputs(Sensor(0.25)) == (0.25,)
    for attr, before, after in (("size", 300.0, 450.0), ("x", 10.0, 18.5), ("value", 0.2, 0.1)):
        change = outcome_change(attr, before, after)
        assert apply_change(attr, before, change) == pytest.approx(after)
    assert outcome_change("size", 300.0, 450.0) == pytest.approx(math.log(451.0 / 301.0))


@settings(max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(st.floats(-50, 50), st.floats(0, 100), st.floats(-20, 20)),
        min_size=3,
        max_size=30,
    )
)
def test_own_fit_moments_are_the_centred_sums(rows: list[tuple[float, float, float]]) -> None:
    fit = OwnFit()
    for a, b, out in rows:
        fit = fit.updated((a, b), out)
    x = np.array([[a, b] for a, b, _ in rows])
    y = np.array([out for *_, out in rows])
    dx, dy = x - x.mean(axis=0), y - y.mean()
    gram = dx.T @ dx
    assert fit.n == len(rows)
    assert fit.mean_in == pytest.approx(tuple(x.mean(axis=0)), abs=1e-9)
    assert fit.co_in == pytest.approx((gram[0, 0], gram[0, 1], gram[1, 1]), rel=1e-6, abs=1e-6)
    assert fit.co_out == pytest.approx(tuple(dx.T @ dy), rel=1e-6, abs=1e-6)
    assert fit.m2_out == pytest.approx(float(dy @ dy), rel=1e-6, abs=1e-6)
    assert OwnFit.from_list(fit.to_list()) == fit


def test_own_fit_finds_a_line_and_shrinks_it_while_evidence_is_thin() -> None:
    def fitted(n: int) -> OwnFit:
        fit = OwnFit()
        for i in range(n):
            x = float(i % 7)
            fit = fit.updated((x,), 3.0 - 2.0 * x)
        return fit

    many, few = fitted(200), fitted(4)
    assert many.slopes(0.0)[0] == pytest.approx(-2.0)
    assert many.slopes(3.0)[0] == pytest.approx(-2.0 * 200 / 203)
    assert abs(few.slopes(3.0)[0]) < abs(few.slopes(0.0)[0])
    assert many.residual(many.slopes(0.0)) == pytest.approx(0.0, abs=1e-9)
    # An input that never varied gets no slope.
    flat = OwnFit()
    for out in (1.0, 2.0, 3.0):
        flat = flat.updated((5.0,), out)
    assert flat.slopes(3.0) == (0.0,)


def test_every_match_feeds_the_outcomes() -> None:
    learner = Learner(LearnerConfig(record_outcomes=True))
    grow, same = Scene({"Red": Blob(100, 32, 10)}), Scene({"Red": Blob(150, 32, 10)})
    learner.observe(grow, "forward", same)
    rule = next(r for r in learner.rules if r.p0.feature == Feature("Red", "size"))
    learner.observe(grow, "forward", grow)  # Red did not grow: the rule fails
    assert rule.failures == 1
    assert rule.effects[Feature("Red", "size")].n == 1  # successes only, its creation included
    size = rule.outcomes[Feature("Red", "size")]
    assert size.moved.n == 2  # every match: its creation and the failure
    assert size.moved.mean_out == pytest.approx(math.log(151 / 101) / 2)


def test_an_action_and_its_inverse_cancel_in_prediction() -> None:
    learner = strip_walk(400)
    model = OutcomeModel(learner)
    for x in (16.0, 24.0, 32.0, 40.0, 48.0):
        there = model.predict(red(x), "left")
        assert there is not None
        assert there["Red"].x == pytest.approx(x + 8.0, abs=1.5)  # type: ignore[union-attr]
        back = model.predict(there, "right")
        assert back is not None
        assert back["Red"].x == pytest.approx(x, abs=1.5)  # type: ignore[union-attr]


def test_what_is_seen_stays_seen_where_rules_know_little() -> None:
    learner = Learner(LearnerConfig(record_outcomes=True))
    here = Scene({"Red": Blob(300, 32, 20), "Green": Blob(200, 50, 20)})
    gone = Scene({"Red": Blob(300, 32, 20)})
    learner.observe(here, "left", gone)  # once: Green left the view
    predicted = OutcomeModel(learner).predict(here, "left")
    assert predicted is not None and "Green" in predicted
    for _ in range(20):
        learner.observe(here, "left", gone)
    predicted = OutcomeModel(learner).predict(here, "left")
    assert predicted is not None and "Green" not in predicted


def test_predictions_follow_learning_across_compiled_models() -> None:
    # The compiled rows are kept from one plan to the next; a rule used since must not be
    # predicted from its old statistics: a fresh copy of the model (no cache) agrees.
    learner = strip_walk(60)
    before = OutcomeModel(learner).predict(red(32.0), "left")
    rng = np.random.default_rng(5)
    x = 32.0
    for _ in range(60):
        nxt = min(56.0, x + 12.0) if rng.random() < 0.5 else x  # left now moves further
        learner.observe(red(x), "left", red(nxt))
        x = nxt
    after = OutcomeModel(learner).predict(red(32.0), "left")
    fresh = OutcomeModel(copy.deepcopy(learner)).predict(red(32.0), "left")
    assert after == fresh
    assert after != before


def test_the_outcomes_survive_saving() -> None:
    learner = strip_walk(80)
    loaded = Learner.from_json(learner.to_json())
    for rule, again in zip(learner.rules, loaded.rules, strict=True):
        assert rule.effects == again.effects and rule.outcomes == again.outcomes
    scene = red(30.0)
    assert OutcomeModel(loaded).predict(scene, "left") == OutcomeModel(learner).predict(
        scene, "left"
    )


def test_a_model_saved_without_outcomes_still_predicts() -> None:
    learner = strip_walk(80)
    obj = learner.to_json()
    for rule in obj["rules"]:
        del rule["outcomes"]
    old = Learner.from_json(obj)
    assert all(not r.outcomes for r in old.rules)
    # The planner's default predictor reads the means over successes, as it always did.
    predicted = CompiledModel(old).predict(red(30.0), "left")
    assert predicted is not None and predicted["Red"].x > 30.0  # type: ignore[union-attr]
    assert predicted == CompiledModel(learner).predict(red(30.0), "left")
