"""The hidden-goal memory (SPEC §10) on hand-built goal scenes with known answers."""

from __future__ import annotations

import json
from typing import Any

import pytest

from sbl.agent import GoalMemory, GoalScene
from sbl.errors import ModelError
from sbl.percepts import Blob, Scene, Sensor


def _moved(memory: GoalMemory) -> bool:
    # A call, so that mypy does not carry an earlier assert's narrowing of the property over.
    return memory.goal_moved


def view(k: int) -> Scene:
    return Scene({"Red": Blob(100.0 * (k + 1), 8.0 * k, 24.0), "range": Sensor(0.1 * k)})


def memory_with(places: dict[int, list[int]]) -> GoalMemory:
    """A memory with one fresh place per key, holding the views numbered in its list."""
    memory = GoalMemory()
    for place, views in places.items():
        assert memory.new_place() == place
        for k in views:
            memory.add(GoalScene(view(k), place, successes=1))
    return memory


def counts(memory: GoalMemory) -> list[tuple[int, int, int, bool]]:
    return [(v.place, v.successes, v.failures, v.failed_since_success) for v in memory.views]


def test_ratio_is_laplace_smoothed() -> None:
    assert GoalScene(view(0), 0).ratio == pytest.approx(0.5)
    assert GoalScene(view(0), 0, successes=3, failures=1).ratio == pytest.approx(4 / 6)
    assert GoalScene(view(0), 0, successes=0, failures=2).ratio == pytest.approx(1 / 4)


def test_new_places_are_numbered_in_order() -> None:
    memory = GoalMemory()
    assert [memory.new_place() for _ in range(3)] == [0, 1, 2]
    assert memory.places == 3


def test_credit_and_debit_touch_every_view_of_that_place_only() -> None:
    memory = memory_with({0: [0, 1], 1: [2]})
    memory.debit(0)
    assert counts(memory) == [(0, 1, 1, True), (0, 1, 1, True), (1, 1, 0, False)]
    memory.credit(1)
    assert counts(memory) == [(0, 1, 1, True), (0, 1, 1, True), (1, 2, 0, False)]
    memory.credit(0)
    assert counts(memory) == [(0, 2, 1, False), (0, 2, 1, False), (1, 2, 0, False)]
    assert memory.views_of(0) == [view(0), view(1)]
    assert memory.views_of(1) == [view(2)]
    assert memory.views_of(7) == []


def test_live_places_best_ratio_first_ties_most_recent_first() -> None:
    memory = memory_with({0: [0], 1: [1], 2: [2]})
    assert memory.live_places() == [2, 1, 0]  # all 2/3: the most recent first
    memory.credit(0)  # 3/4
    assert memory.live_places() == [0, 2, 1]
    memory.debit(2)  # failed since its success: not live
    assert memory.live_places() == [0, 1]
    memory.credit(2)  # 3/5 after its new success, below place 1's 2/3
    assert memory.live_places() == [0, 1, 2]


def test_a_place_is_ranked_by_its_best_view() -> None:
    memory = GoalMemory()
    first, second = memory.new_place(), memory.new_place()
    memory.add(GoalScene(view(0), first, successes=0, failures=3))
    memory.add(GoalScene(view(1), first, successes=5, failures=0))
    memory.add(GoalScene(view(2), second, successes=2, failures=0))
    assert memory.live_places() == [first, second]


def test_goal_moved_only_when_every_place_failed_since_its_last_success() -> None:
    memory = GoalMemory()
    assert not memory.goal_moved  # nothing listed: nothing has moved
    memory = memory_with({0: [0], 1: [1, 2]})
    assert not memory.goal_moved
    memory.debit(1)
    assert not memory.goal_moved
    assert memory.live_places() == [0]
    memory.debit(0)
    assert _moved(memory)
    assert memory.live_places() == []
    memory.credit(1)
    assert not memory.goal_moved
    assert memory.live_places() == [1]


def test_json_round_trip_is_exact() -> None:
    memory = memory_with({0: [0, 1], 1: [2]})
    memory.debit(0)
    memory.credit(1)
    memory.new_place()  # an opened place without views still counts
    text = json.dumps(memory.to_json())
    again = GoalMemory.from_json(json.loads(text))
    assert again == memory
    assert again.places == 3
    assert again.live_places() == memory.live_places() == [1]
    assert json.dumps(again.to_json()) == text


def _good() -> dict[str, Any]:
    return memory_with({0: [0]}).to_json()


@pytest.mark.parametrize(
    ("mangle", "detail"),
    [
        (lambda raw: raw.pop("views"), "state.goals.views: missing"),
        (lambda raw: raw.pop("places"), "state.goals.places: missing"),
        (lambda raw: raw["views"][0].pop("failures"), "state.goals.views[0].failures: missing"),
        (lambda raw: raw["views"][0].update(place="north"), "views[0].place: expected a whole"),
        (lambda raw: raw["views"][0].update(place=-1), "views[0].place: expected a whole"),
        (lambda raw: raw["views"][0].update(place=7), "views[0].place: no such place"),
        (lambda raw: raw["views"][0].update(scene={"Red": {"size": -1, "x": 0, "y": 0}}), ""),
        (lambda raw: raw.update(views=5), "state.goals.views: expected a list"),
        (lambda raw: raw.update(extra=5), "state.goals.extra: unknown key"),
        (lambda raw: raw.update(patience=0), "state.goals.patience: expected a whole number >= 1"),
    ],
)
def test_malformed_json_is_a_model_error_naming_where(mangle: Any, detail: str) -> None:
    raw = _good()
    mangle(raw)
    with pytest.raises(ModelError, match=r"^state\.goals") as caught:
        GoalMemory.from_json(raw, where="state.goals")
    assert detail in str(caught.value)


@pytest.mark.parametrize("raw", [None, [], "views", 3])
def test_json_that_is_not_an_object_is_a_model_error(raw: Any) -> None:
    with pytest.raises(ModelError, match=r"^goals: expected an object"):
        GoalMemory.from_json(raw)
