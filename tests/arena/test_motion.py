"""Motion: walls stop the body, turns wrap, the array version agrees with the scalar one."""

import math

import numpy as np
import pytest

from sbl.arena.config import ArenaConfig, NoiseConfig
from sbl.arena.motion import (
    Pose,
    action_motion,
    apply_motion,
    apply_motion_many,
    distance_ahead,
    on_platform,
    swapped_action,
)
from sbl.errors import ConfigError

CONFIG = ArenaConfig(noise=NoiseConfig(slip=0.0, range=0.0))


def test_walls_stop_the_robot_at_contact() -> None:
    pose = Pose(1.0, 1.0, 0.0)
    forward = action_motion("forward", CONFIG)
    for _ in range(20):
        pose = apply_motion(pose, forward, CONFIG)
    assert pose.x == pytest.approx(CONFIG.arena.size - CONFIG.robot.radius)
    assert pose.y == 1.0
    backward = action_motion("backward", CONFIG)
    for _ in range(30):
        pose = apply_motion(pose, backward, CONFIG)
    assert pose.x == pytest.approx(CONFIG.robot.radius)


def test_diagonal_stop_keeps_the_heading_line() -> None:
    pose = Pose(1.8, 1.0, math.radians(45))
    after = apply_motion(pose, action_motion("forward", CONFIG), CONFIG)
    # Stopped by the east wall after 0.1 m of x travel, hence 0.1 m of y travel at 45°.
    assert after.x == pytest.approx(1.9)
    assert after.y == pytest.approx(1.1)


def test_never_leaves_the_arena() -> None:
    rng = np.random.default_rng(3)
    pose = Pose(1.0, 1.0, 0.0)
    names = ("forward", "backward", "left", "right", "forward-big")
    low, high = CONFIG.robot.radius, CONFIG.arena.size - CONFIG.robot.radius
    for _ in range(2000):
        motion = action_motion(names[int(rng.integers(len(names)))], CONFIG)
        pose = apply_motion(pose, motion, CONFIG, 1.0 + 0.3 * float(rng.standard_normal()))
        assert low <= pose.x <= high
        assert low <= pose.y <= high
        assert 0 <= pose.heading < 2 * math.pi


def test_turns_and_big_actions() -> None:
    pose = Pose(1.0, 1.0, math.radians(350))
    assert apply_motion(pose, action_motion("left", CONFIG), CONFIG).heading == pytest.approx(
        math.radians(20)
    )
    big = apply_motion(pose, action_motion("right-big", CONFIG), CONFIG)
    assert big.heading == pytest.approx(math.radians(290))
    assert apply_motion(Pose(0.5, 1.0, 0.0), action_motion("forward-big", CONFIG), CONFIG).x == (
        pytest.approx(0.9)
    )
    assert apply_motion(pose, action_motion("stay", CONFIG), CONFIG) == pose
    with pytest.raises(ConfigError, match="unknown action 'jump'"):
        action_motion("jump", CONFIG)
    assert swapped_action("left") == "right"
    assert swapped_action("right-big") == "left-big"
    assert swapped_action("forward") == "forward"


def test_array_motion_agrees_with_scalar_motion() -> None:
    rng = np.random.default_rng(7)
    x = rng.uniform(0.1, 1.9, 300)
    y = rng.uniform(0.1, 1.9, 300)
    h = rng.uniform(0, 2 * math.pi, 300)
    for name in ("forward", "backward", "left", "right-big", "forward-big", "stay"):
        motion = action_motion(name, CONFIG)
        ax, ay, ah = apply_motion_many(x, y, h, motion, CONFIG)
        for i in range(x.size):
            expected = apply_motion(Pose(float(x[i]), float(y[i]), float(h[i])), motion, CONFIG)
            assert (ax[i], ay[i], ah[i]) == pytest.approx(expected, abs=1e-12)


def test_distance_ahead_and_platform() -> None:
    assert distance_ahead(Pose(1.0, 1.5, math.pi / 2), CONFIG) == pytest.approx(0.4)
    assert distance_ahead(Pose(1.9, 1.0, 0.0), CONFIG) == pytest.approx(0.0)
    assert on_platform(1.0, 1.0, (1.05, 1.05, 0.1))
    assert not on_platform(1.0, 1.0, (1.2, 1.0, 0.1))
    assert not on_platform(1.0, 1.0, None)
