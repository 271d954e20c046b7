"""The SBL agent on environments other than the arena: plain Gymnasium envs, MiniGrid, ``--env``."""

from __future__ import annotations

import json
import math
import statistics
import warnings
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from gymnasium.utils.env_checker import check_env

from sbl.adapters import SceneAdapter, action_names_of, discover_palette, parse_palette
from sbl.agent import build_agent
from sbl.arena import ArenaConfig, ArenaEnv
from sbl.arena.oracle import arena_oracle
from sbl.baselines import make_agent
from sbl.cli import main
from sbl.errors import ConfigError
from sbl.percepts import Blob, Sensor
from sbl.runner import run_trial
from sbl.wrappers import ConstantSensors, RotateCamera

minigrid = pytest.importorskip("minigrid")

RED, GREEN, BLACK = (255, 0, 0), (0, 255, 0), (0, 0, 0)


class Strip(gym.Env[np.ndarray, np.int64]):
    """An ordinary Gymnasium env, nothing of the arena's: a red spot on a 6×12 picture.

    Action 0 moves the spot one column right, 1 one left; in the last column the reward is 0.5
    and the episode ends (a reward below 1, as MiniGrid pays for a slow arrival). Action 2 in the
    first column ends the episode with no reward (a pit).
    """

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012
    observation_space = spaces.Box(0, 255, (6, 12, 3), np.uint8)
    action_space = spaces.Discrete(3)

    def __init__(self) -> None:
        self.column = 0

    def _image(self) -> np.ndarray:
        image = np.zeros((6, 12, 3), dtype=np.uint8)
        image[:, -1] = GREEN
        image[2:4, self.column] = RED
        return image

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        self.column = 0
        return self._image(), {}

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if int(action) == 2:
            return self._image(), 0.0, self.column == 0, False, {}
        self.column = min(11, max(0, self.column + (1 if int(action) == 0 else -1)))
        done = self.column == 11
        return self._image(), 0.5 if done else 0.0, done, False, {}


def strip(**kwargs: Any) -> SceneAdapter:
    return SceneAdapter(Strip(), {"Red": RED, "Green": GREEN, "Black": BLACK}, **kwargs)


class Script:
    name = "script"

    def __init__(self, actions: list[str]) -> None:
        self.actions = actions

    def begin_trial(self, scene: Any, info: Any, goal: Any) -> None:
        pass

    def act(self, scene: Any, info: Any) -> str:
        return self.actions.pop(0)

    def observe(self, before: Any, action: Any, after: Any, reward: float, info: Any) -> None:
        pass

    def end_trial(self, reached: bool) -> None:
        pass


def test_the_adapter_perceives_images_with_the_projects_perception() -> None:
    env = strip(scale=1, min_pixels=1)
    observation, info = env.reset(seed=0)
    assert info["scene"]["Red"] == Blob(2.0, 0.0, 2.5)
    assert info["scene"]["Green"] == Blob(6.0, 11.0, 2.5)
    assert observation in env.observation_space
    assert env.action_names == ("0", "1", "2")
    # A small image is scaled up so that a one-cell move is a move of whole pixels.
    assert strip().scale == 8
    assert strip().reset(seed=0)[1]["scene"]["Red"] == Blob(128.0, 3.5, 23.5)


def test_the_runner_needs_nothing_of_the_arenas_extras() -> None:
    result = run_trial(strip(), Script(["0"] * 11), max_actions=30, seed=0)
    assert result.reached and result.actions == 11
    assert result.oracle_actions is None and result.platform is None and result.poses == ()
    assert [entry.goal for entry in result.log] == [False] * 11 + [True]  # reward 0.5 counts
    with pytest.raises(ConfigError, match="reports no pose"):
        _ = result.start
    with pytest.raises(ConfigError, match="no scene_at"):
        run_trial(strip(), Script([]), max_actions=3, visible=True)


def test_an_episode_ended_without_the_goal_ends_the_trial_unreached() -> None:
    result = run_trial(strip(), Script(["2", "0"]), max_actions=30, seed=0)
    assert not result.reached and result.actions == 1


def test_a_plain_env_without_scenes_is_told_to_use_the_adapter() -> None:
    class Named(Strip):
        action_names = ("0", "1", "2")

    with pytest.raises(ConfigError, match="SceneAdapter"):
        run_trial(Named(), Script(["0"]), max_actions=3)
    with pytest.raises(ConfigError, match="no action_names"):
        run_trial(Strip(), Script(["0"]), max_actions=3)


def test_the_arenas_extras_are_found_through_gymnasium_wrappers() -> None:
    env = gym.make("sbl/Arena-v0")
    agent = make_agent("random", ArenaEnv().action_names, seed=0, env_config=None)
    result = run_trial(env, agent, max_actions=5, seed=0, oracle=arena_oracle(ArenaConfig()))
    assert result.oracle_actions is not None and len(result.poses) == 6
    assert run_trial(env, agent, max_actions=1, visible=True).platform is not None


