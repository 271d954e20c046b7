"""Every baseline implements the Agent protocol, is deterministic, and does what it claims."""

from __future__ import annotations

import math
from typing import Any

import numpy as np
import pytest

from sbl.arena import ArenaConfig, ArenaEnv
from sbl.arena.oracle import arena_oracle
from sbl.baselines import AGENTS, make_agent, parse_agents
from sbl.baselines.dynaq import DynaQConfig
from sbl.baselines.qlearning import QLEARNING, QLEARNING_POSE, QLearningAgent, QLearningConfig
from sbl.contracts import Agent
from sbl.errors import ConfigError
from sbl.percepts import Scene
from sbl.runner import run_trials

SMALL = ArenaConfig.from_mapping(
    {
        "arena": {"size": 1.2},
        "camera": {"width": 32, "height": 24},
        "start": {"x": 0.3, "y": 0.3, "heading_deg": 0},
        "platform": {"x": 0.9, "y": 0.9, "radius": 0.15},
    }
)
BASELINES = [name for name in AGENTS if name != "sbl"]


def _actions(name: str, seed: int, trials: int, max_actions: int = 300) -> list[int]:
    env = ArenaEnv(SMALL)
    agent = make_agent(name, env.action_names, seed=seed, env_config=SMALL)
    results = run_trials(env, agent, trials=trials, max_actions=max_actions, seed=seed)
    return [r.actions for r in results]


@pytest.mark.parametrize("name", BASELINES)
def test_each_baseline_implements_the_protocol_and_is_named(name: str) -> None:
    agent = make_agent(name, SMALL.actions, seed=0, env_config=SMALL)
    assert isinstance(agent, Agent)
    assert agent.name == name


@pytest.mark.parametrize("name", BASELINES)
def test_each_baseline_is_deterministic_for_a_seed(name: str) -> None:
    # Whole trajectories, not action counts: every action and every pose must repeat.
    one, two = _trajectories(name, 5), _trajectories(name, 5)
    assert sum(len(actions) for actions, _ in one) >= 3
    assert one == two


def _trajectories(
    name: str, seed: int, trials: int = 3, max_actions: int = 60
) -> list[tuple[list[str | None], list[tuple[float, float, float]]]]:
    env = ArenaEnv(SMALL)
    agent = make_agent(name, env.action_names, seed=seed, env_config=SMALL)
    results = run_trials(env, agent, trials=trials, max_actions=max_actions, seed=seed)
    return [([entry.action for entry in r.log], list(r.poses)) for r in results]


def test_random_differs_between_seeds() -> None:
    assert _actions("random", 1, trials=3) != _actions("random", 2, trials=3)


@pytest.mark.parametrize("name", ["qlearning", "qlearning-pose"])
def test_q_learning_needs_fewer_actions_in_later_trials(name: str) -> None:
    early, late = 0, 0
    for seed in (0, 1):
        actions = _actions(name, seed, trials=40)
        early += sum(actions[:10])
        late += sum(actions[-10:])
    assert late < 0.7 * early, (early, late)


def test_oracle_reaches_the_goal_in_about_the_oracle_actions() -> None:
    env = ArenaEnv(SMALL)
    agent = make_agent("oracle", env.action_names, seed=0, env_config=SMALL)
    starts = [{"start": (0.3, 0.3, 0.0)}, {"start": (1.0, 0.2, 3.0)}, {"start": (0.2, 1.0, 5.0)}]
    results = run_trials(
        env, agent, trials=3, max_actions=100, seed=0, schedule=starts, oracle=arena_oracle(SMALL)
    )
    for result in results:
        assert result.reached
        assert result.oracle_actions is not None
        assert result.actions <= result.oracle_actions + 3


def test_registry_rejects_unknown_names() -> None:
    with pytest.raises(ConfigError, match="unknown agent"):
        make_agent("greedy", SMALL.actions, seed=0, env_config=SMALL)
    with pytest.raises(ConfigError, match="unknown agent ''"):
        parse_agents("random,")
    assert parse_agents("oracle,random") == ("oracle", "random")


def test_q_learning_config_is_validated() -> None:
    with pytest.raises(ConfigError, match="alpha"):
        QLearningConfig(alpha=0.0)
    for bad in (math.nan, 11.0, -11.0):
        with pytest.raises(ConfigError, match="q_init"):
            QLearningConfig(q_init=bad)


def test_an_optimistic_start_tries_every_action_before_repeating_one() -> None:
    # Greedy (ε 0) on one state: each action tried drops below q_init, so the next untried wins.
    config = QLearningConfig(epsilon_start=0.0, epsilon_end=0.0, q_init=0.5, step_cost=0.01)
    actions = ["forward", "backward", "left", "right"]
    agent = QLearningAgent(actions, seed=0, states=lambda scene, info: "here", config=config)
    chosen = []
    for _ in range(4):
        action = agent.act(Scene(), {})
        agent.observe(Scene(), action, Scene(), 0.0, {})
        chosen.append(action)
    assert sorted(chosen) == sorted(actions)
    assert all(value < config.q_init for value in agent.q["here"])  # each tried once, and lowered


