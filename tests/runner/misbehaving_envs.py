"""Small Gymnasium environments that misbehave, each one way, for ``sbl run --env`` tests.

Each is a red spot walking along a 6×12 black picture; ``misbehaving_envs:ID`` names one on the
command line (importing this module registers them).
"""

from __future__ import annotations

from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

PALETTE = "Red=#ff0000,Black=#000000"
FAILS_AT = 5


class Walk(gym.Env[np.ndarray, np.int64]):
    """Behaves: the spot moves one column a step, round the picture; never a reward."""

    metadata: dict[str, Any] = {"render_modes": []}  # noqa: RUF012
    observation_space = spaces.Box(0, 255, (6, 12, 3), np.uint8)
    action_space = spaces.Discrete(2)

    def __init__(self) -> None:
        self.t = 0

    def image(self) -> Any:
        picture = np.zeros((6, 12, 3), np.uint8)
        picture[2:4, self.t % 12] = (255, 0, 0)
        return picture

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        super().reset(seed=seed)
        self.t = 0
        return self.image(), {}

    def step(self, action: Any) -> Any:
        self.t += 1
        return self.image(), 0.0, False, False, {}


class StepRaises(Walk):
    """Its motor driver goes at step 5."""

    def step(self, action: Any) -> Any:
        if self.t + 1 == FAILS_AT:
            raise RuntimeError("motor driver lost\non /dev/ttyUSB0")
        return super().step(action)


class ResetRaises(Walk):
    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        raise OSError("no camera")


class OldStep(Walk):
    """The old gym API: observation, reward, done, info."""

    def step(self, action: Any) -> Any:
        return (*super().step(action)[:3], {})


class OldReset(Walk):
    """The old gym API: reset() gives the observation alone."""

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None) -> Any:
        return super().reset(seed=seed)[0]


class FloatImage(Walk):
    """Declares bytes, gives floats in 0..1 (cast to bytes: all black)."""

    def image(self) -> Any:
        return super().image().astype(np.float32) / 255


class Resized(Walk):
    """Its camera doubles its rows from step 3 on."""

    def image(self) -> Any:
        picture = super().image()
        return np.repeat(picture, 2, axis=0) if self.t >= 3 else picture


class NanReward(Walk):
    def step(self, action: Any) -> Any:
        observation, _, terminated, truncated, info = super().step(action)
        return observation, (float("nan") if self.t == 3 else 0.0), terminated, truncated, info


class StringReward(Walk):
    def step(self, action: Any) -> Any:
        observation, _, terminated, truncated, info = super().step(action)
        return observation, "1", terminated, truncated, info


class InitRaises(Walk):
    def __init__(self) -> None:
        raise RuntimeError("no robot on /dev/ttyUSB0")


class NeedsArguments(gym.Wrapper[Any, Any, Any, Any]):
    def __init__(self, env: gym.Env[Any, Any], colour: str) -> None:
        super().__init__(env)


class WrapperRaises(gym.Wrapper[Any, Any, Any, Any]):
    def __init__(self, env: gym.Env[Any, Any]) -> None:
        raise KeyError("needs a Dict observation")


def not_a_wrapper(env: gym.Env[Any, Any]) -> int:
    return 42


ENVS: tuple[type[Walk], ...] = (
    Walk,
    StepRaises,
    ResetRaises,
    OldStep,
    OldReset,
    FloatImage,
    Resized,
    NanReward,
    StringReward,
    InitRaises,
)
for _env in ENVS:
    if f"{_env.__name__}-v0" not in gym.registry:
        # Without Gymnasium's checker, which warns of (or trips over) some of these first.
        gym.register(
            f"{_env.__name__}-v0",
            entry_point=f"misbehaving_envs:{_env.__name__}",
            disable_env_checker=True,
        )
