"""The oracle on tasks with known answers."""

import math
import time

import pytest

from sbl.arena.config import ArenaConfig, NoiseConfig
from sbl.arena.oracle import next_action, shortest_actions, shortest_length
from sbl.arena.world import Pose, action_motion, apply_motion, on_platform

CONFIG = ArenaConfig(noise=NoiseConfig(slip=0.0))


def replay(start: Pose, actions: list[str]) -> Pose:
    pose = start
    for name in actions:
        pose = apply_motion(pose, action_motion(name, CONFIG), CONFIG)
    return pose


def test_already_on_the_platform_needs_no_action() -> None:
    assert shortest_actions(CONFIG, (1.0, 1.0, 0.0), (1.05, 1.0), 0.1) == []
    assert shortest_length(CONFIG, (1.0, 1.0, 0.0), (1.05, 1.0), 0.1) == 0
    assert next_action(CONFIG, (1.0, 1.0, 0.0), (1.05, 1.0), 0.1) is None


@pytest.mark.parametrize("k", [1, 2, 4, 6])
def test_a_platform_straight_ahead_takes_k_forwards(k: int) -> None:
    start = (0.4, 1.0, 0.0)
    goal = (0.4 + 0.2 * k, 1.0)
    assert shortest_actions(CONFIG, start, goal, 0.05) == ["forward"] * k


def test_a_platform_behind_takes_backwards() -> None:
    assert shortest_actions(CONFIG, (1.0, 1.0, 0.0), (0.6, 1.0), 0.05) == ["backward"] * 2


def test_a_platform_to_the_left_needs_a_turn() -> None:
    path = shortest_actions(CONFIG, (1.0, 0.5, 0.0), (1.0, 1.1), 0.05)
    assert path is not None
    assert len(path) == 6  # three left turns to face north, three steps forward
    assert path.count("forward") == 3


def test_unreachable_goals() -> None:
    # The body keeps its centre 0.1 m off the walls: a corner spot is out of reach.
    assert shortest_actions(CONFIG, (1.0, 1.0, 0.0), (0.02, 0.02), 0.05) is None
    assert shortest_length(CONFIG, (1.0, 1.0, 0.0), (0.02, 0.02), 0.05) is None
    assert shortest_actions(CONFIG, (0.4, 1.0, 0.0), (1.6, 1.0), 0.05, max_depth=5) is None


def test_default_task_is_solved_fast_and_the_path_really_arrives() -> None:
    config = ArenaConfig()
    assert config.platform is not None
    platform = (config.platform.x, config.platform.y, config.platform.radius)
    for start in [Pose(0.5, 0.5, math.radians(45)), Pose(0.2, 1.8, math.radians(100))]:
        began = time.perf_counter()
        path = shortest_actions(config, start, platform[:2], platform[2])
        assert time.perf_counter() - began < 1.0
        assert path is not None
        end = replay(start, path)
        assert on_platform(end.x, end.y, platform)
        # No shorter path exists: every strict prefix stops short of the platform.
        for cut in range(len(path)):
            partial = replay(start, path[:cut])
            assert not on_platform(partial.x, partial.y, platform)
    assert next_action(config, (0.5, 0.5, math.radians(45)), platform[:2], platform[2]) == (
        "forward"
    )


def test_a_restricted_action_set() -> None:
    path = shortest_actions(CONFIG, (1.0, 0.5, 0.0), (1.0, 1.1), 0.05, actions=("forward", "right"))
    assert path == ["right"] * 9 + ["forward"] * 3
