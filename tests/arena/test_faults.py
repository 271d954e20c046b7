"""Faults: the parser, and what each fault does to the robot's senses and actions."""

import math
from collections.abc import Callable

import numpy as np
import pytest

from sbl.arena.config import ArenaConfig, NoiseConfig
from sbl.arena.env import ArenaEnv
from sbl.arena.faults import (
    ConstantSensors,
    RandomSensors,
    RotateCamera,
    SwapLeftRight,
    parse_faults,
)
from sbl.errors import ConfigError
from sbl.percepts import Blob, Sensor

QUIET = ArenaConfig(noise=NoiseConfig(slip=0.0, range=0.0))


def test_parse_faults() -> None:
    assert parse_faults("random-sensors=2,rotate-camera=90@150,swap-left-right@300") == (
        RandomSensors(2, 0),
        RotateCamera(90, 150),
        SwapLeftRight(300),
    )
    assert parse_faults(" constant-sensors=3 @ 7 ") == (ConstantSensors(3, 7),)
    assert parse_faults("") == ()


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ("rotate-camera=45", "'rotate-camera=45': the rotation must be 90, 180 or 270"),
        ("rotate-camera", "'rotate-camera': say the angle"),
        ("constant-sensors=two", "'constant-sensors=two': the number of sensors must be a whole"),
        ("random-sensors=0", "'random-sensors=0': the number of sensors must be 1 to 64"),
        # Issue 12: a minute for ten actions, a traceback, a 5,000-digit int() are one line now.
        ("constant-sensors=20000", "'constant-sensors=20000': the number of sensors must be 1"),
        ("random-sensors=\u00b2", "the number of sensors must be a whole number, got '\u00b2'"),
        ("rotate-camera=\u0663", "the angle must be a whole number"),
        ("rotate-camera=90@" + "9" * 5000, "the start step must be 0 to 1000000000"),
        ("constant-sensors=40,random-sensors=30", "70 extra sensors in all (at most 64)"),
        (",".join(["swap-left-right"] * 33), "33 faults (at most 32)"),
        ("random-sensors", "'random-sensors': say how many sensors"),
        ("swap-left-right=1", "'swap-left-right=1': swap-left-right takes no value"),
        ("swap-left-right@soon", "'swap-left-right@soon': the start step must be a whole"),
        ("blind", "'blind': unknown fault"),
        ("swap-left-right,,blind", "an empty item between commas"),
    ],
)
def test_parse_errors_name_the_bad_part(text: str, message: str) -> None:
    with pytest.raises(ConfigError) as caught:
        parse_faults(text)
    assert str(caught.value).startswith("faults: ")
    assert message in str(caught.value)
    assert "\n" not in str(caught.value)
    assert len(str(caught.value)) < 200


@pytest.mark.parametrize(
    "make",
    [
        lambda: ConstantSensors(10**30),
        lambda: RandomSensors("2"),  # type: ignore[arg-type]
        lambda: SwapLeftRight(-1),
        lambda: RotateCamera(True),
        lambda: RandomSensors(65),
    ],
)
def test_fault_objects_are_validated_when_made(make: Callable[[], object]) -> None:
    with pytest.raises(ConfigError, match=r"^faults: "):
        make()


def test_too_many_sensors_from_python_are_refused() -> None:
    with pytest.raises(ConfigError, match="80 extra sensors in all"):
        ArenaEnv(faults=(ConstantSensors(40), RandomSensors(40)))
    with pytest.raises(ConfigError, match="not a fault"):
        ArenaEnv(faults=("random-sensors=2",))  # type: ignore[arg-type]


def test_constant_sensors_read_constant_values() -> None:
    env = ArenaEnv(faults=(ConstantSensors(2),))
    _, info = env.reset(seed=0)
    readings = [info["scene"]]
    for action in [0, 2, 1, 3, 0]:
        readings.append(env.step(action)[4]["scene"])
    assert all(s["const1"] == Sensor(1.0) and s["const2"] == Sensor(2.0) for s in readings)


def test_random_sensors_vary_within_unit_interval() -> None:
    env = ArenaEnv(faults=(RandomSensors(1),))
    env.reset(seed=0)
    values = []
    for _ in range(20):
        percept = env.step(0)[4]["scene"]["rand1"]
        assert isinstance(percept, Sensor)
        values.append(percept.value)
    assert len(set(values)) == 20
    assert all(0.0 <= v < 1.0 for v in values)


