"""The fault wrappers of ``sbl.wrappers``: on CartPole, on images, on the arena, as its faults."""

import re
import warnings
from collections.abc import Callable
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env, data_equivalence

from sbl.arena import ArenaEnv
from sbl.arena.config import ArenaConfig, NoiseConfig
from sbl.errors import ConfigError
from sbl.percepts import Sensor
from sbl.wrappers import ConstantSensors, RandomSensors, RotateCamera, SwapActions

QUIET = ArenaConfig(noise=NoiseConfig(slip=0.0, range=0.0))


class Picture(gym.Env[np.ndarray, np.int64]):
    """A 6×8 RGB image with one red pixel that action 0 moves right and action 1 moves down."""

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012

    def __init__(self, height: int = 6, width: int = 8, as_dict: bool = False) -> None:
        self.height, self.width, self.as_dict = height, width, as_dict
        image = spaces.Box(0, 255, (height, width, 3), np.uint8)
        self.observation_space: spaces.Space[Any] = (
            spaces.Dict({"image": image, "direction": spaces.Discrete(4)}) if as_dict else image
        )
        self.action_space = spaces.Discrete(2)
        self.spot = (0, 0)

    def _observation(self) -> Any:
        image = np.zeros((self.height, self.width, 3), dtype=np.uint8)
        image[self.spot] = (255, 0, 0)
        return {"image": image, "direction": np.int64(0)} if self.as_dict else image

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        self.spot = (int(self.np_random.integers(self.height)), 0)
        return self._observation(), {}

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        row, col = self.spot
        self.spot = (row, (col + 1) % self.width) if action == 0 else ((row + 1) % self.height, col)
        return self._observation(), 0.0, False, False, {}


