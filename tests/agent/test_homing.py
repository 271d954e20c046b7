"""The hidden goal by panorama and sweep: roles learned, not named; state resumed exactly."""

from __future__ import annotations

import json
import pickle
import statistics
from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from sbl.agent import SblAgent, build_agent
from sbl.agent.motion import ActionRoles, full_turn
from sbl.arena import ArenaConfig, ArenaEnv
from sbl.planner import FeatureScales, scene_distance
from sbl.runner import TrialSpec, run_trial

STARTS = [(0.4, 1.6, 4.4), (1.7, 0.3, 2.0), (0.3, 0.4, 0.2)]


def _roles_after_a_walk(env: gym.Env[Any, Any], names: tuple[str, ...]) -> ActionRoles:
    roles, scales = ActionRoles(), FeatureScales()
    _, info = env.reset(seed=0)
    scene = info["scene"]
    scales.observe(scene)
    rng = np.random.default_rng(0)
    script = [names[int(i)] for i in rng.integers(len(names), size=40)] + [names[0]] * 16
    for action in script:
        _, _, _, _, info = env.step(names.index(action))
        after = info["scene"]
        scales.observe(after)
        roles.observe(scene, action, after, scales, scene_distance(after, scene, scales) >= 0.05)
        scene = after
    return roles


class Renamed(gym.Wrapper[Any, Any, Any, Any]):
    """The arena with its actions under other names and in another order."""

    NAMES: ClassVar[dict[str, str]] = {
        "forward": "go",
        "backward": "retreat",
        "left": "spin-a",
        "right": "spin-b",
    }

    def __init__(self, env: ArenaEnv) -> None:
        super().__init__(env)
        self._order = [3, 1, 0, 2]  # right, backward, forward, left
        self.action_names = tuple(self.NAMES[env.action_names[i]] for i in self._order)

    def step(self, action: Any) -> Any:
        return self.env.step(self._order[int(action)])

    def scene_at(self, *args: Any, **kwargs: Any) -> Any:
        return self.env.get_wrapper_attr("scene_at")(*args, **kwargs)


def test_turns_steps_and_the_full_turn_are_learned_not_named() -> None:
    env = ArenaEnv()
    # The walk's scripted run of 16 is of names[0]: make that a turn ("left").
    names = ("left", "forward", "backward", "right")
    wrapped: Any = _Reordered(env, names)
    roles = _roles_after_a_walk(wrapped, names)
    assert roles.turns() == {"left": 1, "right": -1}
    assert sorted(roles.translations()) == ["backward", "forward"]
    assert roles.period("left") == 12
    turned = _Reordered(ArenaEnv(ArenaConfig.from_mapping({"robot": {"turn_deg": 45.0}})), names)
    assert _roles_after_a_walk(turned, names).period("left") == 8


class _Reordered(gym.Wrapper[Any, Any, Any, Any]):
    def __init__(self, env: ArenaEnv, names: tuple[str, ...]) -> None:
        super().__init__(env)
        self._index = [env.action_names.index(n) for n in names]

    def step(self, action: Any) -> Any:
        return self.env.step(self._index[int(action)])


def test_a_full_turn_is_not_fooled_by_a_single_return() -> None:
    scales = FeatureScales()
    env = ArenaEnv()
    _, info = env.reset(seed=0)
    views = [info["scene"]]
    for _ in range(14):
        _, _, _, _, info = env.step(env.action_names.index("left"))
        views.append(info["scene"])
    for view in views:
        scales.observe(view)
    assert full_turn(views, scales) == 12
    assert full_turn(views[:6], scales) is None  # too short a run to tell


def _hidden_trials(env: Any, agent: SblAgent, trials: int = 3) -> list[tuple[bool, int]]:
    out = []
    for i in range(trials):
        options = {"start": STARTS[i % len(STARTS)], "platform": (1.5, 1.5)}
        spec = TrialSpec(max_actions=300, options=options, seed=0 if i == 0 else None, dwell=12)
        result = run_trial(env, agent, spec)
        out.append((result.reached, result.actions))
    return out


def test_renamed_and_reordered_actions_make_no_difference_to_what_is_reached() -> None:
    # Renamed and reordered, the actions are tried in another order, so the sweep's first search
    # runs another course (whether it finds the platform in 300 actions is measured over 40
    # seeds by benchmarks/agent_quality.py); later trials home alike.
    plain, renamed = [], []
    for seed in (0, 1, 2):
        plain_env, renamed_env = ArenaEnv(), Renamed(ArenaEnv())
        plain.append(
            _hidden_trials(
                plain_env, build_agent(plain_env.action_names, seed=seed, preset="arena")
            )
        )
        renamed.append(
            _hidden_trials(
                renamed_env, build_agent(renamed_env.action_names, seed=seed, preset="arena")
            )
        )
    assert all(any(run[0][0] for run in runs) for runs in (plain, renamed))
    later_reached = [
        sum(reached for run in runs for reached, _ in run[1:]) for runs in (plain, renamed)
    ]
    assert min(later_reached) >= 5  # of 6
    # Later trials home in about as many actions, whatever the actions are called.
    later = [statistics.median(n for run in runs for _, n in run[1:]) for runs in (plain, renamed)]
    assert max(later) <= 3 * min(later) + 30


def test_turns_swapped_mid_run_are_relearned_and_the_robot_still_homes() -> None:
    env = ArenaEnv(faults="swap-left-right@150")
    agent = build_agent(env.action_names, seed=0, preset="arena")
    outcomes = _hidden_trials(env, agent, trials=6)
    assert agent.counters.actions > 210  # the swap came mid-run, trials before the last two
    assert all(reached for reached, _ in outcomes[-2:])
    assert agent.roles.turns() == {"left": -1, "right": 1}  # swapped, and learned so


def test_panoramas_history_and_turn_counts_resume_exactly_mid_homing() -> None:
    env = ArenaEnv()
    agent = build_agent(env.action_names, seed=0, preset="arena")
    first = run_trial(env, agent, TrialSpec(max_actions=300, seed=0, dwell=12))
    assert first.reached
    spec = TrialSpec(max_actions=6, options={"start": STARTS[0]}, dwell=12)
    assert not run_trial(env, agent, spec).reached  # stopped in the middle of homing
    state = agent.to_json()
    hidden = state["parts"]["hidden_goal"]["state"]
    assert hidden["panoramas"] and hidden["home"] is not None
    assert state["roles"]["periods"]
    copy = SblAgent.from_json(json.loads(json.dumps(state)))
    assert copy.to_json() == state
    twin: ArenaEnv = pickle.loads(pickle.dumps(env))
    for start in STARTS[1:]:
        spec = TrialSpec(max_actions=120, options={"start": start}, dwell=12)
        a, b = run_trial(env, agent, spec), run_trial(twin, copy, spec)
        assert (a.reached, a.actions, a.poses) == (b.reached, b.actions, b.poses)
    assert copy.to_json() == agent.to_json()


def test_a_moved_platform_is_noticed_and_found_again() -> None:
    env = ArenaEnv()
    agent = build_agent(env.action_names, seed=0, preset="arena")
    assert _hidden_trials(env, agent, trials=2)[-1][0]
    moved = {"start": STARTS[2], "platform": (0.5, 1.5)}
    result = run_trial(env, agent, TrialSpec(max_actions=600, options=moved, dwell=12))
    # Found again: after homing on the old place failed (a move noticed), or on the way.
    assert result.reached
    assert result.actions <= 400