def test_the_adapter_passes_check_env_and_faults_apply_to_it() -> None:
    env = SceneAdapter(gym.make("MiniGrid-Empty-6x6-v0").unwrapped)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        warnings.filterwarnings("ignore", message=".*different from the unwrapped version")
        check_env(env, skip_render_check=True)
    faulty = ConstantSensors(RotateCamera(env, 90), 1)
    scene = faulty.reset(seed=0)[1]["scene"]
    plain = env.reset(seed=0)[1]["scene"]
    assert scene["const1"] == Sensor(1.0)
    for name, blob in plain.items():
        if isinstance(blob, Blob):  # turned counter-clockwise a quarter: (x, y) -> (y, W-1-x)
            turned = scene[name]
            assert isinstance(turned, Blob)
            space = env.observation_space
            assert isinstance(space, gym.spaces.Dict)
            blob_space = space[name]
            assert isinstance(blob_space, gym.spaces.Dict)
            x_space = blob_space["x"]
            assert isinstance(x_space, gym.spaces.Box)
            side = x_space.high[0]
            assert (turned.x, turned.y) == pytest.approx((blob.y, side - 1 - blob.x))


def test_minigrids_palette_and_action_names_are_its_own() -> None:
    raw = gym.make("MiniGrid-Empty-6x6-v0")
    assert action_names_of(raw)[:3] == ("left", "right", "forward")
    # The grid codes of empty floor, wall and goal: few values, each a class.
    assert sorted(discover_palette(raw).values()) == [(1, 0, 0), (2, 5, 0), (8, 1, 0)]
    # ... named by what they are, from MiniGrid's own object table.
    assert discover_palette(raw) == {"Wall": (2, 5, 0), "Empty": (1, 0, 0), "Goal": (8, 1, 0)}
    doors = discover_palette(gym.make("MiniGrid-DoorKey-5x5-v0"))
    assert {"Goal", "Wall", "YellowKey", "YellowDoorLocked"} <= set(doors)
    rgb = minigrid.wrappers.RGBImgPartialObsWrapper(gym.make("MiniGrid-Empty-6x6-v0"))
    found = discover_palette(rgb)
    # Rendered pixels: the goal's green and the agent's red (lightened where the agent sees)
    # are among the classes, the anti-aliased edges between colours are not.
    assert (76, 255, 76) in found.values() and (255, 76, 76) in found.values()
    assert len(found) <= 6
    assert parse_palette("Goal=#4cff4c") == {"Goal": (76, 255, 76)}


def later_trials(agent_name: str, seed: int, trials: int = 8) -> list[int]:
    env = SceneAdapter(gym.make("MiniGrid-Empty-6x6-v0"), actions=("left", "right", "forward"))
    if agent_name == "sbl":
        agent: Any = build_agent(env.action_names, seed=seed)
    else:
        agent = make_agent("random", env.action_names, seed=seed, env_config=None)
    results = [
        run_trial(env, agent, max_actions=200, seed=seed if k == 0 else None) for k in range(trials)
    ]
    return [t.actions for t in results[1:]]


def test_sbl_learns_minigrid_better_than_chance() -> None:
    # After its first trial the agent heads for where the reward came; a random walk does not.
    # (The shortest path is 7 actions; MiniGrid ends an episode after 144.) Only "better": on
    # 15 seeds of 3 trials the general agent's later trials took a median of 56 (with the
    # random stream it shared at 3a9120d) and 73 (with its parts' own streams) against random's
    # 74.5, so the 3x this test once asserted on seeds 0-2 was those seeds' luck.
    sbl = [n for seed in (0, 1, 2) for n in later_trials("sbl", seed)]
    chance = [n for seed in (0, 1, 2) for n in later_trials("random", seed)]
    assert statistics.median(sbl) < statistics.median(chance)


def test_sbl_run_env_on_minigrid(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    main(
        [
            "run",
            "--env",
            "MiniGrid-Empty-6x6-v0",
            "--actions",
            "left,right,forward",
            "--faults",
            "constant-sensors=1",
            "--trials",
            "2",
            "--out",
            str(tmp_path),
            "--json",
        ]
    )
    printed = capsys.readouterr()
    (line,) = printed.out.splitlines()  # --json: the summary alone on stdout, the rest on stderr
    summary = json.loads(line)
    assert [t["oracle_actions"] for t in summary["trials"]] == [None, None]
    assert summary["rules"] > 0
    assert printed.err.startswith("trial 1: ") and "shortest possible" not in printed.err
    assert json.loads((tmp_path / "summary.json").read_text(encoding="utf-8")) == summary
    assert not (tmp_path / "trace.png").exists()
    assert (tmp_path / "learning.png").exists()
    log = [json.loads(line) for line in (tmp_path / "log.jsonl").read_text().splitlines()]
    assert all("const1" in line["scene"] for line in log)
    assert any(line.get("goal") for line in log) == any(t["reached"] for t in summary["trials"])


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--env", "CartPole-v1"], "must be an H×W×3 uint8 image"),
        (["--env", "Nowhere-v0"], "no package 'nowhere' to register it: name the package"),
        (["--env", "MiniGrid-Empty-6x6-v0", "--goal", "visible"], "the goal is the environment"),
        (["--env", "MiniGrid-Empty-6x6-v0", "--actions", "jump"], "unknown action 'jump'"),
        (["--palette", "A=#000000"], "--palette is for --env"),
    ],
)
def test_sbl_run_env_errors_are_one_line(
    argv: list[str], message: str, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["run", *argv, "--out", str(tmp_path)])
    assert caught.value.code == 2
    error = capsys.readouterr().err.strip()
    assert message in error and "\n" not in error
    assert math.isfinite(len(error))