def test_sensors_added_later_are_absent_until_their_start() -> None:
    env = ArenaEnv(faults=parse_faults("constant-sensors=1@3,random-sensors=1@3"))
    _, info = env.reset(seed=0)
    seen = [set(info["scene"])]
    for _ in range(5):
        seen.append(set(env.step(2)[4]["scene"]))
    # Observations made after 0, 1, 2 steps lack them; from 3 steps on, they are there.
    assert ["const1" in s for s in seen] == [False, False, False, True, True, True]
    assert ["rand1" in s for s in seen] == [False, False, False, True, True, True]


@pytest.mark.parametrize("degrees", [90, 180, 270])
def test_rotation_moves_blob_coordinates_as_a_rotation_would(degrees: int) -> None:
    plain = ArenaEnv(QUIET)
    rotated = ArenaEnv(QUIET, faults=(RotateCamera(degrees),))
    plain.reset(seed=0)
    rotated.reset(seed=0)
    pose = (0.6, 0.7, math.radians(50))
    before = plain.scene_at(pose)
    after = rotated.scene_at(pose, faults=True)
    width, height = QUIET.camera.width, QUIET.camera.height
    assert set(before) == set(after)
    for name in ("Red", "Green", "White"):
        old, new = before[name], after[name]
        assert isinstance(old, Blob)
        assert isinstance(new, Blob)
        assert new.size == old.size
        # np.rot90 turns the image counter-clockwise a quarter turn each time.
        expected = {
            90: (old.y, width - 1 - old.x),
            180: (width - 1 - old.x, height - 1 - old.y),
            270: (height - 1 - old.y, old.x),
        }[degrees]
        assert (new.x, new.y) == pytest.approx(expected)
    assert rotated.camera_image().shape == ((64, 48, 3) if degrees != 180 else (48, 64, 3))


def test_rotation_starts_at_its_step() -> None:
    env = ArenaEnv(QUIET, faults=(RotateCamera(90, start=2),))
    env.reset(seed=0)
    assert env.camera_image().shape == (48, 64, 3)
    env.step(2)
    assert env.camera_image().shape == (48, 64, 3)
    env.step(2)
    # Seen after two steps: rotated, and so is the perception of it.
    assert env.camera_image().shape == (64, 48, 3)


def test_swap_makes_left_turn_right() -> None:
    normal = ArenaEnv(QUIET)
    swapped = ArenaEnv(QUIET, faults=(SwapLeftRight(),))
    for env in (normal, swapped):
        env.reset(seed=0)
    left = normal.action_names.index("left")
    start = normal.pose.heading
    normal_heading = normal.step(left)[4]["pose"].heading
    swapped_heading = swapped.step(left)[4]["pose"].heading
    turn = math.radians(QUIET.robot.turn_deg)
    assert normal_heading == pytest.approx((start + turn) % (2 * math.pi))
    assert swapped_heading == pytest.approx((start - turn) % (2 * math.pi))


def test_swap_starts_at_its_step() -> None:
    env = ArenaEnv(QUIET, faults=(SwapLeftRight(start=1),))
    env.reset(seed=0)
    right = env.action_names.index("right")
    headings = [env.pose.heading]
    for _ in range(3):
        headings.append(env.step(right)[4]["pose"].heading)
    turns = np.degrees(np.diff(np.unwrap(headings)))
    assert turns == pytest.approx([-30.0, 30.0, 30.0])


def test_faults_must_be_faults() -> None:
    with pytest.raises(ConfigError, match="not a fault"):
        ArenaEnv(faults=("swap-left-right",))  # type: ignore[arg-type]


def test_swap_needs_both_turns_of_a_pair() -> None:
    with pytest.raises(ConfigError, match="'left' has no 'right' to swap with"):
        ArenaEnv(ArenaConfig(actions=("forward", "left")), faults=(SwapLeftRight(),))
    # Without any turn there is nothing to swap, and nothing changes.
    env = ArenaEnv(ArenaConfig(actions=("forward", "backward")), faults=(SwapLeftRight(),))
    assert (
        env.reset(seed=0)[1]["pose"]
        == ArenaEnv(ArenaConfig(actions=("forward", "backward"))).reset(seed=0)[1]["pose"]
    )


def test_big_turns_are_swapped_too() -> None:
    config = ArenaConfig(noise=NoiseConfig(slip=0.0, range=0.0), actions=("left-big", "right-big"))
    env = ArenaEnv(config, faults=(SwapLeftRight(),))
    env.reset(seed=0)
    start = env.pose.heading
    heading = env.step(0)[4]["pose"].heading
    assert heading == pytest.approx((start - math.radians(2 * config.robot.turn_deg)) % math.tau)
