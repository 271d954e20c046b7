"""Routes through scenes seen before: the hidden goal where scenes repeat exactly (grids).

On a grid world (MiniGrid) one cell and heading always give the same image, so every scene seen
is a node and every action taken an edge to the scene it led to. ``routes`` is the ``places``
memory (§IV.F) with that graph beside it: where the goal signal came, the scene is a goal node;
the robot takes the shortest route there through the graph (breadth-first, over each action's
latest outcome). Until a goal is known, or once every goal node has been reached without the
signal (the goal moved), the search heads for the nearest node with an action never tried, or
one this trial has not seen. An arrival at a goal node without the signal drops the node.

The graph is the robot's own experience: it reads no action names and no world, only which
scenes came after which actions. Where scenes do not repeat (a camera with noise, as in the
arena) the graph has no routes; the source then leaves the robot to the planner and explorer
exactly as ``places`` does, and its graph stops growing at :data:`MAX_NODES`.
"""

from __future__ import annotations

import hashlib
from collections import deque
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from sbl.agent.goal_sources import PlaceMiss, PlacesSettings, RememberedPlaces, _PlacesState
from sbl.agent.parts import AgentContext
from sbl.agent.settings import check_fields, flag_field, rate_field
from sbl.agent.state_io import Action
from sbl.percepts import Scene

__all__ = ["MAX_NODES", "RouteSettings", "Routes", "scene_key"]

MAX_NODES = 20_000
"""Scenes the graph keeps at most; past it no new scene is added (memory stays bounded)."""

_SETTLING = 20
"""Transitions seen before the graph's share of repeats is trusted."""


def scene_key(scene: Scene) -> str:
    """A short name for exactly this scene (equal scenes, equal keys; any process)."""
    return hashlib.blake2b(scene.dumps().encode(), digest_size=8).hexdigest()


@dataclass(frozen=True, slots=True)
class RouteSettings(PlacesSettings):
    """The ``routes`` source's settings: those of ``places``, and when the graph is used.

    Attributes:
        repeats: Share of steps that must lead to a scene seen before for the graph to steer;
            below it scenes do not repeat and ``places`` acts alone.
        search: Whether the graph also steers the search for a goal not known (the nearest
            untried action or unseen scene), or leaves it to the explorer.
    """

    repeats: float = rate_field(0.25)
    search: bool = flag_field(True)

    def __post_init__(self) -> None:
        check_fields(self, "goal.routes")


@dataclass(init=False, repr=False, eq=False)
class _RoutesState(_PlacesState):
    _edges: dict[str, dict[Action, str]] = field(default_factory=dict)
    """By scene key: each action tried there, and the key of the scene it last led to."""
    _goal_keys: set[str] = field(default_factory=set)
    """Scenes where the goal signal came and that have not been reached without it since."""
    _seen: set[str] = field(default_factory=set)
    """Scenes of the graph seen in the trial under way."""
    _last: Action | None = None
    """The action of the last step."""
    _ambiguous: set[str] = field(default_factory=set)
    """Scenes where one action has led to different scenes: several places look alike there,
    so the graph's edges from them cannot be trusted."""
    _steps: int = 0
    """Transitions seen."""
    _repeated: int = 0
    """Transitions that led to a scene already in the graph."""


class Routes(_RoutesState, RememberedPlaces):
    """The hidden goal's places, reached by the shortest route through the scenes seen."""

    Settings = RouteSettings
    EXCLUDED = RememberedPlaces.EXCLUDED | {"_last_key": "the last scene's key: derived again"}

    def __init__(self, settings: RouteSettings, rng: np.random.Generator) -> None:
        super().__init__(settings, rng)
        self._settings: RouteSettings = settings
        self._last_key: tuple[Scene, str] | None = None

    def _key(self, scene: Scene) -> str:
        # A step's scene is keyed up to four times (its transition in, the signal or check, the
        # next steer and transition out): the last key is kept for the same scene object.
        if self._last_key is None or self._last_key[0] is not scene:
            self._last_key = (scene, scene_key(scene))
        return self._last_key[1]

    def begin_trial(self, goal: Scene | None) -> None:
        """No scene seen yet in this trial."""
        super().begin_trial(goal)
        self._seen = set()

    def transition(self, context: AgentContext, before: Scene, action: str, after: Scene) -> None:
        """Add the step to the graph: ``action`` in ``before`` led to ``after``."""
        here, there = self._key(before), self._key(after)
        self._steps += 1
        self._repeated += int(there in self._edges)
        self._last = action
        for key in (here, there):
            if key not in self._edges and len(self._edges) < MAX_NODES:
                self._edges[key] = {}
        if there in self._edges:  # scenes past the bound are not counted either
            self._seen.add(there)
        if here in self._edges:
            edges = self._edges[here]
            if edges.get(action, there) != there:
                self._ambiguous.add(here)
            edges[action] = there

    def steer(self, context: AgentContext, scene: Scene) -> str | None:
        """The next action of the route to a goal node, or of the search; None: no route."""
        if self._steps < _SETTLING or self._repeated < self._settings.repeats * self._steps:
            return None
        here = self._key(scene)
        if here not in self._edges or here in self._ambiguous:
            return None
        if self._goal_keys:
            route = self._first_step(here, self._goal_keys.__contains__)
            if route is not None:
                return route
        if not self._settings.search:
            return None
        return self._search(context, here)

    def _search(self, context: AgentContext, here: str) -> str | None:
        """An action to a scene not seen in this trial, or never tried; else the nearest such.

        Of the actions that lead somewhere new the last one is kept (runs cover ground), else
        one at random; where none does, the first step of the shortest route to a new scene.
        """
        edges = self._edges[here]
        fresh = [
            action
            for action in context.actions
            if action not in edges or (edges[action] != here and edges[action] not in self._seen)
        ]
        if self._last in fresh:
            return self._last
        if fresh:
            return fresh[int(self._rng.integers(len(fresh)))]
        return self._first_step(here, self._unexplored(context))

    def _unexplored(self, context: AgentContext) -> Callable[[str], bool]:
        def unexplored(key: str) -> bool:
            return key not in self._seen or len(self._edges.get(key, ())) < len(context.actions)

        return unexplored

    def _first_step(self, start: str, wanted: Callable[[str], bool]) -> str | None:
        """The first action of a shortest route from ``start`` to a node ``wanted``, or None."""
        first: dict[str, str] = {}
        queue = deque([start])
        reached = {start}
        while queue:
            key = queue.popleft()
            if key in self._ambiguous:
                continue
            for action, nxt in self._edges.get(key, {}).items():
                if nxt in reached:
                    continue
                step = first.get(key, action)
                if wanted(nxt):
                    return step
                reached.add(nxt)
                first[nxt] = step
                queue.append(nxt)
        return None

    def signal(self, context: AgentContext, scene: Scene) -> None:
        """The goal signal came here: a goal node, and the ``places`` memory's credit."""
        super().signal(context, scene)
        key = self._key(scene)
        if key in self._edges:  # a route can only lead to a scene of the graph
            self._goal_keys.add(key)

    def check(self, context: AgentContext, after: Scene) -> PlaceMiss | None:
        """A goal node reached without the signal is dropped; then ``places``' check."""
        self._goal_keys.discard(self._key(after))
        return super().check(context, after)
