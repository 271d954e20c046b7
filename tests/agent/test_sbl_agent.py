"""The SBL agent: the Agent contract, determinism, exact save/load and hidden-goal behaviour."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from sbl.agent import AgentConfig, GoalScene, SblAgent, with_overrides
from sbl.arena import ArenaConfig, ArenaEnv
from sbl.contracts import Agent
from sbl.errors import ModelError
from sbl.learner import Learner
from sbl.percepts import Blob, Scene, Sensor
from sbl.runner import TrialResult, run_trials
from sbl.session import goal_heading

ACTIONS = ("forward", "backward", "left", "right")
# Three starts away from the platform, so that every trial takes a while.
SCHEDULE: list[dict[str, Any] | None] = [
    {"start": (0.3, 0.3, 0.0)},
    {"start": (1.7, 0.4, math.pi)},
    {"start": (0.4, 1.7, 1.0)},
]


def visible_run(
    agent: SblAgent, *, env_seed: int, max_actions: int, trials: int = 3
) -> list[TrialResult]:
    config = ArenaConfig()
    return run_trials(
        ArenaEnv(config),
        agent,
        trials=trials,
        max_actions=max_actions,
        seed=env_seed,
        schedule=SCHEDULE,
        visible=True,
        goal_heading=goal_heading(config),
    )


def actions_of(results: list[TrialResult]) -> list[str | None]:
    return [entry.action for result in results for entry in result.log]


def test_implements_the_agent_protocol() -> None:
    agent = SblAgent(ACTIONS, seed=0)
    assert isinstance(agent, Agent)
    assert agent.name == "sbl"
    assert agent.actions == ACTIONS


def test_needs_actions() -> None:
    with pytest.raises(ValueError, match="at least one action"):
        SblAgent((), seed=0)


def test_same_seed_same_actions_in_the_arena() -> None:
    runs = []
    for _ in range(2):
        agent = SblAgent(ArenaEnv().action_names, seed=3)
        results = visible_run(agent, env_seed=5, max_actions=20)
        runs.append((agent, results))
    (first, one), (second, two) = runs
    assert sum(r.actions for r in one) >= 40
    assert first.counters.planned > 0  # the planner's choices are part of what must repeat
    assert actions_of(one) == actions_of(two)
    assert [r.poses for r in one] == [r.poses for r in two]
    assert first.learner.to_json() == second.learner.to_json()
    assert first.to_json() == second.to_json()


def test_another_seed_acts_otherwise() -> None:
    # The determinism test above can fail: the agent's seed does change what it does.
    a = SblAgent(ACTIONS, seed=3)
    b = SblAgent(ACTIONS, seed=4)
    one = visible_run(a, env_seed=5, max_actions=10, trials=1)
    two = visible_run(b, env_seed=5, max_actions=10, trials=1)
    assert actions_of(one) != actions_of(two)


@pytest.fixture(scope="module")
def learned() -> SblAgent:
    agent = SblAgent(ArenaEnv().action_names, seed=7)
    visible_run(agent, env_seed=2, max_actions=15)
    assert agent.learner.rules
    return agent


def _continue(agent: SblAgent) -> tuple[list[str | None], dict[str, Any], dict[str, Any]]:
    results = visible_run(agent, env_seed=11, max_actions=12)
    return actions_of(results), agent.learner.to_json(), agent.to_json()


def test_a_fresh_agent_with_the_same_seed_does_not_continue_the_same(learned: SblAgent) -> None:
    # What a saved state keeps matters: starting over from the seed acts otherwise. (That a
    # saved agent continues exactly as the original: tests/agent/test_parts.py.)
    fresh = SblAgent(learned.actions, seed=7)
    copy = SblAgent.from_json(json.loads(json.dumps(learned.to_json())))
    assert _continue(fresh)[0] != _continue(copy)[0]


def test_bad_state_files_are_model_errors_naming_the_file(tmp_path: Path) -> None:
    agent = SblAgent(ACTIONS, seed=0)
    missing = tmp_path / "missing.json"
    with pytest.raises(ModelError, match=rf"^{missing}: cannot read"):
        SblAgent.load(missing)
    broken = tmp_path / "broken.json"
    broken.write_text('{"format": "sbl-agent", ')
    with pytest.raises(ModelError, match=rf"^{broken}: not valid JSON \(.* at line 1 column"):
        SblAgent.load(broken)
    other = tmp_path / "other.json"
    other.write_text(json.dumps({"format": "sbl-model", "version": 1}))
    with pytest.raises(ModelError, match=rf"^{other}: not an sbl agent state"):
        SblAgent.load(other)
    raw = agent.to_json()
    for key, value, message in [
        ("version", 99, "unsupported version 99"),
        ("counters", {**raw["counters"], "bogus": 2}, "counters.bogus: unknown key"),
        ("counters", {**raw["counters"], "random": -1}, "counters.random: expected a whole"),
        ("idle", ["jump"], "idle[0]: 'jump' is not one of the agent's actions"),
        ("source", "elsewhere", "source: expected one of 'hidden', 'visible'"),
        ("extra", 1, "extra: unknown key"),
        ("config", {**raw["config"], "extra": 1}, "config: unknown setting 'extra'"),
        (
            "config",
            {**raw["config"], "explorer": {"kind": "random", "random": {"rate": None}}},
            "config: setting 'persistence' in explorer.random: missing",
        ),
        (
            "parts",
            {
                **raw["parts"],
                "hidden_goal": {**raw["parts"]["hidden_goal"], "state": {"memory": {"places": 0}}},
            },
            "parts.hidden_goal.state.memory.views: missing",
        ),
        ("learner", {"format": "nope"}, "learner"),
        (
            "parts",
            {**raw["parts"], "explorer": {**raw["parts"]["explorer"], "rng": {"x": "nope"}}},
            "parts.explorer.rng: not a generator's state",
        ),
    ]:
        path = tmp_path / f"bad-{key}.json"
        path.write_text(json.dumps({**raw, key: value}))
        with pytest.raises(ModelError, match=rf"^{path}") as caught:
            SblAgent.load(path)
        assert message in str(caught.value), key
    truncated = tmp_path / "truncated.json"
    truncated.write_text(json.dumps({k: v for k, v in raw.items() if k != "scales"}))
    with pytest.raises(ModelError, match=rf"^{truncated}: scales: missing"):
        SblAgent.load(truncated)


# -- hidden goals on a hand-driven corridor ------------------------------------------------


def cell(k: int) -> Scene:
    """Cell ``k`` of a corridor: the red wall grows and shifts, the range falls, step by step.

    Neighbouring cells are further apart than the goal tolerance, so only cell 4 counts as the
    goal scene of cell 4.
    """
    return Scene({"Red": Blob(100.0 * 3**k, 10.0 + 12.0 * k, 24.0), "range": Sensor(2.0 - 0.4 * k)})


def corridor_agent(**config: Any) -> tuple[SblAgent, Learner]:
    """An agent that walked the corridor and got the goal signal on entering cell 4.

    ``config`` overrides settings by path (``explorer__random__rate`` for
    ``explorer.random.rate``). Returns the agent and a bare learner fed the same transitions.
    """
    overrides = {key.replace("__", "."): value for key, value in config.items()}
    agent = SblAgent(ACTIONS, seed=1, config=with_overrides(AgentConfig(), overrides))
    twin = Learner(agent.config.learner)
    agent.begin_trial(cell(0), {}, None)
    for k in range(3):
        for before, action, after in [(k, "forward", k + 1), (k + 1, "backward", k)] * 2:
            agent.observe(cell(before), action, cell(after), 0.0, {})
            twin.observe(cell(before), action, cell(after))
    assert not agent.goals.views  # no signal yet: nothing listed
    agent.observe(cell(3), "forward", cell(4), 1.0, {})
    twin.observe(cell(3), "forward", cell(4))
    agent.end_trial(True)
    return agent, twin


def test_the_goal_signal_records_a_goal_scene() -> None:
    agent, _ = corridor_agent()
    assert agent.goals.views == [GoalScene(cell(4), 0, successes=1)]
    assert agent.goals.live_places() == [0]
    assert agent.counters.goal_signals == 1
    assert not agent.goals.goal_moved


def arrive_without_signal(agent: SblAgent, twin: Learner | None = None) -> None:
    agent.observe(cell(3), "forward", cell(4), 0.0, {})
    if twin is not None:
        twin.observe(cell(3), "forward", cell(4))


def test_reaching_the_goal_scene_without_the_signal_means_the_goal_moved() -> None:
    agent, twin = corridor_agent(explorer__random__rate=0.0)
    assert agent.learner.rules
    agent.begin_trial(cell(0), {}, None)
    for k in range(3):
        agent.act(cell(k), {})
        agent.observe(cell(k), "forward", cell(k + 1), 0.0, {})
        twin.observe(cell(k), "forward", cell(k + 1))
        assert agent.counters.goal_failures == 0, f"cell {k + 1} is not the goal scene"
    assert agent.counters.planned > 0  # it headed for the goal scene on its rules
    agent.act(cell(3), {})
    arrivals = 0
    while not agent.goals.goal_moved and arrivals < 5:
        arrive_without_signal(agent, twin)
        arrivals += 1
        assert agent.counters.goal_failures == arrivals
        (goal,) = agent.goals.views
        assert (goal.scene, goal.place, goal.successes) == (cell(4), 0, 1)
        assert goal.failures == arrivals
        assert goal.failed_since_success
    assert agent.goals.goal_moved, "five failed arrivals and the goal still has not moved"
    assert agent.goals.live_places() == []
    assert agent.counters.goal_moves_noticed == 1
    # It explores again, in runs of one action drawn from its own generator ...
    rng = np.random.default_rng()
    rng.bit_generator.state = agent.to_json()["parts"]["explorer"]["rng"]
    expected: list[str] = []
    while len(expected) < 12:
        action = ACTIONS[int(rng.integers(len(ACTIONS)))]
        expected += [action] * int(rng.integers(1, agent.config.explorer.of("random").run + 1))
    expected = expected[:12]
    planned, random = agent.counters.planned, agent.counters.random
    chosen = [agent.act(cell(4), {}) for _ in range(12)]
    assert chosen == expected
    assert agent.counters.random == random + 12
    assert agent.counters.planned == planned
    # ... and keeps what it learned: its learner is the one that saw every transition.
    assert agent.learner.to_json() == twin.to_json()
    assert agent.learner.rules


def test_finding_the_goal_elsewhere_opens_a_new_live_place() -> None:
    agent, _ = corridor_agent()
    agent.begin_trial(cell(0), {}, None)
    for _ in range(5):
        arrive_without_signal(agent)
        if agent.goals.goal_moved:
            break
    assert agent.goals.goal_moved
    elsewhere = Scene({"Blue": Blob(900.0, 40.0, 20.0), "range": Sensor(0.2)})
    agent.observe(cell(0), "left", elsewhere, 1.0, {})
    moved: bool = agent.goals.goal_moved  # read anew: observe changed the memory
    assert not moved
    assert agent.goals.live_places() == [1]
    assert agent.goals.views_of(1) == [elsewhere]
    assert agent.counters.goal_signals == 2


def test_the_signal_at_a_known_place_is_a_success_for_it() -> None:
    agent, _ = corridor_agent()
    agent.begin_trial(cell(0), {}, None)
    agent.observe(cell(3), "forward", cell(4), 1.0, {})
    assert agent.goals.views == [GoalScene(cell(4), 0, successes=2)]  # not listed twice
    assert agent.goals.places == 1


def test_heading_for_a_place_too_long_counts_as_a_failure() -> None:
    agent, _ = corridor_agent(goal__places__give_up_after=3)
    agent.begin_trial(cell(0), {}, None)
    agent.act(cell(0), {})  # picks place 0 as the target
    wandering = [(0, "forward", 1), (1, "backward", 0)] * 3
    failures = []
    for before, action, after in wandering:
        agent.observe(cell(before), action, cell(after), 0.0, {})
        failures.append(agent.counters.goal_failures)
    # The 4th action towards place 0 without arriving there is one too many.
    assert failures[:4] == [0, 0, 0, 1]
    (goal,) = agent.goals.views
    assert goal.failures == failures[-1]
