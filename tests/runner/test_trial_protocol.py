"""The runner's trial protocol: dwelling as an agent sub-protocol, privileged extras only for
agents that ask, no step after the episode ended, unknown actions refused everywhere."""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import pytest
from test_runner import Corridor, Scripted

from sbl.arena import ArenaConfig, ArenaEnv
from sbl.baselines import make_agent
from sbl.errors import ConfigError
from sbl.percepts import Scene
from sbl.runner import StepRecord, TrialSpec, run_trial


class DwellingCorridor(Corridor):
    """The corridor that lets the episode go on for ``dwell`` steps after the platform."""

    supports_dwell = True

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        options = dict(options or {})
        self.dwell = int(options.pop("dwell", 0))
        self.left: int | None = None
        self.ended = False
        return super().reset(seed=seed, options=options)

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        assert not self.ended, "stepped after the episode ended"
        obs, reward, terminated, truncated, info = super().step(action)
        if self.left is not None:
            self.left -= 1
            terminated = self.left <= 0 or not info["on_platform"]
        elif terminated and self.dwell:
            self.left, terminated = self.dwell, False
        self.ended = terminated or truncated
        return obs, reward, terminated, truncated, info


class Dweller(Scripted):
    """A scripted agent that dwells with its own list of actions."""

    def __init__(self, actions: Sequence[str], dwell: Sequence[str]) -> None:
        super().__init__(actions)
        self.dwell_actions = list(dwell)
        self.dwelt = 0

    def dwell(self, scene: Scene, info: Mapping[str, Any]) -> str:
        self.dwelt += 1
        return self.dwell_actions.pop(0)


def test_a_dwelling_agent_dwells_and_the_dwell_is_logged_not_counted() -> None:
    env, agent = DwellingCorridor(), Dweller(["forward"] * 10, ["forward", "backward"] * 5)
    seen: list[StepRecord] = []
    result = run_trial(env, agent, TrialSpec(max_actions=20, dwell=3), on_step=seen.append)
    assert result.reached and result.actions == 4
    # forward (off the platform at cell 5): the dwell ends the moment the robot steps off.
    assert result.dwelt == 1 and agent.dwelt == 1
    assert len(result.log) == result.actions + result.dwelt + 1
    assert len(result.poses) == result.actions + 1  # the dwell is not traced
    assert [s.dwelling for s in seen] == [False] * 4 + [True]


def test_the_dwell_stops_when_the_episode_ends_and_nothing_is_stepped_after() -> None:
    env, agent = DwellingCorridor(n=6, platform=5), Dweller(["forward"] * 10, ["forward"] * 10)
    result = run_trial(env, agent, TrialSpec(max_actions=20, dwell=4))
    # At the end wall forward keeps the robot on the platform: the dwell runs to its end.
    assert result.dwelt == 4 and env.ended
    env, agent = DwellingCorridor(n=6, platform=5), Dweller(["forward"] * 10, ["forward"] * 10)
    result = run_trial(env, agent, TrialSpec(max_actions=20, dwell=9))
    assert result.dwelt == 9  # the env and the runner agree on the dwell's length


def test_an_agent_without_dwell_ends_its_trial_at_the_signal() -> None:
    env, agent = DwellingCorridor(), Scripted(["forward"] * 10)
    result = run_trial(env, agent, TrialSpec(max_actions=20, dwell=5))
    assert result.reached and result.dwelt == 0 and len(agent.observed) == 4


def test_an_env_that_ends_at_the_goal_is_not_stepped_again() -> None:
    class Strict(Corridor):
        ended = False

        def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
            assert not self.ended, "stepped after terminated"
            out = super().step(action)
            self.ended = out[2]
            return out

    env, agent = Strict(), Dweller(["forward"] * 10, ["forward"] * 10)
    result = run_trial(env, agent, TrialSpec(max_actions=20, dwell=5))
    assert result.reached and result.dwelt == 0 and agent.dwelt == 0


def test_a_visible_goal_has_no_dwell_unless_the_agent_asks_for_one() -> None:
    env, agent = DwellingCorridor(), Dweller(["forward"] * 10, ["forward"] * 10)
    result = run_trial(env, agent, TrialSpec(max_actions=20, visible=True, dwell=5))
    assert result.reached and result.dwelt == 0 and agent.dwelt == 0

    class ShownDweller(Dweller):
        dwells_on_shown_goal = True

    env, asking = DwellingCorridor(n=6, platform=5), ShownDweller(["forward"] * 10, ["forward"] * 9)
    result = run_trial(env, asking, TrialSpec(max_actions=20, visible=True, dwell=5))
    assert result.reached and result.actions == 5 and result.dwelt == 5 and asking.dwelt == 5


def test_an_unknown_action_while_dwelling_is_a_config_error() -> None:
    env, agent = DwellingCorridor(), Dweller(["forward"] * 10, ["jump"])
    with pytest.raises(ConfigError, match="unknown action 'jump'"):
        run_trial(env, agent, TrialSpec(max_actions=20, dwell=5))


class Watcher(Scripted):
    """Records the info it is given."""

    def __init__(self, actions: Sequence[str], privileged: frozenset[str] | None = None) -> None:
        super().__init__(actions)
        self.infos: list[Mapping[str, Any]] = []
        if privileged is not None:
            self.privileged_info = privileged

    def act(self, scene: Scene, info: Mapping[str, Any]) -> str:
        self.infos.append(info)
        return super().act(scene, info)


def test_the_platform_goes_only_to_agents_that_ask_for_it() -> None:
    plain, privileged = Watcher(["forward"] * 3), Watcher(["forward"] * 3, frozenset({"platform"}))
    run_trial(Corridor(), plain, max_actions=3)
    run_trial(Corridor(), privileged, max_actions=3)
    assert all("platform" not in info for info in plain.infos)
    assert all(info["platform"] == (4.0, 0.0) for info in privileged.infos)


def test_the_oracle_still_reaches_the_platform_and_sbl_never_sees_it() -> None:
    config = ArenaConfig()
    env = ArenaEnv(config)
    oracle = make_agent("oracle", env.action_names, seed=0, env_config=config)
    assert run_trial(env, oracle, max_actions=60, seed=0).reached
    sbl = make_agent("sbl", env.action_names, seed=0, env_config=config)
    seen: list[Mapping[str, Any]] = []
    run_trial(env, sbl, max_actions=5, on_step=lambda record: seen.append(record.info))
    assert seen and all("platform" not in info for info in seen)


def test_a_spec_or_its_fields_not_both() -> None:
    with pytest.raises(ConfigError, match="not both"):
        run_trial(Corridor(), Scripted([]), TrialSpec(max_actions=1), max_actions=2)
    with pytest.raises(ConfigError, match="unexpected keyword argument 'cap'"):
        run_trial(Corridor(), Scripted([]), cap=3)
    with pytest.raises(ConfigError, match="dwell must be >= 0"):
        TrialSpec(max_actions=1, dwell=-1)


def test_the_arena_dwells_in_gymnasium_terms() -> None:
    env = ArenaEnv()
    assert env.platform is not None
    x, y, _ = env.platform
    # Started on the platform: every step ends on it until the dwell is over.
    env.reset(seed=0, options={"start": (x, y, 0.0), "dwell": 3})
    ended = [env.step(env.action_names.index("left"))[2] for _ in range(4)]
    assert ended == [False, False, False, True]
    env.reset(options={"start": (x, y, 0.0)})
    assert env.step(env.action_names.index("left"))[2]  # no dwell: terminated on the platform
    with pytest.raises(ConfigError, match="dwell: expected a whole number"):
        env.reset(options={"dwell": -2})
