"""The explorers the agent can use, by name: ``random``, runs and random actions.

Where there is nothing to head for, ``random`` runs and tumbles: it repeats one action for a
random run, cut short when it stops changing what the robot sees (it is blocked), which covers
ground a coin flip per step would not. With something to head for, it interjects a random action
now and then (so that learning goes on), takes a burst of them when asked, and notices being
stuck: no step closer to the goal for a while.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np

from sbl.agent.parts import AgentContext
from sbl.agent.state_io import count, state_object
from sbl.errors import ModelError

if TYPE_CHECKING:
    from sbl.agent.config import AgentConfig

__all__ = ["RandomExplorer"]


class RandomExplorer:
    """Run-and-tumble exploration, random actions and bursts, and a stuck detector."""

    def __init__(self, config: AgentConfig, rng: np.random.Generator) -> None:
        self._settings = config.explorer
        self._rng = rng
        self._burst = 0
        self._best_distance = float("inf")
        self._no_progress = 0
        self._run_action: str | None = None
        self._run_left = 0
        self._last_random: str | None = None

    def begin_trial(self) -> None:
        """No burst, no progress measured yet; a run under way goes on."""
        self._burst = 0
        self._best_distance = float("inf")
        self._no_progress = 0

    def explore(self, context: AgentContext) -> str:
        """The run's action; a new run of random length when it is over."""
        actions = context.actions
        if self._run_left <= 0 or self._run_action is None:
            self._run_action = actions[int(self._rng.integers(len(actions)))]
            self._run_left = int(self._rng.integers(1, self._settings.run + 1))
        self._run_left -= 1
        return self._run_action

    def interject(self, context: AgentContext) -> str | None:
        """A random action during a burst, or with chance ``rate``; else None."""
        if self._burst > 0 or self._rng.random() < self._settings.rate:
            self._burst = max(0, self._burst - 1)
            return self._random_action(context)
        return None

    def fallback(self, context: AgentContext) -> str:
        """A random action."""
        return self._random_action(context)

    def _random_action(self, context: AgentContext) -> str:
        # Keeping a random action for a while covers ground a coin flip per step would not.
        persistence = self._settings.persistence
        if self._last_random is not None and persistence > 0 and self._rng.random() < persistence:
            return self._last_random
        actions = context.actions
        self._last_random = actions[int(self._rng.integers(len(actions)))]
        return self._last_random

    def burst(self, actions: int) -> None:
        """Take ``actions`` random actions next."""
        self._burst = actions

    def observe(self, action: str, changed: bool) -> None:
        """A run that stops changing anything is over."""
        if not changed and action == self._run_action:
            self._run_left = 0

    def progress(self, distance: float) -> bool:
        """True (and a burst next) after ``stuck_patience`` steps that came no closer."""
        if distance < self._best_distance - 1e-9:
            self._best_distance = distance
            self._no_progress = 0
            return False
        self._no_progress += 1
        if self._no_progress < self._settings.stuck_patience:
            return False
        self._no_progress = 0
        self._best_distance = float("inf")
        self._burst = self._settings.stuck_burst
        return True

    def state(self) -> dict[str, Any]:
        """The burst, the progress measure and the run under way."""
        best = self._best_distance
        return {
            "burst": self._burst,
            "best_distance": None if best == float("inf") else best,
            "no_progress": self._no_progress,
            "run_action": self._run_action,
            "run_left": self._run_left,
            "last_random": self._last_random,
        }

    @classmethod
    def from_state(
        cls, state: Any, config: AgentConfig, rng: np.random.Generator, *, where: str
    ) -> RandomExplorer:
        """Rebuild an explorer saved with :meth:`state`."""
        raw = state_object(state, where)
        explorer = cls(config, rng)
        explorer._burst = count(raw.get("burst", 0), f"{where}.burst")
        best = raw.get("best_distance")
        if best is not None and (isinstance(best, bool) or not isinstance(best, int | float)):
            raise ModelError(f"{where}.best_distance: expected a number or null, got {best!r}")
        explorer._best_distance = float("inf") if best is None else float(best)
        explorer._no_progress = count(raw.get("no_progress", 0), f"{where}.no_progress")
        explorer._run_left = count(raw.get("run_left", 0), f"{where}.run_left")
        for name in ("run_action", "last_random"):
            value = raw.get(name)
            if value is not None and not isinstance(value, str):
                raise ModelError(f"{where}.{name}: expected an action name or null")
            setattr(explorer, f"_{name}", value)
        return explorer
