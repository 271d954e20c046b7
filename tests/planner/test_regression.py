"""The paper's goal regression (§IV.C) on a learned corridor: direction, regression depth,
avoided actions, overshoot, and nothing where no rule helps."""

from __future__ import annotations

from sbl.learner import Learner
from sbl.percepts import Blob, Scene, Sensor
from sbl.planner import FeatureScales
from sbl.planner.regression import regression_action, wanted_changes


def cell(k: int) -> Scene:
    return Scene({"Red": Blob(100.0 * 3**k, 10.0 + 12.0 * k, 24.0), "range": Sensor(2.0 - 0.4 * k)})


def corridor() -> tuple[Learner, FeatureScales]:
    learner, scales = Learner(), FeatureScales()
    for k in range(3):
        for before, action, after in [(k, "forward", k + 1), (k + 1, "backward", k)] * 3:
            learner.observe(cell(before), action, cell(after))
            scales.observe(cell(after))
    return learner, scales


def test_it_heads_the_way_the_rules_say() -> None:
    learner, scales = corridor()
    assert regression_action(learner, cell(0), [cell(2)], scales) == "forward"
    assert regression_action(learner, cell(3), [cell(1)], scales) == "backward"


def test_nothing_without_goals_or_rules() -> None:
    learner, scales = corridor()
    assert regression_action(learner, cell(0), [], scales) is None
    assert regression_action(Learner(), cell(0), [cell(2)], scales) is None


def test_avoided_actions_are_not_chosen() -> None:
    learner, scales = corridor()
    assert regression_action(learner, cell(0), [cell(2)], scales, avoid={"forward"}) != "forward"


def test_a_goal_percept_out_of_view_is_brought_into_view_first() -> None:
    # Red comes into view when turning right; from a scene without Red, wanting Red big and
    # near, the first wanted change is Red's presence, and its rule's action is chosen.
    learner, scales = Learner(), FeatureScales()
    away = Scene({"Blue": Blob(400.0, 30.0, 24.0), "range": Sensor(1.0)})
    for _ in range(3):
        learner.observe(away, "right", cell(1))
        learner.observe(cell(1), "left", away)
        learner.observe(cell(1), "forward", cell(2))
        learner.observe(cell(2), "backward", cell(1))
    for scene in (away, cell(1), cell(2)):
        scales.observe(scene)
    goal = Scene({"Red": Blob(900.0, 34.0, 24.0), "range": Sensor(1.2)})
    assert regression_action(learner, away, [goal], scales) == "right"
    wants = wanted_changes(away, goal, scales, None)
    assert any(w.percept == "Red" and w.way == "present" for w in wants)
