"""The Gymnasium environment: API checker, determinism, observations <-> scenes, the platform."""

import copy
import json
import math
import pickle
import random
import subprocess
import sys
import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env, data_equivalence
from gymnasium.wrappers import FlattenObservation
from hypothesis import given
from hypothesis import strategies as st

import sbl.arena
from sbl.arena.config import ArenaConfig, NoiseConfig
from sbl.arena.env import (
    MAX_EPISODE_STEPS,
    ArenaEnv,
    observation_space_for,
    observation_to_scene,
    scene_to_observation,
)
from sbl.arena.faults import parse_faults
from sbl.errors import ConfigError, SblError, SceneError
from sbl.percepts import Blob, Scene, Sensor

QUIET = ArenaConfig(noise=NoiseConfig(slip=0.0, range=0.0))
FAULTS = parse_faults(
    "random-sensors=2@20,constant-sensors=1@10,rotate-camera=90@40,swap-left-right@60"
)


@pytest.mark.parametrize("faults", ["", "random-sensors=2,constant-sensors=2,rotate-camera=270"])
@pytest.mark.parametrize("render_mode", [None, "rgb_array"])
def test_check_env_passes_without_any_warning(faults: str, render_mode: str | None) -> None:
    env = gym.make(sbl.arena.ENV_ID, faults=parse_faults(faults), render_mode=render_mode)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env.unwrapped)
    env.close()


def test_registered_id_makes_an_arena() -> None:
    env = gym.make("sbl/Arena-v0")
    assert isinstance(env.unwrapped, ArenaEnv)
    assert env.unwrapped.action_names == ("forward", "backward", "left", "right")


def run(env: ArenaEnv, seed: int, steps: int) -> list[tuple[Any, ...]]:
    actions = np.random.default_rng(seed + 1)
    observation, info = env.reset(seed=seed)
    records: list[tuple[Any, ...]] = [(observation, info)]
    for _ in range(steps):
        result = env.step(int(actions.integers(env.action_space.n)))
        records.append(result)
        if result[2]:
            records.append(env.reset())
    return records


def test_one_seed_gives_identical_runs_with_faults_on() -> None:
    config = ArenaConfig(noise=NoiseConfig(slip=0.1, range=0.02, misclassify=0.01))
    first = run(ArenaEnv(config, faults=FAULTS), seed=5, steps=100)
    second = run(ArenaEnv(config, faults=FAULTS), seed=5, steps=100)
    assert len(first) == len(second)
    for a, b in zip(first, second, strict=True):
        assert data_equivalence(a, b, exact=True)
    # The faults did switch on within the run, and noise made the runs non-trivial.
    last_scene = first[-1][-1]["scene"]
    assert {"const1", "rand1", "rand2"} <= set(last_scene)
    other = run(ArenaEnv(config, faults=FAULTS), seed=6, steps=100)
    assert not all(data_equivalence(a, b, exact=True) for a, b in zip(first, other, strict=False))


def test_nothing_touches_global_random_state() -> None:
    numpy_state = np.random.get_state()
    python_state = random.getstate()
    config = ArenaConfig(noise=NoiseConfig(misclassify=0.05))
    run(ArenaEnv(config, faults=parse_faults("random-sensors=1")), seed=1, steps=30)
    assert random.getstate() == python_state
    after = np.random.get_state()
    assert all(np.array_equal(x, y) for x, y in zip(numpy_state, after, strict=True))


def test_observation_converts_losslessly_to_the_scene() -> None:
    env = ArenaEnv(faults=parse_faults("random-sensors=1,constant-sensors=1"))
    observation, info = env.reset(seed=3)
    for _ in range(20):
        scene = observation_to_scene(observation)
        assert scene == info["scene"]
        assert data_equivalence(scene_to_observation(scene, env.observation_space), observation)
        assert env.observation_space.contains(observation)
        observation, _, _, _, info = env.step(0)


finite = st.floats(min_value=0.0, max_value=48.0, allow_nan=False)


@given(
    red=st.none() | st.tuples(st.floats(0, 3072), finite, finite),
    range_value=st.none() | st.floats(0.0, 1.0),
)
def test_hand_made_scenes_round_trip(
    red: tuple[float, float, float] | None, range_value: float | None
) -> None:
    space = ArenaEnv().observation_space
    percepts: dict[str, Blob | Sensor] = {}
    if red is not None:
        percepts["Red"] = Blob(*red)
    if range_value is not None:
        percepts["range"] = Sensor(range_value)
    scene = Scene(percepts)
    observation = scene_to_observation(scene, space)
    assert space.contains(observation)
    assert observation_to_scene(observation) == scene


