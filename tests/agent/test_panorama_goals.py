"""Both goals by panorama homing: robust roles, sensor steps, the shown goal's dwell and homing."""

from __future__ import annotations

import csv
import json
import math
import pickle
from pathlib import Path

import pytest

from sbl.agent import SblAgent, build_agent
from sbl.agent.homing import compass_distance
from sbl.agent.motion import ActionEffect, ActionRoles
from sbl.arena import ArenaConfig, ArenaEnv
from sbl.percepts import Blob, Scene, Sensor
from sbl.planner import FeatureScales
from sbl.runner import TrialResult, TrialSpec, run_trial
from sbl.session import _start_schedule, run_session


def test_a_turn_facing_a_wall_now_and_then_is_still_a_turn() -> None:
    roles = ActionRoles()
    # Three of nine uses of "spin" faced a wall filling the view: no shift at all. The median
    # of the nine is then small; the shrunk mean of every use is not.
    spin = [0.0, 0.0, 0.0, 0.2, 0.21, 0.0, 0.0, 0.19, 0.0]
    roles.effects["spin"] = ActionEffect(shifts=spin, growths=[0.0] * 9, samples=9)
    roles.effects["go"] = ActionEffect(
        shifts=[0.01, -0.01] * 4 + [0.0], growths=[0.3] * 9, samples=9
    )
    assert roles.effects["spin"].shift == 0.0  # the old median rule would miss it
    assert roles.turns() == {"spin": 1}
    assert roles.translations() == ["go"]


def test_a_sensors_step_is_learned_from_clear_readings_only() -> None:
    roles, scales = ActionRoles(), FeatureScales()
    for value in (0.1, 1.0):  # what the sensor has shown: its ends
        scales.observe(Scene({"range": Sensor(value)}))

    def move(before: float, after: float) -> None:
        roles.observe(
            Scene({"range": Sensor(before)}), "go", Scene({"range": Sensor(after)}), scales, True
        )

    move(0.8, 0.6)
    move(0.6, 0.4)
    move(1.0, 1.0)  # clipped at the sensor's reach: says nothing of the step
    move(0.5, 0.3)
    assert roles.sensor_step("go", "range") == pytest.approx(-0.2)
    assert roles.sensor_step("back", "range", inverse="go") == pytest.approx(0.2)
    assert roles.sensor_step("back", "range") is None
    restored = ActionRoles.from_json(json.loads(json.dumps(roles.to_json())), where="roles")
    assert restored.sensor_changes == roles.sensor_changes


def test_the_compass_reads_where_blobs_are_not_how_big() -> None:
    view = Scene({"Red": Blob(900.0, 20.0, 24.0), "White": Blob(400.0, 32.0, 40.0)})
    nearer = Scene({"Red": Blob(1800.0, 20.0, 24.0), "White": Blob(200.0, 32.0, 40.0)})
    turned = Scene({"Red": Blob(900.0, 44.0, 24.0), "White": Blob(400.0, 32.0, 40.0)})
    assert compass_distance(nearer, view, 64.0) == 0.0
    assert compass_distance(turned, view, 64.0) == pytest.approx(24.0 / 64.0)
    assert compass_distance(Scene({"Red": Blob(1.0, 1.0, 1.0)}), view, 64.0) == pytest.approx(
        1.0 + 19.0 / 64.0
    )


def test_spl_is_success_weighted_by_path_length() -> None:
    def trial(reached: bool, actions: int, oracle: int | None) -> TrialResult:
        return TrialResult(reached, actions, oracle, None, (), ())

    assert trial(True, 12, 6).spl == 0.5
    assert trial(True, 5, 6).spl == 1.0  # slip can make a path shorter than the oracle's
    assert trial(False, 300, 6).spl == 0.0
    assert trial(True, 0, 0).spl is None and trial(True, 4, None).spl is None


def test_no_trial_starts_on_the_goal() -> None:
    config = ArenaConfig()
    assert config.platform is not None
    for seed in range(1, 41):
        for goal in ("visible", "hidden"):
            for entry in _start_schedule(config, 3, seed, goal)[1:]:
                assert entry is not None
                x, y, _ = entry["start"]
                away = math.hypot(x - config.platform.x, y - config.platform.y)
                assert away >= 2 * config.platform_radius


def test_the_demo_reaches_its_shown_goal_every_trial_and_dwells_to_take_a_panorama() -> None:
    result = run_session(seed=0, goal="visible", trials=3, max_actions=300)
    assert [t.reached for t in result.trials] == [True, True, True]
    assert all(t.dwelt == 15 for t in result.trials)
    # Later trials home on the panorama: a few times the shortest path, not the cap.
    later = [t.actions / t.oracle_actions for t in result.trials[1:] if t.oracle_actions]
    assert max(later) < 10


def test_an_agent_whose_shown_goal_source_does_not_dwell_is_unaffected() -> None:
    result = run_session(
        seed=0, goal="visible", trials=2, max_actions=60, agent_overrides={"goal.visible": "shown"}
    )
    assert all(t.dwelt == 0 for t in result.trials)


def test_the_shown_goals_homing_resumes_exactly_mid_homing() -> None:
    env = ArenaEnv()
    agent = build_agent(env.action_names, seed=0, preset="arena")
    first = run_trial(env, agent, TrialSpec(max_actions=300, seed=0, visible=True, dwell=15))
    assert first.reached and first.dwelt == 15
    spec = TrialSpec(max_actions=5, visible=True, options={"start": (0.4, 1.6, 4.4)}, dwell=15)
    assert not run_trial(env, agent, spec).reached  # stopped in the middle of homing
    state = agent.to_json()
    visible = state["parts"]["visible_goal"]["state"]
    assert visible["panoramas"] and visible["home"] is not None
    copy = SblAgent.from_json(json.loads(json.dumps(state)))
    twin: ArenaEnv = pickle.loads(pickle.dumps(env))
    for start in [(1.7, 0.3, 2.0), (0.3, 0.4, 0.2)]:
        spec = TrialSpec(max_actions=120, visible=True, options={"start": start}, dwell=15)
        a, b = run_trial(env, agent, spec), run_trial(twin, copy, spec)
        assert (a.reached, a.actions, a.poses) == (b.reached, b.actions, b.poses)
    assert copy.to_json() == agent.to_json()


def test_the_trace_says_which_steps_were_homing(tmp_path: Path) -> None:
    from sbl.cli import main

    out = tmp_path / "run"
    with pytest.raises(SystemExit) as info:
        main(["run", "--goal", "hidden", "--trials", "2", "--out", str(out)])
        raise SystemExit(0)
    assert info.value.code in (0, None)
    with (out / "trace.csv").open(newline="") as handle:
        rows = list(csv.DictReader(handle))
    assert list(rows[0]) == ["trial", "x", "y", "heading", "decision"]
    by_trial = {t: [r["decision"] for r in rows if r["trial"] == t] for t in ("1", "2")}
    assert by_trial["1"][0] == "" and "homing" not in by_trial["1"]  # trial 1 sweeps
    assert set(by_trial["2"][1:]) == {"homing"}  # trial 2 homes on the panorama
