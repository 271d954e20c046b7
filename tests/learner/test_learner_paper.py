"""Known answers: the paper's worked examples come out exactly as printed."""

from __future__ import annotations

from learner_paper_logs import FIG3, FIG4

from sbl.learner import Learner, replay
from sbl.percepts import Feature


def texts(learner: Learner, action: str) -> list[str]:
    return [str(rule) for rule in learner.rules if rule.action == action]


def test_fig3_first_forward_creates_f1_to_f4() -> None:
    learner = Learner()
    first = replay(learner, FIG3[:2])[0]
    assert texts(learner, "forward") == [
        "(Red,%,0) → FORWARD → (Red,↑)",
        "(Red,%,0) → FORWARD → (Red,y↑)",
        "(White,%,0) → FORWARD → (White,↓)",
        "(White,%,0) → FORWARD → (White,y↓)",
    ]
    assert first.created == (1, 2, 3, 4)
    assert first.predicted == ()
    rule = learner.rule(1)
    assert rule.base_condition_scene == FIG3[0].scene
    assert rule.base_consequence_scene == FIG3[1].scene


def test_fig3_second_forward_makes_f1_1a_and_f1_2b() -> None:
    learner = Learner()
    reports = replay(learner, FIG3)
    second = reports[2]
    assert second.failed == (1,)
    assert second.succeeded == (2,)
    (surprise,) = second.surprises
    assert surprise.rule == 1
    assert [cause.text() for cause in surprise.causes] == ["(White,%,0)"]
    (pair,) = second.pairs
    a, b = learner.rule(pair[0]), learner.rule(pair[1])
    assert str(a) == "(Red,%,0) ∧ (White,%,0) → FORWARD → (Red,↑) ∨ (White,%)"
    assert str(b) == "(Red,%,0) ∧ ¬(White,%,0) → FORWARD → ¬(Red,↑) ∧ (White,~)"
    assert a.sibling == b.id and b.sibling == a.id
    assert texts(learner, "forward") == [
        "(Red,%,0) → FORWARD → (Red,y↑)",
        "(White,%,0) → FORWARD → (White,↓)",
        "(White,%,0) → FORWARD → (White,y↓)",
        "(Red,%,0) ∧ (White,%,0) → FORWARD → (Red,↑) ∨ (White,%)",
        "(Red,%,0) ∧ ¬(White,%,0) → FORWARD → ¬(Red,↑) ∧ (White,~)",
    ]
    assert learner.rejected_count == 0
    # A reflects the old success, B the surprised situation.
    assert a.base_condition_scene == FIG3[0].scene
    assert b.base_condition_scene == FIG3[2].scene and b.base_consequence_scene == FIG3[3].scene


def test_fig3_ascii_form() -> None:
    learner = Learner()
    replay(learner, FIG3)
    assert [rule.text(ascii=True) for rule in learner.rules if rule.kind != "single"] == [
        "(Red,%,0) ^ (White,%,0) -> FORWARD -> (Red,up) v (White,%)",
        "(Red,%,0) ^ !(White,%,0) -> FORWARD -> !(Red,up) ^ (White,~)",
    ]


def test_fig4_pair_made_on_a_right_turn_then_rejected() -> None:
    learner = Learner()
    first, second, third = replay(learner, FIG4)
    assert texts(learner, "right") == ["(Red,%,0) → RIGHT → (Red,↑)"]
    assert first.created == (1, 2)
    assert second.failed == (2,)
    (pair,) = second.pairs
    assert pair == (3, 4)
    assert [s.rule_text for s in second.surprises] == ["(White,%,0) → RIGHT → (White,y↓)"]
    assert third.predicted == (1, 4) and third.failed == (4,)
    assert third.rejected == (4, 3)
    assert learner.rejected_count == 2
    assert third.irrelevant == ((Feature("White", "y"), "right"),)


def test_fig4_pair_text_before_rejection() -> None:
    learner = Learner()
    replay(learner, FIG4[:3])
    assert [str(rule) for rule in learner.rules if rule.kind != "single"] == [
        "(White,%,0) ∧ (Red,↓,850) → RIGHT → (White,y↓) ∨ ¬(Red,↑)",
        "(White,%,0) ∧ ¬(Red,↓,850) → RIGHT → ¬(White,y↓) ∧ (Red,↑)",
    ]
