"""Dyna-Q: the textbook known answer on a corridor, learning in the arena, determinism, config."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import pytest

from sbl.arena import ArenaConfig, ArenaEnv
from sbl.arena.oracle import arena_oracle
from sbl.baselines import make_agent
from sbl.baselines.dynaq import DynaQAgent, DynaQConfig
from sbl.errors import ConfigError
from sbl.percepts import Blob, Scene
from sbl.runner import run_trials

# A corridor of 10 cells, start in the first, goal in the last: the shortest path is 9 forwards.
CELLS = 10
ACTIONS = ("forward", "backward", "left", "right")
MOVES = {"forward": 1, "backward": -1, "left": 0, "right": 0}


def _cell(scene: Scene, info: Mapping[str, Any]) -> int:
    return int(info["pose"][0])


def _episode(agent: DynaQAgent, cap: int = 1000) -> int:
    """One episode of the corridor (deterministic moves); the number of actions it took."""
    x, actions, reward = 0, 0, 0.0
    agent.begin_trial(Scene(), {"pose": (x, 0, 0)}, None)
    while actions < cap and not reward:
        action = agent.act(Scene(), {"pose": (x, 0, 0)})
        x = min(CELLS - 1, max(0, x + MOVES[action]))
        actions += 1
        reward = 1.0 if x == CELLS - 1 else 0.0
        agent.observe(Scene(), action, Scene(), reward, {"pose": (x, 0, 0)})
    agent.end_trial(bool(reward))
    return actions


def _corridor(planning_steps: int, seed: int, episodes: int) -> list[int]:
    config = DynaQConfig(planning_steps=planning_steps, epsilon_start=0.0, epsilon_end=0.0)
    agent = DynaQAgent(ACTIONS, seed=seed, states=_cell, config=config)
    return [_episode(agent) for _ in range(episodes)]


@pytest.mark.parametrize("seed", range(5))
def test_planning_finds_the_shortest_path_after_one_episode(seed: int) -> None:
    # Sutton & Barto, Fig. 8.2: with enough planning the second episode is already optimal...
    assert _corridor(50, seed, 5)[1:] == [CELLS - 1] * 4
    # ...where one-step Q-learning (no planning) still wanders in its second episode.
    assert _corridor(0, seed, 2)[1] > 2 * (CELLS - 1)


SMALL = ArenaConfig.from_mapping(
    {
        "arena": {"size": 1.2},
        "camera": {"width": 32, "height": 24},
        "start": {"x": 0.3, "y": 0.3, "heading_deg": 0},
        "platform": {"x": 0.9, "y": 0.9, "radius": 0.15},
    }
)


def test_dynaq_learns_a_corridor_it_sees_through_its_percepts() -> None:
    # Five cells, each seen as one red blob in its own fifth of the image: the registry's
    # ``dynaq`` (its percept discretisation and values) must come to prefer going forward
    # in every cell but the last.
    names = ("backward", "left", "right", "forward")  # an untrained row's argmax is "backward"
    agent = make_agent("dynaq", names, seed=0, env_config=SMALL)
    assert isinstance(agent, DynaQAgent)
    width, cells = SMALL.camera.width, 5

    def scene(x: int) -> Scene:
        return Scene({"Red": Blob(40, (x + 0.5) * width / cells, 12.0)})

    for _ in range(8):
        x, reward, actions = 0, 0.0, 0
        agent.begin_trial(scene(x), {}, None)
        while not reward and actions < 500:
            before = scene(x)
            action = agent.act(before, {})
            x = min(cells - 1, max(0, x + MOVES[action]))
            reward, actions = (1.0 if x == cells - 1 else 0.0), actions + 1
            agent.observe(before, action, scene(x), reward, {})
        agent.end_trial(bool(reward))
    for x in range(cells - 1):
        row = agent.q[agent.states(scene(x), {})]
        assert names[int(row.argmax())] == "forward" and row.max() > 0, (x, row)


def _arena(name: str, seed: int, trials: int) -> tuple[list[int], int]:
    env = ArenaEnv(SMALL)
    agent = make_agent(name, env.action_names, seed=seed, env_config=SMALL)
    results = run_trials(
        env, agent, trials=trials, max_actions=300, seed=seed, oracle=arena_oracle(SMALL)
    )
    return [r.actions for r in results], results[0].oracle_actions or 0


def test_dynaq_pose_learns_a_fixed_start_and_platform_in_a_small_arena() -> None:
    early, late, last = 0, 0, []
    for seed in range(4):  # 0.63, 0.40, 0.33, 0.20 of the first ten trials' actions
        actions, oracle = _arena("dynaq-pose", seed, trials=30)
        early += sum(actions[:10])
        late += sum(actions[-10:])
        last += actions[-10:]
    assert late < 0.5 * early, (early, late)
    # Its last trials approach the oracle's shortest path (measured: a median of 19 against 6).
    assert sorted(last)[len(last) // 2] <= 4 * oracle, (last, oracle)


def _actions_taken(name: str, seed: int) -> list[str | None]:
    env = ArenaEnv(SMALL)
    agent = make_agent(name, env.action_names, seed=seed, env_config=SMALL)
    results = run_trials(env, agent, trials=3, max_actions=60, seed=0)
    return [entry.action for result in results for entry in result.log]


@pytest.mark.parametrize("name", ["dynaq", "dynaq-pose"])
def test_dyna_q_is_deterministic_for_a_seed_and_differs_between_seeds(name: str) -> None:
    # The same world (seed 0) each time: only the agent's seed changes.
    assert _actions_taken(name, 3) == _actions_taken(name, 3)
    assert _actions_taken(name, 3) != _actions_taken(name, 4)


def test_the_model_holds_what_each_state_and_action_led_to() -> None:
    config = DynaQConfig(planning_steps=5)
    agent = DynaQAgent(ACTIONS, seed=0, states=_cell, config=config)
    _episode(agent)
    assert agent.model and len(agent.model) <= CELLS * len(ACTIONS)
    for (cell, action), (reward, after) in agent.model.items():
        assert isinstance(cell, int)
        moved = min(CELLS - 1, max(0, cell + MOVES[ACTIONS[action]]))
        assert (reward, after) == ((1.0, None) if moved == CELLS - 1 else (0.0, moved))


def test_dyna_q_config_is_validated() -> None:
    with pytest.raises(ConfigError, match="planning_steps"):
        DynaQConfig(planning_steps=-1)
    with pytest.raises(ConfigError, match="alpha"):
        DynaQConfig(alpha=2.0)
