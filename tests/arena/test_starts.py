"""Start poses: every one drawn keeps its distances and faces no platform, in both draw orders."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sbl.arena.config import ArenaConfig
from sbl.arena.starts import draw_pose, facing_angle, random_pose, start_pose
from sbl.errors import ConfigError

PLATFORMS = [(1.5, 1.5), (0.5, 0.6)]


@given(seed=st.integers(0, 2**32 - 1), place_first=st.booleans())
def test_a_drawn_pose_keeps_its_distances_and_faces_no_platform(
    seed: int, place_first: bool
) -> None:
    x, y, heading = draw_pose(
        np.random.default_rng(seed),
        size=2.0,
        margin=0.2,
        platforms=PLATFORMS,
        min_distance=0.4,
        min_angle_deg=30.0,
        place_first=place_first,
    )
    assert 0.2 <= x <= 1.8 and 0.2 <= y <= 1.8 and 0.0 <= heading < 2 * math.pi
    for platform in PLATFORMS:
        assert math.hypot(x - platform[0], y - platform[1]) >= 0.4
        assert facing_angle((x, y, heading), platform) > math.radians(30.0)


def _place_first_by_hand(rng: np.random.Generator) -> tuple[float, float, float]:
    # The training experiment's loop as it was written before draw_pose owned it.
    while True:
        x, y = (float(v) for v in rng.uniform(0.2, 1.8, size=2))
        if math.hypot(x - 1.5, y - 1.5) < 0.6:
            continue
        heading = float(rng.uniform(0.0, 2 * math.pi))
        if facing_angle((x, y, heading), (1.5, 1.5)) > math.radians(30.0):
            return x, y, heading


@pytest.mark.parametrize("seed", range(5))
def test_placing_first_draws_what_the_training_loop_drew(seed: int) -> None:
    ours, theirs = np.random.default_rng(seed), np.random.default_rng(seed)
    for _ in range(20):
        pose = draw_pose(
            ours,
            size=2.0,
            margin=0.2,
            platforms=[(1.5, 1.5)],
            min_distance=0.6,
            min_angle_deg=30.0,
            place_first=True,
        )
        assert pose == _place_first_by_hand(theirs)


def test_the_whole_pose_order_spends_a_heading_on_a_place_too_near() -> None:
    # The two orders part at the first place rejected for its distance.
    poses = [
        draw_pose(
            np.random.default_rng(1),
            size=2.0,
            margin=0.2,
            platforms=[(1.0, 1.0)],
            min_distance=0.9,  # only the corners: the first place is rejected
            min_angle_deg=0.0,
            place_first=place_first,
        )
        for place_first in (False, True)
    ]
    assert poses[0] != poses[1]


def test_a_random_pose_is_anywhere_off_the_walls() -> None:
    config = ArenaConfig()
    margin, high = 2 * config.robot.radius, config.arena.size - 2 * config.robot.radius
    rng = np.random.default_rng(0)
    poses = [random_pose(config, rng) for _ in range(200)]
    assert all(margin <= x <= high and margin <= y <= high for x, y, _ in poses)
    # Nothing is rejected: some poses face the default platform.
    assert config.platform is not None
    platform = (config.platform.x, config.platform.y)
    assert any(facing_angle(pose, platform) < math.radians(30.0) for pose in poses)


def test_no_pose_fits_is_one_line_naming_the_distance() -> None:
    with pytest.raises(ConfigError, match=r"^no start pose 3\.00 m from the platforms fits"):
        start_pose(ArenaConfig(), np.random.default_rng(0), [(1.0, 1.0)], min_distance=3.0)