def check_warnings(env: gym.Env[Any, Any]) -> set[str]:
    """What Gymnasium's checker warns about, but that it was handed a wrapper."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    return {str(w.message) for w in caught} - {
        str(w.message) for w in caught if "different from the unwrapped version" in str(w.message)
    }


def checked(env: gym.Env[Any, Any]) -> None:
    """The checker passes and warns of nothing the environment beneath does not warn of itself."""
    assert check_warnings(env) <= check_warnings(env.unwrapped)


FAULTS: list[Callable[[gym.Env[Any, Any]], gym.Env[Any, Any]]] = [
    lambda env: ConstantSensors(env, 2),
    lambda env: ConstantSensors(env, 1, start_step=3),
    lambda env: RandomSensors(env, 2),
    lambda env: RandomSensors(env, 1, seed=4, start_step=2),
    lambda env: SwapActions(env, 0, 1),
    lambda env: SwapActions(env, 1, 0, start_step=5),
]


@pytest.mark.parametrize("fault", FAULTS)
def test_faults_pass_check_env_on_cartpole(fault: Callable[[gym.Env[Any, Any]], Any]) -> None:
    checked(fault(gym.make("CartPole-v1").unwrapped))


@pytest.mark.parametrize(
    "fault", [*FAULTS, lambda env: RotateCamera(env, 90), lambda env: RotateCamera(env, 180, 4)]
)
def test_faults_pass_check_env_on_the_arena(fault: Callable[[gym.Env[Any, Any]], Any]) -> None:
    checked(fault(gym.make("sbl/Arena-v0").unwrapped))


@pytest.mark.parametrize("as_dict", [False, True])
def test_rotate_camera_passes_check_env_on_images(as_dict: bool) -> None:
    checked(RotateCamera(Picture(as_dict=as_dict), 270))
    checked(RotateCamera(Picture(as_dict=as_dict), 180, start_step=2))


def run(env: gym.Env[Any, Any], actions: list[int], seed: int) -> list[Any]:
    records: list[Any] = [env.reset(seed=seed)]
    records.extend(env.step(action) for action in actions)
    return records


def test_sensors_are_appended_to_a_box_numbered_on_and_zero_before_their_start() -> None:
    plain = gym.make("CartPole-v1").unwrapped
    env = ConstantSensors(ConstantSensors(gym.make("CartPole-v1").unwrapped, 2), 1, start_step=2)
    assert env.names == ("const3",)
    assert env.observation_space.shape == (7,)
    assert env.observation_space.dtype == np.float32
    got = run(env, [0, 1, 0], seed=7)
    want = run(plain, [0, 1, 0], seed=7)
    for (g, *_), (w, *_) in zip(got, want, strict=True):
        assert np.array_equal(g[:4], w)
        assert g in env.observation_space
    assert [g[0][4:].tolist() for g in got] == [[1, 2, 0], [1, 2, 0], [1, 2, 3], [1, 2, 3]]


def test_random_sensors_have_a_generator_of_their_own() -> None:
    actions = [0, 1, 1, 0, 1, 0, 0, 1] * 3
    want = run(gym.make("CartPole-v1").unwrapped, actions, seed=3)
    first = run(RandomSensors(gym.make("CartPole-v1").unwrapped, 2), actions, seed=3)
    again = run(RandomSensors(gym.make("CartPole-v1").unwrapped, 2), actions, seed=3)
    other = run(RandomSensors(gym.make("CartPole-v1").unwrapped, 2), actions, seed=4)
    mixed = run(RandomSensors(gym.make("CartPole-v1").unwrapped, 2, seed=9), actions, seed=3)
    # The world is untouched: the same seed gives CartPole's own run, sensors or not.
    for (f, *f_rest), (w, *w_rest) in zip(first, want, strict=True):
        assert np.array_equal(f[:4], w)
        assert f_rest == w_rest
    readings = [record[0][4:] for record in first]
    assert all(((r >= 0) & (r < 1)).all() for r in readings)
    assert len({float(v) for r in readings for v in r}) == 2 * len(readings)
    assert all(data_equivalence(a, b, exact=True) for a, b in zip(first, again, strict=True))
    assert not np.array_equal(first[0][0], other[0][0])
    assert not np.array_equal(first[0][0], mixed[0][0])


def test_sensors_are_new_keys_of_a_dict() -> None:
    env = ConstantSensors(RandomSensors(Picture(as_dict=True), 1, start_step=1), 2)
    assert isinstance(env.observation_space, spaces.Dict)
    assert set(env.observation_space.spaces) == {"image", "direction", "rand1", "const1", "const2"}
    observation, _ = env.reset(seed=0)
    assert observation in env.observation_space
    assert observation["rand1"].tolist() == [0.0]  # not yet started
    assert observation["const2"].tolist() == [2.0]
    observation = env.step(0)[0]
    assert 0 < observation["rand1"][0] < 1


def test_swap_actions_swaps_from_its_start() -> None:
    actions = [0, 0, 1, 0, 1, 1]
    swapped = run(SwapActions(gym.make("CartPole-v1").unwrapped, 0, 1, start_step=2), actions, 5)
    want = run(gym.make("CartPole-v1").unwrapped, [0, 0, 0, 1, 0, 0], seed=5)
    assert all(data_equivalence(a, b, exact=True) for a, b in zip(swapped, want, strict=True))


@pytest.mark.parametrize("degrees", [90, 180, 270])
def test_rotate_camera_turns_the_image_from_its_start(degrees: int) -> None:
    # A square image can be turned mid-run; the turn is numpy's counter-clockwise rot90.
    env = RotateCamera(Picture(height=6, width=6), degrees, start_step=2)
    got = run(env, [0, 1, 0], seed=2)
    want = run(Picture(height=6, width=6), [0, 1, 0], seed=2)
    turns = [0, 0, degrees // 90, degrees // 90]
    for (g, *_), (w, *_), k in zip(got, want, turns, strict=True):
        assert np.array_equal(g, np.rot90(w, k=k))


def test_a_quarter_turn_of_a_wide_image_has_the_turned_shape_from_the_start() -> None:
    env = RotateCamera(Picture(as_dict=True), 90)
    assert isinstance(env.observation_space, spaces.Dict)
    assert env.observation_space["image"].shape == (8, 6, 3)
    observation, _ = env.reset(seed=0)
    assert observation["image"].shape == (8, 6, 3)
    with pytest.raises(ConfigError, match="use start_step=0"):
        RotateCamera(Picture(), 90, start_step=3)


def test_bad_arguments_are_config_errors() -> None:
    cartpole = gym.make("CartPole-v1").unwrapped
    with pytest.raises(ConfigError, match="n: expected a whole number >= 1"):
        ConstantSensors(cartpole, 0)
    with pytest.raises(ConfigError, match="start_step: expected a whole number >= 0"):
        RandomSensors(cartpole, 1, start_step=-1)
    with pytest.raises(ConfigError, match="degrees must be 90, 180 or 270"):
        RotateCamera(Picture(), 45)
    with pytest.raises(ConfigError, match="needs image observations"):
        RotateCamera(cartpole, 90)
    with pytest.raises(ConfigError, match="Dict observation or a 1-D Box"):
        ConstantSensors(Picture(), 1)
    with pytest.raises(ConfigError, match="2 is not an action"):
        SwapActions(cartpole, 0, 2)
    with pytest.raises(ConfigError, match="Discrete action space"):
        SwapActions(gym.make("Pendulum-v1").unwrapped, 0, 1)


def test_the_arenas_faults_are_these_wrappers() -> None:
    # ArenaEnv(faults=...) and the plain arena wrapped by hand run identically, step for step.
    config = ArenaConfig(noise=NoiseConfig(slip=0.1, range=0.02, misclassify=0.01))
    built = ArenaEnv(config, faults="constant-sensors=1@3,random-sensors=2@5,swap-left-right@4")
    left, right = built.action_names.index("left"), built.action_names.index("right")
    by_hand: gym.Env[Any, Any] = RandomSensors(
        ConstantSensors(ArenaEnv(config), 1, 3), 2, start_step=5
    )
    by_hand = SwapActions(by_hand, left, right, start_step=4)
    actions = [int(a) for a in np.random.default_rng(0).integers(4, size=40)]
    first, second = run(built, actions, seed=8), run(by_hand, actions, seed=8)
    assert all(data_equivalence(a, b, exact=True) for a, b in zip(first, second, strict=True))
    assert built.observation_space == by_hand.observation_space
    assert first[-1][-1]["scene"]["const1"] == Sensor(1.0)


def test_a_turned_arena_camera_turns_what_the_arena_perceives() -> None:
    # On the arena the wrapper turns the camera image before perception, as the fault does.
    built = ArenaEnv(QUIET, faults="rotate-camera=90@2")
    by_hand = RotateCamera(ArenaEnv(QUIET), 90, start_step=2)
    first, second = run(built, [2, 2, 0, 3], seed=1), run(by_hand, [2, 2, 0, 3], seed=1)
    assert all(data_equivalence(a, b, exact=True) for a, b in zip(first, second, strict=True))
    assert by_hand.unwrapped.camera_image().shape == (64, 48, 3)  # type: ignore[attr-defined]
    assert built.observation_space == by_hand.observation_space


# -- issue 12: what a caller hands the wrappers and the adapter is one SblError ------------------


def test_a_refused_action_is_no_step_of_the_swap_fault() -> None:
    env = SwapActions(ArenaEnv(QUIET), 2, 3, start_step=1)
    env.reset(seed=0)
    with pytest.raises(ConfigError, match=r"^action: expected an integer 0 to 3, got 1\.5"):
        env.step(1.5)
    assert env.fault_step == 0  # the fault's schedule did not move
    env.step(0)
    assert env.fault_step == 1


def test_the_scene_adapter_refuses_what_is_not_an_action_and_a_camera_before_reset() -> None:
    from sbl.adapters import SceneAdapter
    from sbl.errors import SceneError

    adapter = SceneAdapter(Picture(), {"Red": (255, 0, 0), "Black": (0, 0, 0)}, min_pixels=1)
    with pytest.raises(SceneError, match=r"^camera_image: there is no image yet: reset\(\) first"):
        adapter.camera_image()
    adapter.reset(seed=0)
    for action in (1.5, "1", True, 2):
        with pytest.raises(ConfigError, match=r"^action: "):
            adapter.step(action)  # type: ignore[arg-type]
    adapter.step(np.int64(1))
    assert adapter.camera_image().shape == (48, 64, 3)


@pytest.mark.parametrize("entry", ["minigrid.wrappers", ":Class", "module:", ".x:Y"])
def test_a_wrapper_entry_point_that_is_not_module_class_is_one_config_error(entry: str) -> None:
    from sbl.adapters import make_env

    with pytest.raises(ConfigError, match=rf"^--wrapper {re.escape(entry)}: "):
        make_env("CartPole-v1", wrappers=[entry])
