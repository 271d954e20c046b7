"""``oracle``: the shortest path from the true pose, replanned every step -- the physical limit.

Privileged: it reads the true pose (``info["pose"]``) and the platform (``info["platform"]``), and
plans with the arena's noise-free breadth-first oracle. Because moves slip, it replans from the
pose actually reached after every step instead of replaying one plan. It learns nothing.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sbl.arena.config import ArenaConfig
from sbl.arena.oracle import next_action
from sbl.percepts import Scene
from sbl.seeds import sequence

__all__ = ["OracleAgent", "OracleConfig"]


@dataclass(frozen=True, slots=True)
class OracleConfig:
    """Settings of the oracle baseline."""

    radius_margin: float = 0.0
    """Metres taken off the platform radius when planning (aim a little inside the disk so slip
    at the last step does not miss it; 0 plans to the disk itself)."""


class OracleAgent:
    """Takes the first action of a noise-free shortest path from the true pose to the platform.

    When there is no platform or the oracle finds no path (it should not, in an open arena), it
    acts at random with its own generator.
    """

    name = "oracle"
    privileged_info = frozenset({"platform"})
    """It reads the platform's centre from ``info`` (:class:`sbl.contracts.PrivilegedAgent`)."""

    def __init__(
        self,
        action_names: Sequence[str],
        *,
        seed: int,
        env_config: ArenaConfig,
        config: OracleConfig | None = None,
    ) -> None:
        self.action_names = tuple(action_names)
        self.env_config = env_config
        self.config = config or OracleConfig()
        # Its own stream: a world reset with the same seed draws from default_rng(seed).
        self._rng = np.random.default_rng(sequence(seed, "baseline"))

    def begin_trial(self, scene: Scene, info: Mapping[str, Any], goal: Scene | None) -> None:
        """Nothing to prepare: the plan is made afresh at every step."""

    def act(self, scene: Scene, info: Mapping[str, Any]) -> str:
        """The first action of a shortest path from ``info["pose"]`` to ``info["platform"]``."""
        platform = info.get("platform")
        if platform is not None and self.env_config.platform is not None:
            radius = max(1e-6, self.env_config.platform.radius - self.config.radius_margin)
            action = next_action(self.env_config, info["pose"], platform, radius)
            if action is not None and action in self.action_names:
                return action
        return self.action_names[int(self._rng.integers(len(self.action_names)))]

    def observe(
        self, before: Scene, action: str, after: Scene, reward: float, info: Mapping[str, Any]
    ) -> None:
        """Nothing to learn."""

    def end_trial(self, reached: bool) -> None:
        """Nothing to close."""