def test_scene_to_observation_refuses_what_does_not_fit() -> None:
    space = ArenaEnv().observation_space
    with pytest.raises(SceneError, match="'rand1' has no place"):
        scene_to_observation(Scene({"rand1": Sensor(0.5)}), space)
    with pytest.raises(SceneError, match="'Red' should be a blob"):
        scene_to_observation(Scene({"Red": Sensor(0.5)}), space)


def test_info_keys() -> None:
    env = ArenaEnv()
    _, info = env.reset(seed=0)
    assert set(info) == {"pose", "on_platform", "step", "scene"}
    assert info["pose"] == (0.5, 0.5, math.radians(45))
    assert info["step"] == 0
    info = env.step(0)[4]
    assert info["step"] == 1
    env.reset()
    assert env.step(0)[4]["step"] == 2  # the step counter runs across episodes
    env.reset(seed=0)
    assert env.global_step == 0  # a seeded reset starts a new run


def test_platform_reward_and_termination() -> None:
    config = ArenaConfig(noise=NoiseConfig(slip=0.0, range=0.0))
    env = ArenaEnv(config)
    _, info = env.reset(seed=0, options={"start": (1.0, 1.5, 0.0), "platform": (1.4, 1.5)})
    assert not info["on_platform"]
    assert env.platform == (1.4, 1.5, 0.15)
    _, reward, terminated, truncated, info = env.step(0)
    assert (reward, terminated, truncated, info["on_platform"]) == (0.0, False, False, False)
    _, reward, terminated, truncated, info = env.step(0)
    assert (reward, terminated, truncated, info["on_platform"]) == (1.0, True, False, True)
    assert "platform" not in info["scene"]
    # The new start and platform hold for the next episodes too.
    _, info = env.reset()
    assert info["pose"] == (1.0, 1.5, 0.0)


def test_no_platform_never_terminates() -> None:
    env = ArenaEnv(ArenaConfig(platform=None, start=QUIET.start))
    env.reset(seed=0, options={"start": (1.5, 1.5, 0.0)})
    for _ in range(10):
        _, reward, terminated, _, info = env.step(3)
        assert (reward, terminated, info["on_platform"]) == (0.0, False, False)


def test_reset_options_are_checked() -> None:
    env = ArenaEnv()
    with pytest.raises(ConfigError, match="start: the robot does not fit"):
        env.reset(options={"start": (0.0, 1.0, 0.0)})
    with pytest.raises(ConfigError, match=r"platform: .* is outside the arena"):
        env.reset(options={"platform": (3.0, 1.0)})
    with pytest.raises(ConfigError, match="unknown option 'goal'"):
        env.reset(options={"goal": (1.0, 1.0)})
    env.reset(options={"platform": None})
    assert env.platform is None


def test_range_sensor_reads_distance_ahead_clipped() -> None:
    env = ArenaEnv(QUIET)
    _, info = env.reset(seed=0, options={"start": (1.0, 1.5, math.pi / 2)})
    reading = info["scene"]["range"]
    assert isinstance(reading, Sensor)
    assert reading.value == pytest.approx(0.4)
    _, info = env.reset(options={"start": (1.0, 0.2, math.pi / 2)})
    assert info["scene"]["range"] == Sensor(1.0)


def test_scene_at_and_camera_image() -> None:
    env = ArenaEnv()
    env.reset(seed=0)
    before = env.pose
    image = env.camera_image()
    goal = env.scene_at((1.0, 1.7, math.pi / 2))
    assert env.pose == before
    assert np.array_equal(env.camera_image(), image)
    assert goal == env.scene_at((1.0, 1.7, math.pi / 2))
    assert set(goal) == {"Red", "White", "range"}
    assert image.shape == (48, 64, 3)
    assert env.render() is None


def test_actions_from_the_config() -> None:
    config = ArenaConfig(actions=("forward", "left-big", "stay"))
    env = ArenaEnv(config)
    assert env.action_names == ("forward", "left-big", "stay")
    assert env.action_space == gym.spaces.Discrete(3)
    env.reset(seed=0)
    start = env.pose
    assert env.step(2)[4]["pose"] == start
    with pytest.raises(ConfigError, match=r"^action: 3 is not in 0 to 2$"):
        env.step(3)
    env.step(np.int64(1))
    env.step(np.array(1))  # a policy's predict() returns a 0-d array
    assert env.action_space.contains(np.int64(2))


