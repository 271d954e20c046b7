"""Environments that misbehave: one line naming the env and the call, exit 2, the log so far kept.

Issue 32: an env that raised in ``step()`` was a traceback, the old 4-tuple API a ``ValueError``
from inside the adapter, a float image read as black, a wrapper that needs arguments a
``TypeError``.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
import pytest
from gymnasium import spaces
from misbehaving_envs import FAILS_AT, PALETTE, FloatImage, StepRaises, Walk

from sbl.adapters import SceneAdapter, discover_palette
from sbl.arena.perception import Perceiver
from sbl.cli import main
from sbl.errors import EnvError, SceneError
from sbl.io import INCOMPLETE


def refused(argv: list[str], out: Path, capsys: pytest.CaptureFixture[str]) -> str:
    with pytest.raises(SystemExit) as caught:
        main(["run", *argv, "--max-actions", "20", "--trials", "1", "--out", str(out)])
    assert caught.value.code == 2
    printed = capsys.readouterr()
    lines = printed.err.splitlines()
    assert len(lines) == 1 and lines[0].startswith("sbl: error: "), printed.err
    return lines[0].removeprefix("sbl: error: ")


@pytest.mark.parametrize(
    ("env_id", "line"),
    [
        (
            "StepRaises-v0",
            f"the environment StepRaises-v0: at step {FAILS_AT}, step() raised RuntimeError: "
            "motor driver lost\\non /dev/ttyUSB0",
        ),
        ("ResetRaises-v0", "the environment ResetRaises-v0: reset() raised OSError: no camera"),
        (
            "OldStep-v0",
            "the environment OldStep-v0: at step 1, step() returned 4 values (the old gym API's "
            "observation, reward, done, info?), not Gymnasium's observation, reward, terminated, "
            "truncated, info",
        ),
        (
            "OldReset-v0",
            "the environment OldReset-v0: reset() returned one ndarray, not Gymnasium's "
            "(observation, info): the old gym API? Wrap it for Gymnasium (shimmy's "
            "GymV21CompatibilityV0)",
        ),
        (
            "FloatImage-v0",
            "the environment FloatImage-v0: the observation of reset is a float32 image of "
            "(6, 12, 3), outside its observation space Box(0, 255, (6, 12, 3), uint8)",
        ),
        (
            "Resized-v0",
            "the environment Resized-v0: the observation of step 3 is a uint8 image of "
            "(12, 12, 3), outside its observation space Box(0, 255, (6, 12, 3), uint8)",
        ),
        (
            "NanReward-v0",
            "the environment NanReward-v0: at step 3, step() returned the reward nan: a finite "
            "number is the goal signal",
        ),
        (
            "StringReward-v0",
            "the environment StringReward-v0: at step 1, step() returned the reward '1': a "
            "finite number is the goal signal",
        ),
        (
            "InitRaises-v0",
            "--env misbehaving_envs:InitRaises-v0: making it raised RuntimeError: no robot on "
            "/dev/ttyUSB0",
        ),
    ],
)
def test_an_env_that_misbehaves_is_one_line_naming_it_and_the_call(
    env_id: str, line: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["--env", f"misbehaving_envs:{env_id}", "--palette", PALETTE]
    assert refused(argv, tmp_path / "run", capsys) == line


def test_a_run_whose_env_fails_keeps_its_log_so_far_marked_incomplete(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "run"
    refused(["--env", "misbehaving_envs:StepRaises-v0", "--palette", PALETTE], out, capsys)
    assert (out / INCOMPLETE).is_file()
    assert not (out / "log.jsonl").exists() and not (out / "summary.json").exists()
    (partial,) = out.glob(".log.jsonl.*.partial")
    lines = [json.loads(text) for text in partial.read_text(encoding="utf-8").splitlines()]
    # Every step before the one that failed, each with its scene and action.
    assert len(lines) == FAILS_AT - 1
    assert all(line["action"] in ("0", "1") and "Red" in line["scene"] for line in lines)


@pytest.mark.parametrize(
    ("wrapper", "line"),
    [
        (
            "misbehaving_envs:not_a_wrapper",
            "--wrapper misbehaving_envs:not_a_wrapper: is a function, not a Gymnasium Wrapper "
            "class",
        ),
        (
            "misbehaving_envs:Walk",
            "--wrapper misbehaving_envs:Walk: is the class Walk, not a Gymnasium Wrapper class",
        ),
        (
            "misbehaving_envs:NeedsArguments",
            "--wrapper misbehaving_envs:NeedsArguments: cannot wrap misbehaving_envs:Walk-v0 "
            "with it alone (NeedsArguments.__init__() missing 1 required positional argument: "
            "'colour'); --wrapper takes wrappers that need no arguments",
        ),
        (
            "misbehaving_envs:WrapperRaises",
            "--wrapper misbehaving_envs:WrapperRaises: wrapping misbehaving_envs:Walk-v0 raised "
            "KeyError: 'needs a Dict observation'",
        ),
    ],
)
def test_a_wrapper_that_is_none_or_needs_arguments_is_one_line(
    wrapper: str, line: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    argv = ["--env", "misbehaving_envs:Walk-v0", "--wrapper", wrapper, "--palette", PALETTE]
    assert refused(argv, tmp_path / "run", capsys) == line
    assert not (tmp_path / "run").exists()  # refused before the run folder is made


def test_a_typo_of_an_installed_package_is_no_advice_to_install_it(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    pytest.importorskip("minigrid")
    line = refused(["--env", "minigird:MiniGrid-Empty-6x6-v0"], tmp_path / "run", capsys)
    assert line == (
        "--env minigird:MiniGrid-Empty-6x6-v0: there is no module 'minigird': did you mean "
        "'minigrid'? (it is installed)"
    )


def test_the_well_behaved_walk_runs(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "run"
    main(["run", "--env", "misbehaving_envs:Walk-v0", "--palette", PALETTE, "--max-actions",
          "20", "--trials", "1", "--out", str(out)])  # fmt: skip
    capsys.readouterr()
    assert not (out / INCOMPLETE).exists()
    assert len((out / "log.jsonl").read_text(encoding="utf-8").splitlines()) == 21


def test_the_adapter_refuses_what_breaks_its_own_space_in_the_library_too() -> None:
    palette = {"Red": (255, 0, 0), "Black": (0, 0, 0)}
    with pytest.raises(EnvError, match=r"^the environment FloatImage: the observation of reset"):
        SceneAdapter(FloatImage(), palette).reset(seed=0)
    with pytest.raises(EnvError, match=r"^the environment FloatImage: the observation of reset"):
        discover_palette(FloatImage())  # finding the palette looks at the same images
    env = SceneAdapter(StepRaises(), palette, min_pixels=1)
    env.reset(seed=0)
    for _ in range(FAILS_AT - 1):
        env.step(0)
    with pytest.raises(EnvError) as caught:
        env.step(0)
    assert str(caught.value).startswith("the environment StepRaises: at step 5, step() raised")
    assert isinstance(caught.value.__cause__, RuntimeError)  # the env's own error, for debugging


class WildSensor(Walk):
    """A Dict observation whose Discrete(4) direction reads 7 from step 2 on."""

    observation_space = spaces.Dict(  # type: ignore[assignment]
        {"image": Walk.observation_space, "direction": spaces.Discrete(4)}
    )

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        image, info = super().reset(seed=seed)
        return {"image": image, "direction": 0}, info

    def step(self, action: Any) -> Any:
        image, *rest = super().step(action)
        return ({"image": image, "direction": 7 if self.t >= 2 else 1}, *rest)


def test_a_sensor_outside_its_own_space_is_refused_at_its_step() -> None:
    env = SceneAdapter(WildSensor(), {"Red": (255, 0, 0), "Black": (0, 0, 0)}, min_pixels=1)
    assert env.reset(seed=0)[1]["scene"]["direction"].value == 0
    assert env.step(0)[4]["scene"]["direction"].value == 1
    with pytest.raises(EnvError) as caught:
        env.step(0)
    assert str(caught.value) == (
        "the environment WildSensor: the observation of step 2: 'direction' is 7.0, outside its "
        "observation space Discrete(4)"
    )


def test_perception_refuses_images_that_are_not_8_bit() -> None:
    perceiver = Perceiver(np.array([(255, 0, 0), (0, 0, 0)], np.uint8), ("Red", "Black"), 1)
    red = np.zeros((4, 4, 3), np.uint8)
    red[..., 0] = 255
    assert perceiver.perceive(red)["Red"].size == 16
    for image, dtype in ((red / 255.0, "float64"), (red.astype(np.uint16) * 257, "uint16")):
        with pytest.raises(
            SceneError, match=rf"^image: expected 8-bit pixels \(uint8\), got {dtype}$"
        ):
            perceiver.perceive(image)  # type: ignore[arg-type]


def test_an_env_that_behaves_stays_registered_for_gymnasium() -> None:
    assert isinstance(gym.make("misbehaving_envs:Walk-v0").unwrapped, Walk)
