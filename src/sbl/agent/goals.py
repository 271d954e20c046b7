"""Hidden-goal memory (§IV.F): goal scenes with success and failure counts.

When the goal signal comes, the scenes seen there become goal scenes, unless a similar one is
listed already. Views gathered on one visit (the robot dwells there, turning) share a *place*. As
in the paper, success and failure are counted per view: reaching a view without the signal is a
failure of that view alone, so one false match does not condemn a true place. The agent heads
for the place whose best view has the best success ratio, towards its live views; when every view
has failed since its last success (``patience`` times), the goal has moved.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Any

from sbl.agent.state_io import load_fields, save_fields
from sbl.counting import success_ratio
from sbl.errors import ModelError
from sbl.percepts import Scene

__all__ = ["GoalMemory", "GoalScene"]


@dataclass(frozen=True, slots=True)
class GoalScene:
    """One remembered view of a goal, with how often heading for it paid off."""

    scene: Scene
    place: int
    successes: int = 0
    failures: int = 0
    failures_since_success: int = 0

    @property
    def failed_since_success(self) -> bool:
        """Whether heading here has failed since the goal was last found here."""
        return self.failures_since_success > 0

    @property
    def ratio(self) -> float:
        """Smoothed success ratio: the probability of finding the goal by heading here."""
        return success_ratio(self.successes, self.failures)


@dataclass
class GoalMemory:
    """The dynamic list of goal scenes."""

    views: list[GoalScene] = field(default_factory=list)
    places: int = 0
    patience: int = 1

    def new_place(self) -> int:
        """Open a new place for the views of a fresh goal discovery."""
        self.places += 1
        return self.places - 1

    def add(self, view: GoalScene) -> None:
        """List one more goal view."""
        self.views.append(view)

    def credit(self, place: int) -> None:
        """The goal signal came at ``place``: a success for each of its views."""
        self.views = [
            replace(v, successes=v.successes + 1, failures_since_success=0)
            if v.place == place
            else v
            for v in self.views
        ]

    def debit(self, place: int) -> None:
        """``place`` was reached without the signal: a failure for each of its views."""
        self.views = [
            replace(v, failures=v.failures + 1, failures_since_success=v.failures_since_success + 1)
            if v.place == place
            else v
            for v in self.views
        ]

    def debit_view(self, scene: Scene) -> None:
        """The view ``scene`` (one listed) was reached without the signal: a failure of it alone.

        One false match thus does not condemn the other views of a true place.
        """
        self.views = [
            replace(v, failures=v.failures + 1, failures_since_success=v.failures_since_success + 1)
            if v.scene is scene
            else v
            for v in self.views
        ]

    def live_views_of(self, place: int) -> list[Scene]:
        """The views of ``place`` failed fewer than ``patience`` times since their last success."""
        return [
            v.scene
            for v in self.views
            if v.place == place and v.failures_since_success < self.patience
        ]

    def live_places(self) -> list[int]:
        """Places failed fewer than ``patience`` times since their last success.

        Best first; ties: most recent first.
        """
        best: dict[int, float] = {}
        for view in self.views:
            if view.failures_since_success < self.patience:
                best[view.place] = max(best.get(view.place, 0.0), view.ratio)
        return sorted(best, key=lambda place: (-best[place], -place))

    def views_of(self, place: int) -> list[Scene]:
        """The scenes of every view of ``place``."""
        return [v.scene for v in self.views if v.place == place]

    @property
    def goal_moved(self) -> bool:
        """Every listed goal scene has failed ``patience`` times since its last success."""
        return bool(self.views) and not self.live_places()

    def to_json(self) -> dict[str, Any]:
        """The memory as JSON (inside an agent state): its fields."""
        return save_fields(self)

    @classmethod
    def from_json(cls, raw: Any, *, where: str = "goals") -> GoalMemory:
        """Rebuild a memory saved with :meth:`to_json`; errors name ``where`` and the key."""
        memory = cls()
        load_fields(memory, raw, where)
        if memory.patience < 1:
            raise ModelError(f"{where}.patience: expected a whole number >= 1")
        for i, view in enumerate(memory.views):
            if view.place >= memory.places:
                raise ModelError(f"{where}.views[{i}].place: no such place ({memory.places} known)")
            if view.failures_since_success > view.failures:
                raise ModelError(f"{where}.views[{i}]: more failures since success than failures")
        return memory