@pytest.mark.parametrize(
    ("action", "kind"),
    [
        (1.5, "float"),
        ("1", "str"),
        (True, "bool"),
        (np.float64(1.0), "float64"),
        (np.bool_(True), "bool"),
        (None, "NoneType"),
        (np.array([1]), "ndarray"),
    ],
)
def test_step_refuses_what_is_not_an_index(action: object, kind: str) -> None:
    # Issue 12: step(1.5), step("1") and step(True) were truncated to an index silently.
    env = ArenaEnv(faults="swap-left-right")
    env.reset(seed=0)
    with pytest.raises(
        ConfigError, match=rf"^action: expected an integer 0 to 3, got .* \(a {kind};"
    ):
        env.step(action)  # type: ignore[arg-type]
    assert env.global_step == 0  # nothing ran


@pytest.mark.parametrize(
    ("options", "message"),
    [
        ({"start": "abc"}, "reset options: start: expected (x, y, heading_rad), got 'abc'"),
        ({"start": ("a", "b", "c")}, "reset options: start: expected a number, got 'a'"),
        ({"start": (1.0, float("nan"), 0.0)}, "reset options: start: expected a finite number"),
        ({"start": (1.0, 1.0, True)}, "reset options: start: expected a number, got True"),
        ({"start": 5}, "reset options: start: expected (x, y, heading_rad), got 5"),
        ({"platform": "xy"}, "reset options: platform: expected (x, y), (x, y, radius) or None"),
        ({"platform": (1.0, 1.0, float("inf"))}, "reset options: platform: expected a finite"),
        ({"platform": (1.0, 1.0, -1)}, "reset options: platform: the radius must be positive"),
        ({1: 2}, "reset options: unknown option '1'"),
        ("start", "reset options: expected a dict, got 'start'"),
    ],
)
def test_reset_options_are_one_sbl_error(options: Any, message: str) -> None:
    env = ArenaEnv()
    with pytest.raises(SblError) as caught:
        env.reset(seed=0, options=options)
    assert str(caught.value).startswith(message)
    assert isinstance(caught.value, ValueError)  # callers catching ValueError still do


@pytest.mark.parametrize(
    "pose",
    [
        (float("nan"), 1.0, 0.0),
        (1.0, 1.0, float("inf")),
        (-0.1, 1.0, 0.0),
        (1.0, 2.5, 0.0),
        (1.0, 1.0),
        "abc",
        (1.0, "1", 0.0),
    ],
)
def test_scene_at_refuses_nan_and_poses_outside_the_arena(pose: Any) -> None:
    env = ArenaEnv(faults="constant-sensors=1,rotate-camera=180")
    env.reset(seed=0)
    with pytest.raises(ConfigError, match=r"^scene_at: pose: "):
        env.scene_at(pose)
    # The edges of the room are inside it: a platform may sit closer to a wall than the body.
    assert "range" in env.scene_at((0.0, 2.0, 1.0))


def test_platform_can_be_resized_and_brought_back() -> None:
    env = ArenaEnv(ArenaConfig(platform=None))
    env.reset(seed=0, options={"platform": (1.0, 1.0)})
    assert env.platform == (1.0, 1.0, 0.15)
    env.reset(options={"platform": (1.2, 1.0, 0.3)})
    assert env.platform == (1.2, 1.0, 0.3)
    env.reset(options={"platform": (0.5, 0.5)})
    assert env.platform == (0.5, 0.5, 0.3)


def test_random_sensors_do_not_change_the_world_they_are_added_to() -> None:
    # The fault sensors have a generator of their own: same seed, same slips with or without.
    plain = ArenaEnv()
    noisy = ArenaEnv(faults=parse_faults("random-sensors=3"))
    plain.reset(seed=11)
    noisy.reset(seed=11)
    readings = set()
    for step in range(50):
        action = step % 4
        *_, info_plain = plain.step(action)
        *_, info_noisy = noisy.step(action)
        assert info_plain["pose"] == info_noisy["pose"]
        assert info_noisy["scene"].without("rand1", "rand2", "rand3") == info_plain["scene"]
        readings.add(info_noisy["scene"]["rand1"].value)
    assert len(readings) == 50


