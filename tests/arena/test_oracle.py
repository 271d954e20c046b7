"""The oracle on tasks with known answers."""

import math

import pytest

from sbl.arena.config import ArenaConfig, NoiseConfig
from sbl.arena.motion import Pose, action_motion, apply_motion, on_platform
from sbl.arena.oracle import next_action, shortest_actions, shortest_length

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


def test_default_task_is_solved_and_the_path_really_arrives() -> None:
    config = ArenaConfig()
    assert config.platform is not None
    platform = (config.platform.x, config.platform.y, config.platform.radius)
    for start in [Pose(0.5, 0.5, math.radians(45)), Pose(0.2, 1.8, math.radians(100))]:
        path = shortest_actions(config, start, platform[:2], platform[2])
        assert path is not None
        end = replay(start, path)
        assert on_platform(end.x, end.y, platform)
        # The path ends on the platform, not before (optimality is checked by brute force below).
        for cut in range(len(path)):
            partial = replay(start, path[:cut])
            assert not on_platform(partial.x, partial.y, platform)
    assert next_action(config, (0.5, 0.5, math.radians(45)), platform[:2], platform[2]) == (
        "forward"
    )


@pytest.mark.parametrize(
    "start", [Pose(1.0, 0.6, math.radians(150)), Pose(0.7, 1.3, math.radians(-60))]
)
def test_no_shorter_action_sequence_reaches_the_platform(start: Pose) -> None:
    # Every sequence of fewer actions than the oracle's, tried one by one, misses the platform.
    platform = (1.0, 1.0, 0.15)
    path = shortest_actions(CONFIG, start, platform[:2], platform[2])
    assert path is not None and 2 <= len(path) <= 7
    frontier = [start]
    for _ in range(len(path)):
        assert not any(on_platform(p.x, p.y, platform) for p in frontier)
        frontier = [
            apply_motion(p, action_motion(name, CONFIG), CONFIG)
            for p in frontier
            for name in CONFIG.actions
        ]
    assert any(on_platform(p.x, p.y, platform) for p in frontier)


def test_a_restricted_action_set() -> None:
    path = shortest_actions(CONFIG, (1.0, 0.5, 0.0), (1.0, 1.1), 0.05, actions=("forward", "right"))
    assert path == ["right"] * 9 + ["forward"] * 3


# -- issue 12: the oracle's memory is bounded for every config that validates ------------------


def test_the_largest_arena_has_a_bounded_grid_and_a_quick_near_goal() -> None:
    from sbl.arena import oracle
    from sbl.arena.config import MAX_ARENA_SIZE, ArenaGeometry

    cells = (math.ceil(MAX_ARENA_SIZE / 0.01) + 2) ** 2 * round(360 / 0.5)
    assert cells <= oracle.MAX_GRID_CELLS  # one bit each: 90 MB at 10 m (100 m asked 67 GiB)
    big = ArenaConfig(arena=ArenaGeometry(size=MAX_ARENA_SIZE), noise=NoiseConfig(slip=0.0))
    assert shortest_actions(big, (5.0, 5.0, 0.0), (5.4, 5.0), 0.05) == ["forward"] * 2


def test_a_finer_grid_than_the_bound_is_refused() -> None:
    from sbl.errors import ConfigError

    with pytest.raises(ConfigError, match="cells \\(at most 1,000,000,000\\)"):
        shortest_actions(CONFIG, (1.0, 1.0, 0.0), (1.5, 1.0), 0.05, grid_m=0.0001)
    with pytest.raises(ConfigError, match="the grid must be positive"):
        shortest_actions(CONFIG, (1.0, 1.0, 0.0), (1.5, 1.0), 0.05, grid_deg=float("nan"))


def test_a_search_beyond_its_pose_budget_gives_up(monkeypatch: pytest.MonkeyPatch) -> None:
    from sbl.arena import oracle

    far = ((0.4, 1.0, 0.0), (1.6, 1.6), 0.05)
    assert shortest_actions(CONFIG, *far) is not None
    monkeypatch.setattr(oracle, "MAX_SEARCH_POSES", 2_000)
    assert shortest_actions(CONFIG, *far) is None
    # A goal within the budget is still found, and is the same path.
    monkeypatch.undo()
    near = shortest_actions(CONFIG, (0.4, 1.0, 0.0), (0.8, 1.0), 0.05)
    monkeypatch.setattr(oracle, "MAX_SEARCH_POSES", 2_000)
    assert shortest_actions(CONFIG, (0.4, 1.0, 0.0), (0.8, 1.0), 0.05) == near == ["forward"] * 2