def _chain(config: QLearningConfig, taken: list[str]) -> QLearningAgent:
    # A corridor of states 0, 1, 2, ...: every step moves one state on, the last reaches the
    # platform (reward 1). ``taken`` collects the actions chosen.
    agent = QLearningAgent(
        ["forward", "left"], seed=0, states=lambda scene, info: info["at"], config=config
    )
    agent.begin_trial(Scene(), {"at": 0}, None)
    for at in range(3):
        taken.append(agent.act(Scene(), {"at": at}))
        agent.observe(Scene(), taken[-1], Scene(), 1.0 if at == 2 else 0.0, {"at": at + 1})
    return agent


def test_eligibility_traces_carry_the_reward_back_along_the_trial() -> None:
    greedy: dict[str, Any] = {
        "epsilon_start": 0.0,
        "epsilon_end": 0.0,
        "step_cost": 0.0,
        "gamma": 0.9,
    }
    one_step = _chain(QLearningConfig(alpha=1.0, **greedy), [])
    assert one_step.q[0].max() == 0.0 and one_step.q[2].max() == 1.0  # one step back only
    taken: list[str] = []
    traced = _chain(QLearningConfig(alpha=1.0, trace_decay=0.5, **greedy), taken)
    # The final error (1) reaches the pair one step back weighted γλ, two steps back (γλ)².
    first, second = (traced._index[a] for a in taken[:2])
    assert traced.q[1][second] == pytest.approx(0.45)
    assert traced.q[0][first] == pytest.approx(0.45**2)
    assert not traced._traces  # the platform ended the trial's traces


def test_watkins_traces_end_at_an_exploratory_action() -> None:
    # ε 1: every action is random; where it is not a greedy one, Watkins's Q(λ) drops the traces
    # and the earlier pairs learn nothing from the reward, while naive Q(λ) keeps them.
    explore: dict[str, Any] = {
        "epsilon_start": 1.0,
        "epsilon_end": 1.0,
        "step_cost": 0.0,
        "alpha": 1.0,
    }
    for seed in range(20):
        config = QLearningConfig(trace_decay=0.9, **explore)
        watkins = QLearningAgent(
            ["forward", "left"], seed=seed, states=lambda scene, info: info["at"], config=config
        )
        watkins.q[0] = np.array([0.0, 0.5])  # "left" greedy in state 0 ...
        watkins.q[1] = np.array([0.0, 0.5])  # ... and in state 1
        watkins.begin_trial(Scene(), {"at": 0}, None)
        first = watkins.act(Scene(), {"at": 0})
        watkins.observe(Scene(), first, Scene(), 0.0, {"at": 1})
        second = watkins.act(Scene(), {"at": 1})
        assert bool(watkins._traces) == (second == "left")
    assert QLearningConfig(trace_decay=0.9, cut_traces=False).cut_traces is False
    with pytest.raises(ConfigError, match="trace_decay"):
        QLearningConfig(trace_decay=1.5)
    with pytest.raises(ConfigError, match="trace_decay must be 0 for Dyna-Q"):
        DynaQConfig(trace_decay=0.9)


def test_without_traces_q_learning_is_one_step() -> None:
    # trace_decay 0 (dynaq's, and the default) is the one-step update, choice for choice.
    assert QLearningConfig().trace_decay == 0.0
    a, b = _chain(QLearningConfig(alpha=0.5), []), _chain(QLearningConfig(alpha=0.5), [])
    assert all((a.q[s] == b.q[s]).all() for s in a.q) and not a._traces


def test_the_tuned_values_are_the_sweeps_picks() -> None:
    # benchmarks/baselines_sweep.py chose them (seeds 100-107); the module's docstring says so.
    for config, gamma in ((QLEARNING, 0.95), (QLEARNING_POSE, 0.9)):
        assert (config.alpha, config.gamma, config.q_init) == (0.1, gamma, 0.0)
        assert (config.epsilon_start, config.epsilon_end, config.epsilon_decay_steps) == (
            0.3,
            0.05,
            2000,
        )
        assert (config.trace_decay, config.cut_traces) == (0.9, True)


def test_the_registry_builds_the_real_sbl_agent() -> None:
    env = ArenaEnv(SMALL)
    agent = make_agent("sbl", env.action_names, seed=0, env_config=SMALL)
    assert isinstance(agent, Agent) and agent.name == "sbl"
    results = run_trials(env, agent, trials=2, max_actions=20, seed=0)
    # The runner reads the learner's counters after every step.
    assert all(len(r.rules) == r.actions for r in results)
    assert results[-1].rules[-1] == len(agent.learner.rules)  # type: ignore[attr-defined]
