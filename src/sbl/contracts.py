"""The typed seams where the parts of ``sbl`` meet.

World -> percepts -> learner/model -> planner -> action: each arrow is one of these protocols, so a
baseline can stand where SBL stands, and a replayed log where the arena stands.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any, Protocol, runtime_checkable

from sbl.percepts import Scene

__all__ = ["Agent", "TrialStart"]


class TrialStart(Protocol):
    """What an agent is told when a trial begins."""

    scene: Scene
    info: Mapping[str, Any]
    goal: Scene | None


@runtime_checkable
class Agent(Protocol):
    """A decision maker that SBL and every baseline implement, selectable by :attr:`name`.

    One trial is ``begin_trial``, then ``act`` / ``observe`` pairs, then ``end_trial``. ``info`` is
    the environment's info dict: privileged baselines (``qlearning-pose``, ``oracle``) may read the
    true pose from it; SBL and the model-free baselines on percepts must not.
    """

    name: str

    def begin_trial(self, scene: Scene, info: Mapping[str, Any], goal: Scene | None) -> None:
        """Start a trial in ``scene``; ``goal`` is the visible goal scene, or None for hidden."""

    def act(self, scene: Scene, info: Mapping[str, Any]) -> str:
        """Choose the next action's name in ``scene``."""
        ...

    def observe(
        self, before: Scene, action: str, after: Scene, reward: float, info: Mapping[str, Any]
    ) -> None:
        """Learn from one transition; ``reward`` is 1.0 where the hidden-goal signal is on."""

    def end_trial(self, reached: bool) -> None:
        """Close the trial; ``reached`` says whether the goal was reached."""
