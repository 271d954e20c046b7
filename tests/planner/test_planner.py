"""The planner on tiny hand-built models with known answers."""

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

import pytest

from sbl.errors import ConfigError
from sbl.percepts import Blob, Feature, Scene, Sensor
from sbl.planner import FeatureScales, PlannerConfig, plan, predict_scene, scene_distance


@dataclass(frozen=True)
class Stats:
    n: int
    mean_delta: float
    mean_after: float

    def expected_delta(self, before: float) -> float:
        return self.mean_delta


@dataclass
class FakeRule:
    action: str
    effects: Mapping[Feature, Stats]
    successes: int = 5
    failures: int = 0
    needs: str = "Red"
    absent: bool = False


@dataclass
class FakeModel:
    rules: list[FakeRule] = field(default_factory=list)

    def matching(self, scene: Scene, action: str) -> Sequence[FakeRule]:
        return [r for r in self.rules if r.action == action and ((r.needs in scene) != r.absent)]


def shift_x(action: str, dx: float) -> FakeRule:
    return FakeRule(action, {Feature("Red", "x"): Stats(4, dx, 0.0)})


def scales() -> FeatureScales:
    s = FeatureScales()
    s.observe(Scene({"Red": Blob(100, 64, 48)}))
    return s


def red_at(x: float) -> Scene:
    return Scene({"Red": Blob(100, x, 20)})


def test_prediction_applies_mean_change() -> None:
    model = FakeModel([shift_x("left", 10.0)])
    assert predict_scene(model, red_at(20), "left") == red_at(30)
    assert predict_scene(model, red_at(20), "right") is None


def test_prediction_pools_rules_by_reliability() -> None:
    good = shift_x("left", 10.0)
    bad = FakeRule("left", {Feature("Red", "x"): Stats(4, -10.0, 0.0)}, successes=0, failures=8)
    predicted = predict_scene(FakeModel([good, bad]), red_at(20), "left")
    assert predicted is not None
    x = predicted["Red"].x  # type: ignore[union-attr]
    assert 25 < x < 30  # pulled towards the reliable rule


def test_vanish_and_appear() -> None:
    vanish = FakeRule("right", {Feature("Red", "exists"): Stats(3, -1.0, 0.0)})
    appear = FakeRule(
        "left",
        {
            Feature("Green", "exists"): Stats(3, 1.0, 1.0),
            Feature("Green", "size"): Stats(3, 0.0, 400.0),
            Feature("Green", "x"): Stats(3, 0.0, 5.0),
            Feature("Green", "y"): Stats(3, 0.0, 20.0),
        },
        needs="Green",
        absent=True,
    )
    model = FakeModel([vanish, appear])
    assert predict_scene(model, red_at(20), "right") == Scene()
    after = predict_scene(model, red_at(20), "left")
    assert after is not None
    assert after["Green"] == Blob(400, 5, 20)
    assert after["Red"] == red_at(20)["Red"]


def test_plan_reaches_goal_in_known_number_of_steps() -> None:
    model = FakeModel([shift_x("left", 10.0), shift_x("right", -10.0)])
    config = PlannerConfig(expansions=50)
    result = plan(model, red_at(10), [red_at(40)], ["left", "right"], scales(), config)
    assert result is not None
    assert result.actions == ("left", "left", "left")
    assert result.predicted[-1] == red_at(40)
    back = plan(model, red_at(40), [red_at(10)], ["left", "right"], scales(), config)
    assert back is not None and back.actions == ("right", "right", "right")


def test_no_plan_at_the_goal_or_without_rules() -> None:
    model = FakeModel([shift_x("left", 10.0), shift_x("right", -10.0)])
    assert plan(model, red_at(40), [red_at(40)], ["left", "right"], scales()) is None
    assert plan(FakeModel(), red_at(10), [red_at(40)], ["left", "right"], scales()) is None


def test_nearest_of_several_goals() -> None:
    model = FakeModel([shift_x("left", 10.0), shift_x("right", -10.0)])
    result = plan(model, red_at(30), [red_at(60), red_at(20)], ["left", "right"], scales())
    assert result is not None and result.actions == ("right",)


def test_distance_counts_missing_and_extra_percepts() -> None:
    s = scales()
    goal = Scene({"Red": Blob(100, 10, 10), "range": Sensor(0.5)})
    assert scene_distance(goal, goal, s) == 0.0
    assert scene_distance(Scene({"range": Sensor(0.5)}), goal, s) == 1.0
    extra = goal.with_percept("Blue", Blob(5, 1, 1))
    assert scene_distance(extra, goal, s) == 0.5
    assert scene_distance(extra, goal, s, percepts={"Red"}) == 0.0


def test_a_plan_must_gain_more_than_its_step_cost_where_the_config_says_so() -> None:
    model = FakeModel([shift_x("left", 10.0), shift_x("right", -10.0)])
    s = scales()
    per_step = scene_distance(red_at(10), red_at(40), s) - scene_distance(red_at(20), red_at(40), s)
    assert per_step > 0
    # Each action brings the goal per_step closer; at twice that cost no plan pays for itself.
    dear = per_step * 2
    loose = PlannerConfig(expansions=50, step_cost=dear, min_gain=0.0)
    strict = PlannerConfig(expansions=50, step_cost=dear, min_gain=0.0, gain_counts_steps=True)
    found = plan(model, red_at(10), [red_at(40)], ["left", "right"], s, loose)
    assert found is not None and found.actions[0] == "left"
    assert plan(model, red_at(10), [red_at(40)], ["left", "right"], s, strict) is None
    # At half the gain every step pays, and the strict rule plans the whole way.
    cheap = PlannerConfig(
        expansions=50, step_cost=per_step / 2, min_gain=0.0, gain_counts_steps=True
    )
    result = plan(model, red_at(10), [red_at(40)], ["left", "right"], s, cheap)
    assert result is not None and result.actions == ("left", "left", "left")


def test_the_planner_settings_are_checked() -> None:
    with pytest.raises(ConfigError, match="gain_counts_steps"):
        PlannerConfig(gain_counts_steps="yes")  # type: ignore[arg-type]
