"""The goal sources the agent can use, by name: the shown goal, and the remembered places.

``shown`` heads for the goal scene a visible-goal trial shows. ``places`` is the hidden goal's
memory (§IV.F): where the goal signal comes, the scenes seen become goal views of a *place*; the
agent heads for the live views of the best place, and a view reached without the signal is a
failure of that view; when every view has failed, the goal has moved.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sbl.agent.goals import GoalMemory, GoalScene
from sbl.agent.parts import AgentContext, GoalSource
from sbl.agent.settings import check_fields, count_field, distance_field
from sbl.agent.state_io import Action
from sbl.counting import success_ratio
from sbl.percepts import Scene
from sbl.planner import goal_distance

__all__ = ["PlaceMiss", "PlacesSettings", "RememberedPlaces", "ShownGoal"]


@dataclass(frozen=True, slots=True)
class PlacesSettings:
    """The ``places`` source's settings: when a view counts as reached, and when a place fails.

    Attributes:
        tolerance: Scene distance under which the robot counts a goal scene as reached.
            It must be wide relative to how far one turn moves a blob.
        similarity: A new goal view this close to a listed one is not added again.
        arrival_tolerance: Scene distance under which a hidden-goal view counts as reached; the
            goal signal must come there, so it is tighter than ``tolerance``.
        place_patience: Failed arrivals at a hidden-goal place, since the goal was last found
            there, before the place is given up.
        give_up_after: Actions spent heading for one hidden-goal place before it counts as failed.
    """

    tolerance: float = distance_field(0.6)
    similarity: float = distance_field(0.3)
    arrival_tolerance: float = distance_field(0.35)
    place_patience: int = count_field(2, 1)
    give_up_after: int = count_field(60, 1)

    def __post_init__(self) -> None:
        check_fields(self, "goal.places")


@dataclass(frozen=True, slots=True)
class PlaceMiss:
    """A remembered place reached (or sought too long) without the goal signal."""

    moved: bool
    """Every remembered place has now failed: the goal has moved."""


@dataclass(init=False, repr=False, eq=False)
class _ShownState:
    _goal: Scene | None = None
    """The shown goal of the trial under way."""


class ShownGoal(_ShownState, GoalSource):
    """Heads for the goal scene the trial shows (a visible goal)."""

    def begin_trial(self, goal: Scene | None) -> None:
        """Keep the shown goal."""
        self._goal = goal

    def targets(self, context: AgentContext) -> list[Scene] | None:
        """The shown goal scene."""
        return None if self._goal is None else [self._goal]


@dataclass(init=False, repr=False, eq=False)
class _PlacesState:
    memory: GoalMemory = field(default_factory=GoalMemory)
    """The goal views by place."""
    _dwell_stats: dict[Action, tuple[int, int]] = field(default_factory=dict)
    """By action: dwell actions taken, and how many of them kept the goal signal."""
    _target: int | None = None
    """The place headed for in this trial."""
    _towards_target: int = 0
    """Actions spent heading for it."""
    _last_place: int | None = None
    """The place the goal signal last came at, in this trial."""


class RememberedPlaces(_PlacesState, GoalSource):
    """The hidden goal's memory: goal views by place, with success and failure counts.

    While dwelling on the goal it looks around with the action that has best kept the goal
    signal (an untried one first, at random): turning on the spot, as it turns out.
    """

    Settings = PlacesSettings

    def __init__(self, settings: PlacesSettings, rng: np.random.Generator) -> None:
        super().__init__(settings, rng)
        self._settings = settings
        self.memory = GoalMemory(patience=settings.place_patience)

    def begin_trial(self, goal: Scene | None) -> None:
        """No place chosen yet."""
        self._target = None
        self._towards_target = 0
        self._last_place = None

    def retarget(self, context: AgentContext) -> None:
        """Head for the best live place if the one headed for is no longer live (drop the plan)."""
        live = self.memory.live_places()
        if live and self._target not in live:
            self._target = live[0]
            self._towards_target = 0
            context.drop_plan()

    def targets(self, context: AgentContext) -> list[Scene] | None:
        """The live views of the place headed for; None while no live place is headed for."""
        if self._target is None or self._target not in self.memory.live_places():
            return None
        views = self.memory.live_views_of(self._target)
        return views or None

    def _nearest_place(self, context: AgentContext, scene: Scene) -> tuple[int | None, float]:
        best: tuple[int | None, float] = (None, float("inf"))
        for view in self.memory.views:
            d = goal_distance(scene, [view.scene], context.scales)
            if d < best[1]:
                best = (view.place, d)
        return best

    def signal(self, context: AgentContext, scene: Scene) -> None:
        """Credit the place the signal came at, or open a new one; keep the view if it is new."""
        place, distance = self._nearest_place(context, scene)
        if self._last_place is not None:
            place = self._last_place
        elif place is None or distance > self._settings.tolerance:
            place = self.memory.new_place()
        else:
            self.memory.credit(place)
        self._last_place = place
        if distance > self._settings.similarity:
            self.memory.add(GoalScene(scene, place, successes=1))
        self._target = None

    def check(self, context: AgentContext, after: Scene) -> PlaceMiss | None:
        """A view of the target reached without the signal, or the target sought too long."""
        if self._target is None:
            return None
        self._towards_target += 1
        views = self.memory.live_views_of(self._target)
        controllable = context.controllable()
        distances = [goal_distance(after, [view], context.scales, controllable) for view in views]
        nearest = min(range(len(views)), key=distances.__getitem__) if views else None
        timed_out = self._towards_target > self._settings.give_up_after
        arrived = nearest is not None and distances[nearest] < self._settings.arrival_tolerance
        if arrived:
            assert nearest is not None
            self.memory.debit_view(views[nearest])
        elif timed_out:
            self.memory.debit(self._target)
        if not (timed_out or arrived):
            return None
        self._target = None
        return PlaceMiss(moved=self.memory.goal_moved)

    def dwell_action(self, context: AgentContext) -> str | None:
        """The action that has best kept the signal so far (ties at random)."""

        def score(action: str) -> float:
            tried, stayed = self._dwell_stats.get(action, (0, 0))
            return success_ratio(stayed, tried - stayed)

        best = max(score(action) for action in context.actions)
        choices = [action for action in context.actions if score(action) == best]
        return choices[int(self._rng.integers(len(choices)))]

    def dwelt(self, action: str, kept_signal: bool) -> None:
        """Count whether ``action`` kept the goal signal."""
        tried, stayed = self._dwell_stats.get(action, (0, 0))
        self._dwell_stats[action] = (tried + 1, stayed + int(kept_signal))
