"""``random``: uniform random actions, the floor every learner must beat.

It has no hyper-parameters and learns nothing; its only state is its own generator, built from the
seed, so a run is reproducible and independent of every other random stream.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from sbl.percepts import Scene
from sbl.seeds import sequence

__all__ = ["RandomAgent"]


class RandomAgent:
    """Chooses each action uniformly at random from ``action_names``.

    >>> agent = RandomAgent(["forward", "left"], seed=0)
    >>> agent.act(Scene(), {}) in {"forward", "left"}
    True
    """

    name = "random"

    def __init__(self, action_names: Sequence[str], *, seed: int) -> None:
        self.action_names = tuple(action_names)
        # Its own stream: a world reset with the same seed draws from default_rng(seed).
        self._rng = np.random.default_rng(sequence(seed, "baseline"))

    def begin_trial(self, scene: Scene, info: Mapping[str, Any], goal: Scene | None) -> None:
        """Nothing to prepare."""

    def act(self, scene: Scene, info: Mapping[str, Any]) -> str:
        """A uniformly random action."""
        return self.action_names[int(self._rng.integers(len(self.action_names)))]

    def observe(
        self, before: Scene, action: str, after: Scene, reward: float, info: Mapping[str, Any]
    ) -> None:
        """Nothing to learn."""

    def end_trial(self, reached: bool) -> None:
        """Nothing to close."""