def test_import_sbl_registers_the_arena_with_an_episode_limit() -> None:
    # A fresh interpreter: importing sbl alone (not sbl.arena) registers the id.
    code = (
        "import sys, gymnasium, sbl\n"
        "env = gymnasium.make('sbl/Arena-v0')\n"
        "assert 'sbl.arena' in sys.modules and type(env.unwrapped).__name__ == 'ArenaEnv'\n"
        "print(env.spec.max_episode_steps)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == str(MAX_EPISODE_STEPS) == "300"
    assert gym.spec(sbl.arena.ENV_ID).max_episode_steps == MAX_EPISODE_STEPS


def test_registered_episodes_end_at_the_limit() -> None:
    env = gym.make("sbl/Arena-v0", config={"platform": {"x": 1.8, "y": 1.8}})
    env.reset(seed=0, options={"start": (0.3, 0.3, math.pi)})
    ends = [env.step(0)[2:4] for _ in range(MAX_EPISODE_STEPS)]
    assert ends[-1] == (False, True)
    assert not any(terminated or truncated for terminated, truncated in ends[:-1])


def test_config_is_a_config_a_mapping_or_a_file(tmp_path: Path) -> None:
    mapping = {"camera": {"width": 32, "height": 24}, "actions": ["left"]}
    want = ArenaConfig.from_mapping(mapping)
    toml = tmp_path / "arena.toml"
    toml.write_text('actions = ["left"]\n[camera]\nwidth = 32\nheight = 24\n', encoding="utf-8")
    as_json = tmp_path / "arena.json"
    as_json.write_text(json.dumps(mapping), encoding="utf-8")
    for config in (want, mapping, str(toml), toml, str(as_json)):
        env = gym.make("sbl/Arena-v0", config=config)
        assert env.unwrapped.config == want  # type: ignore[attr-defined]
        assert env.action_space == gym.spaces.Discrete(1)
        assert env.reset(seed=0)[1]["scene"]
    (tmp_path / "arena.txt").write_text("actions = []\n", encoding="utf-8")
    with pytest.raises(ConfigError, match=r"arena.txt: expected a \.toml or \.json file"):
        ArenaEnv(config=str(tmp_path / "arena.txt"))
    with pytest.raises(ConfigError, match="expected an ArenaConfig, a mapping or a path"):
        ArenaEnv(config=3)  # type: ignore[arg-type]
    with pytest.raises(ConfigError, match="unknown"):
        gym.make("sbl/Arena-v0", config={"camera": {"colour": "red"}})


def test_faults_can_be_given_as_their_spec() -> None:
    env = gym.make("sbl/Arena-v0", faults="constant-sensors=2@1")
    assert env.unwrapped.faults == parse_faults("constant-sensors=2@1")  # type: ignore[attr-defined]
    assert "const2" not in env.reset(seed=0)[1]["scene"]
    assert env.step(0)[4]["scene"]["const2"] == Sensor(2.0)


def test_observation_space_for_is_the_envs() -> None:
    for faults in ("", "constant-sensors=2,random-sensors=1@5,rotate-camera=90"):
        assert (
            observation_space_for(QUIET, parse_faults(faults))
            == ArenaEnv(QUIET, faults=faults).observation_space
        )


def test_an_async_vector_env_steps_and_closes() -> None:
    # Every info carries a Scene, which has to cross process boundaries.
    faults = "random-sensors=1"
    envs = gym.make_vec("sbl/Arena-v0", num_envs=4, vectorization_mode="async", faults=faults)
    same = gym.make_vec("sbl/Arena-v0", num_envs=4, vectorization_mode="sync", faults=faults)
    try:
        # A vector env takes one seed per env (its stubs say int only).
        observations, infos = envs.reset(seed=[0, 1, 2, 3])  # type: ignore[arg-type]
        expected, _ = same.reset(seed=[0, 1, 2, 3])  # type: ignore[arg-type]
        for _ in range(5):
            actions = np.array([0, 1, 2, 3])
            observations, _, _, _, infos = envs.step(actions)
            expected, *_ = same.step(actions)
            assert data_equivalence(observations, expected, exact=True)
        singles = list(gym.vector.utils.iterate(envs.observation_space, observations))
        assert len(singles) == 4
        for index, single in enumerate(singles):
            assert observation_to_scene(single) == infos["scene"][index]
            assert "rand1" in infos["scene"][index]
        assert len({scene["rand1"] for scene in infos["scene"]}) == 4
    finally:
        envs.close()
        same.close()
    assert envs.closed


def test_flattened_arena_infos_deep_copy_as_rl_libraries_need() -> None:
    env = FlattenObservation(gym.make("sbl/Arena-v0"))
    observation, info = env.reset(seed=0)
    assert env.observation_space.contains(observation)
    observation, _, _, _, info = env.step(0)
    assert observation.shape == env.observation_space.shape
    copied = copy.deepcopy(info)
    assert copied["scene"] == info["scene"]
    assert pickle.loads(pickle.dumps(info))["scene"] == info["scene"]


def test_the_trace_keeps_the_latest_poses_in_order_in_16_bytes_each() -> None:
    # Issue 32: the trace was a deque of tuples, ~110 bytes a pose up to 100,000 of them.
    from sbl.arena.world import Trace

    trace = Trace(-1.0, -1.0, capacity=100)
    for k in range(250):  # through every doubling, then round the ring twice
        trace.append(float(k), float(-k))
        assert len(trace) == min(k + 2, 100)
    assert trace.points() == [(float(k), float(-k)) for k in range(150, 250)]
    assert trace._points.nbytes == 100 * 16  # the bound is the point
