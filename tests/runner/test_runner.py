"""The trial runner on a tiny corridor world with known answers, and on the arena when present."""

from __future__ import annotations

import json
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import pytest

from sbl.arena import ArenaConfig, ArenaEnv
from sbl.arena.oracle import arena_oracle
from sbl.baselines import make_agent
from sbl.cli import main
from sbl.errors import ConfigError
from sbl.percepts import Blob, Scene, Sensor
from sbl.runlog import read_log, write_log
from sbl.runner import StepRecord, run_trial, run_trials


class Corridor:
    """Cells 0..n-1; ``forward`` +1, ``backward`` -1; the platform is a cell; reward 1 there."""

    action_names: Sequence[str] = ("forward", "backward")

    def __init__(self, n: int = 6, platform: int = 4) -> None:
        self.n, self.goal_cell, self.cell, self.step_count = n, platform, 0, 0
        self.resets: list[int | None] = []

    def _scene(self, cell: int) -> Scene:
        return Scene({"Red": Blob(10.0 * (cell + 1), 32.0, 20.0), "range": Sensor(self.n - cell)})

    def _info(self) -> dict[str, Any]:
        return {
            "scene": self._scene(self.cell),
            "pose": (float(self.cell), 0.0, 0.0),
            "on_platform": self.cell == self.goal_cell,
            "step": self.step_count,
        }

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        self.resets.append(seed)
        options = options or {}
        self.cell = int(options.get("start", (0, 0, 0))[0])
        self.goal_cell = int(options.get("platform", (self.goal_cell, 0))[0])
        return None, self._info()

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        self.cell = min(self.n - 1, max(0, self.cell + (1 if action == 0 else -1)))
        self.step_count += 1
        on = self.cell == self.goal_cell
        return None, float(on), on, False, self._info()

    @property
    def platform(self) -> tuple[float, float, float]:
        return (float(self.goal_cell), 0.0, 0.5)

    def scene_at(self, pose: Sequence[float], noise: bool = False, faults: bool = False) -> Scene:
        return self._scene(int(pose[0]))

    def goal_scene(self) -> Scene:
        return self._scene(self.goal_cell)


class Scripted:
    """Plays a fixed list of actions, recording what it is told."""

    name = "scripted"

    def __init__(self, actions: Sequence[str]) -> None:
        self.actions = list(actions)
        self.goals: list[Scene | None] = []
        self.observed: list[tuple[str, float]] = []
        self.ended: list[bool] = []

    def begin_trial(self, scene: Scene, info: Mapping[str, Any], goal: Scene | None) -> None:
        self.goals.append(goal)

    def act(self, scene: Scene, info: Mapping[str, Any]) -> str:
        return self.actions.pop(0)

    def observe(
        self, before: Scene, action: str, after: Scene, reward: float, info: Mapping[str, Any]
    ) -> None:
        self.observed.append((action, reward))

    def end_trial(self, reached: bool) -> None:
        self.ended.append(reached)


def test_trial_stops_when_the_world_says_the_platform_is_reached() -> None:
    env, agent = Corridor(), Scripted(["forward"] * 10)
    result = run_trial(env, agent, max_actions=20, oracle=lambda start, goal: int(goal[0]))
    assert result.reached and result.actions == 4 and result.oracle_actions == 4
    assert [p[0] for p in result.poses] == [0, 1, 2, 3, 4]
    assert agent.observed == [("forward", 0.0)] * 3 + [("forward", 1.0)]
    assert agent.ended == [True] and agent.goals == [None]
    lines = result.log_lines()
    assert len(lines) == 5 and lines[0]["action"] == "forward" and "goal" not in lines[0]
    assert lines[-1] == {"scene": env._scene(4).to_json(), "goal": True}


def test_action_cap_and_visible_goal() -> None:
    env, agent = Corridor(), Scripted(["backward"] * 10)
    result = run_trial(env, agent, max_actions=3, visible=True)
    assert not result.reached and result.actions == 3 and result.oracle_actions is None
    assert agent.goals == [env._scene(4)]
    assert agent.ended == [False]


def test_run_trials_seeds_only_the_first_reset_and_follows_the_schedule() -> None:
    env, agent = Corridor(), Scripted(["forward"] * 30)
    schedule: list[dict[str, Any] | None] = [
        {"start": (0, 0, 0)},
        {"start": (2, 0, 0)},
        {"start": (0, 0, 0), "platform": (5, 0)},
    ]
    results = run_trials(env, agent, trials=3, max_actions=10, seed=7, schedule=schedule)
    assert env.resets == [7, None, None]
    assert [r.actions for r in results] == [4, 2, 5]
    assert [r.platform for r in results] == [(4.0, 0.0), (4.0, 0.0), (5.0, 0.0)]


def test_on_step_sees_every_step_and_learner_counts_are_read() -> None:
    class Learner:
        def __init__(self) -> None:
            self.rules: list[int] = []
            self.rejected_count = 0
            self.surprise_count = 0

    learner = Learner()

    agent = Scripted(["forward"] * 4)
    agent.learner = learner  # type: ignore[attr-defined]
    seen: list[StepRecord] = []

    def grow(record: StepRecord) -> None:
        seen.append(record)

    def on_act(scene: Scene, info: Mapping[str, Any]) -> str:
        learner.rules.append(1)
        learner.surprise_count += 2
        return "forward"

    agent.act = on_act  # type: ignore[method-assign]
    result = run_trial(Corridor(), agent, max_actions=10, on_step=grow)
    assert result.rules == (1, 2, 3, 4) and result.surprises == (2, 4, 6, 8)
    assert [s.index for s in seen] == [1, 2, 3, 4] and seen[-1].rules == 4


def test_random_baseline_is_deterministic_for_a_seed() -> None:
    def actions(seed: int) -> list[int]:
        agent = make_agent("random", Corridor.action_names, seed=seed, env_config=None)
        return [r.actions for r in run_trials(Corridor(n=8), agent, trials=5, max_actions=50)]

    assert actions(3) == actions(3)
    assert actions(3) != actions(4)


def test_bad_arguments_are_config_errors() -> None:
    with pytest.raises(ConfigError):
        run_trial(Corridor(), Scripted([]), max_actions=-1)
    with pytest.raises(ConfigError):
        run_trials(Corridor(), Scripted([]), trials=2, max_actions=1, schedule=[None])
    with pytest.raises(ConfigError, match="unknown action"):
        run_trial(Corridor(), Scripted(["jump"]), max_actions=1)


def test_an_arena_trial_log_replays_through_sbl_learn(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    config = ArenaConfig()
    env = ArenaEnv(config)
    agent = make_agent("random", env.action_names, seed=0, env_config=config)
    result = run_trial(env, agent, max_actions=30, seed=0, oracle=arena_oracle(config))
    assert result.oracle_actions is not None and result.oracle_actions > 0
    assert len(result.log) == result.actions + 1 == len(result.poses)
    path = write_log(tmp_path / "run.jsonl", result.log)
    assert read_log(path) == list(result.log)
    main(["learn", str(path), "--json"])
    learned = json.loads(capsys.readouterr().out)
    assert learned["rules"]
