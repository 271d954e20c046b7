"""The SBL agent's three swappable parts and the registries they are chosen from by name.

The agent's loop (:class:`sbl.agent.SblAgent`) learns and keeps the model; what it does with the
model is delegated:

- a :class:`Planner` chooses the next action towards target scenes, from the model;
- a :class:`GoalSource` says what to head for: the goal scene shown for a visible goal, or the
  places remembered for a hidden one (and what to do while dwelling on one); it may also steer
  the robot itself (``steer``: homing on a remembered panorama), before the planner is asked;
- an :class:`Explorer` acts where there is nothing to head for, interjects random actions, takes
  a burst of them when asked, and notices being stuck.

Each part owns its state (``state()`` gives it as JSON, ``from_state`` rebuilds the part exactly)
and draws only from the generator it was built with. Parts read the agent through
:class:`AgentContext` and change nothing of it but through its two requests, ``drop_plan`` and
``burst``. A new part is a class with these methods, registered under a name
(:func:`register_planner`, :func:`register_goal_source`, :func:`register_explorer`); it is then
chosen by that name in the agent's config, with no edit to the agent.
"""

from __future__ import annotations

import dataclasses
import importlib
import importlib.metadata
from collections.abc import Collection, Iterator, Mapping, Sequence
from typing import TYPE_CHECKING, Any, ClassVar, Protocol, TypeVar

import numpy as np

from sbl.agent.settings import NoSettings
from sbl.agent.state_io import StatefulPart, reset_fields
from sbl.contracts import ScenePredictor
from sbl.errors import ConfigError, SblError
from sbl.percepts import Scene

if TYPE_CHECKING:
    from sbl.agent.motion import ActionRoles
    from sbl.learner import Learner
    from sbl.planner import FeatureScales

__all__ = [
    "EXPLORERS",
    "GOAL_SOURCES",
    "PLANNERS",
    "AgentContext",
    "Explorer",
    "GoalSource",
    "Info",
    "Miss",
    "PartClass",
    "Planner",
    "Registry",
    "Targets",
    "register_explorer",
    "register_goal_source",
    "register_planner",
]


Targets = Sequence[Scene]
"""The scenes a planner heads for (the nearest of them)."""

Info = Mapping[str, Any]
"""A step's ``info`` from the environment."""


class AgentContext(Protocol):
    """What a part may read of the agent it serves, and the two things it may ask of it."""

    @property
    def actions(self) -> tuple[str, ...]:
        """The agent's action names."""
        ...

    @property
    def learner(self) -> Learner:
        """The learned model."""
        ...

    @property
    def scales(self) -> FeatureScales:
        """The feature spans that scene distances are measured in."""
        ...

    @property
    def idle(self) -> Collection[str]:
        """Actions that changed nothing the last time they were taken here (blocked)."""
        ...

    @property
    def roles(self) -> ActionRoles:
        """What the actions do, learned from what changed when (turns, steps, full turns)."""
        ...

    def controllable(self) -> set[str]:
        """The percepts the model knows how to change: only they guide search and arrival."""
        ...

    def predictor(self, info: Mapping[str, Any]) -> ScenePredictor | None:
        """A predictor to use instead of the learned model (benchmarks' perfect model), or None."""
        ...

    def drop_plan(self) -> None:
        """Forget the planner's current plan (a part saw that it no longer holds)."""
        ...

    def burst(self, actions: int) -> None:
        """Ask the explorer for ``actions`` random actions next."""
        ...


class Planner(StatefulPart):
    """Chooses the next action towards target scenes from the learned model.

    Every hook but :meth:`choose` does nothing by default; a planner writes only what differs.
    A part's mutable state is the fields of a dataclass its class inherits
    (:class:`~sbl.agent.state_io.StatefulPart`): saved and restored with no code of its own.
    """

    Settings: ClassVar[type] = NoSettings
    """The part's settings dataclass: the agent's config holds one per part name."""

    def __init__(self, settings: Any, rng: np.random.Generator) -> None:
        reset_fields(self)
        self._rng = rng

    def begin_trial(self) -> None:
        """A trial starts: no plan yet."""

    def choose(self, ctx: AgentContext, scene: Scene, targets: Targets, info: Info) -> str | None:
        """The next action towards the nearest of ``targets``, or None where the model has none.

        ``ctx`` is the agent (what the part may read of it), ``info`` the step's ``info``.
        """
        return None

    def observe(self, context: AgentContext, action: str, after: Scene) -> None:
        """What came of ``action``: keep the plan if it is on course, else drop it."""

    def drop(self) -> None:
        """Forget the current plan."""


class Miss(Protocol):
    """What a goal source reports when a remembered place was reached without the signal."""

    @property
    def moved(self) -> bool:
        """Every remembered place has now failed: the goal has moved."""
        ...


class GoalSource(StatefulPart):
    """Says what to head for, learns from the goal signal, and chooses dwell actions.

    Every hook does nothing by default (no target: the explorer acts; no steering, no miss,
    no dwell action of its own); a source writes only what differs.
    """

    Settings: ClassVar[type] = NoSettings
    """The part's settings dataclass: the agent's config holds one per part name."""

    def __init__(self, settings: Any, rng: np.random.Generator) -> None:
        reset_fields(self)
        self._rng = rng

    def begin_trial(self, goal: Scene | None) -> None:
        """A trial starts; ``goal`` is the shown goal scene, or None for a hidden goal."""

    def retarget(self, context: AgentContext) -> None:
        """Choose what to head for now (the agent asks just before :meth:`targets`)."""

    def targets(self, context: AgentContext) -> list[Scene] | None:
        """The scenes to head for now, or None: nothing known, explore.

        A query: it changes nothing (what to head for is chosen in :meth:`retarget`).
        """
        return None

    def steer(self, context: AgentContext, scene: Scene) -> str | None:
        """An action of the source's own (homing on what it remembers), or None: ask the planner.

        Asked first at every step; a source that steers keeps the robot until it returns None.
        """
        return None

    def signal(self, context: AgentContext, scene: Scene) -> None:
        """The goal signal came in ``scene``."""

    def check(self, context: AgentContext, after: Scene) -> Miss | None:
        """A step without the signal: did heading for a remembered place fail?"""
        return None

    def dwell_action(self, context: AgentContext) -> str | None:
        """The action to take while dwelling on the goal, or None to leave it to the explorer."""
        return None

    def dwelt(self, action: str, kept_signal: bool) -> None:
        """What came of a dwell action: whether the goal signal stayed on."""


class Explorer(StatefulPart):
    """Acts where nothing is known, interjects random actions, and notices being stuck.

    Only :meth:`explore` must be written: by default nothing is interjected, the fallback is
    :meth:`explore`, bursts and outcomes are ignored and the robot is never stuck.
    """

    Settings: ClassVar[type] = NoSettings
    """The part's settings dataclass: the agent's config holds one per part name."""

    def __init__(self, settings: Any, rng: np.random.Generator) -> None:
        reset_fields(self)
        self._rng = rng

    def begin_trial(self) -> None:
        """A trial starts."""

    def explore(self, context: AgentContext) -> str:
        """An action where there is nothing to head for."""
        raise NotImplementedError(f"{type(self).__name__}.explore")

    def interject(self, context: AgentContext) -> str | None:
        """A random action instead of the plan's (a burst, or by chance), or None."""
        return None

    def fallback(self, context: AgentContext) -> str:
        """An action where the planner has none."""
        return self.explore(context)

    def burst(self, actions: int) -> None:
        """Take ``actions`` random actions next."""

    def observe(self, action: str, changed: bool) -> None:
        """Whether ``action`` changed what the robot sees (it did not: it is blocked)."""

    def progress(self, distance: float) -> bool:
        """The distance to the targets after a step; True when stuck (the plan is then dropped)."""
        return False


Part = TypeVar("Part")


class PartClass(Protocol[Part]):  # type: ignore[misc]
    """A registered part: built from its own settings and a generator, or rebuilt from its state."""

    Settings: type
    """The part's settings dataclass (every field with a default)."""

    def __call__(self, settings: Any, rng: np.random.Generator) -> Part:
        """A new part with ``settings`` (of its ``Settings``), drawing from ``rng`` only."""
        ...

    def from_state(
        self,
        state: Any,
        settings: Any,
        rng: np.random.Generator,
        *,
        where: str,
        actions: Collection[str],
    ) -> Part:
        """Rebuild the part saved by ``state()``, its action names among ``actions``.

        Errors (one :class:`~sbl.errors.ModelError` line) name ``where`` and the key.
        """
        ...


class Registry(Mapping[str, "PartClass[Part]"]):
    """Parts by name. The built-in ones are named by ``module:Class`` and imported when used.

    An installed package adds parts through the entry-point group ``group``
    (``sbl.planners``, ``sbl.goal_sources``, ``sbl.explorers``): in its ``pyproject.toml``,
    ``[project.entry-points."sbl.planners"]`` then ``mine = "mypkg.parts:MyPlanner"``. They are
    found the first time the registry is read, imported when used and checked against their
    kind then; a built-in name or one registered from Python wins over an entry point's.
    """

    def __init__(self, what: str, kind: type, builtins: Mapping[str, str], group: str) -> None:
        self._what = what
        self._kind = kind
        self._group = group
        self._entries: dict[str, PartClass[Part] | str] = dict(builtins)
        self._installed: set[str] | None = None  # names from entry points, once looked up

    @property
    def what(self) -> str:
        """What the parts are called in messages (``planner``, ``goal source``, ``explorer``)."""
        return self._what

    def _found(self) -> dict[str, PartClass[Part] | str]:
        if self._installed is None:
            self._installed = set()
            for point in importlib.metadata.entry_points(group=self._group):
                if point.name not in self._entries:
                    self._entries[point.name] = point.value
                    self._installed.add(point.name)
        return self._entries

    def __getitem__(self, name: str) -> PartClass[Part]:
        entry = self._found()[name]
        if isinstance(entry, str):
            module, _, attr = entry.partition(":")
            try:
                loaded: Any = importlib.import_module(module)
                for part in attr.split("."):
                    loaded = getattr(loaded, part)
            except Exception as exc:  # an installed package's part that fails to load
                if name not in (self._installed or ()):
                    raise
                raise ConfigError(
                    f"{self._what} {name!r} (entry point {entry!r} of {self._group}): "
                    f"{type(exc).__name__}: {exc}"
                ) from None
            problem = self.problem(loaded) if name in (self._installed or ()) else None
            if problem is not None:
                raise ConfigError(f"{self._what} {name!r} (entry point {entry!r}): {problem}")
            entry = loaded
            assert not isinstance(entry, str)
            self._entries[name] = entry
        return entry

    def __contains__(self, name: object) -> bool:
        return name in self._found()

    def __iter__(self) -> Iterator[str]:
        return iter(self._found())

    def __len__(self) -> int:
        return len(self._found())

    def get_part(self, name: str) -> PartClass[Part]:
        """The part called ``name``.

        Raises:
            ConfigError: no part has that name.
        """
        if name not in self._found():
            known = ", ".join(sorted(self._entries))
            raise ConfigError(f"unknown {self._what} {name!r} (known: {known})")
        return self[name]

    def register(self, name: str, part: PartClass[Part]) -> PartClass[Part]:
        """Make ``part`` the one called ``name`` (replacing any of that name); return it.

        Raises:
            ConfigError: the name is empty or not printable, or ``part`` is not a class with
                every method of its kind (:class:`Planner`, :class:`GoalSource`,
                :class:`Explorer`: subclass it to have them all).
        """
        if not isinstance(name, str) or not name or not name.isprintable():
            raise ConfigError(f"a {self._what} name must be printable and not empty, got {name!r}")
        problem = self.problem(part)
        if problem is not None:
            raise ConfigError(f"{self._what} {name!r}: {problem}")
        self._entries[name] = part
        return part

    def problem(self, part: object) -> str | None:
        """What keeps ``part`` from being a part of this kind, or None."""
        kind = self._kind.__name__
        if not isinstance(part, type):
            return f"expected a class (a subclass of {kind}), got {type(part).__name__}"
        for method in _methods(self._kind):
            if not callable(getattr(part, method, None)):
                return f"{part.__name__} has no {method}() (subclass {kind} for its defaults)"
        settings = getattr(part, "Settings", None)
        if not (isinstance(settings, type) and dataclasses.is_dataclass(settings)):
            return f"{part.__name__}.Settings: expected a dataclass of the part's settings"
        try:
            settings()
        except (TypeError, SblError) as exc:
            return f"{part.__name__}.Settings(): every setting needs a valid default ({exc})"
        return None

    def unregister(self, name: str) -> None:
        """Forget the part called ``name`` (a test's own, say); a missing name is no error."""
        self._entries.pop(name, None)


PLANNERS: Registry[Planner] = Registry(
    "planner",
    Planner,
    {
        "search": "sbl.agent.planners:SearchPlanner",
        "regression": "sbl.agent.planners:RegressionPlanner",
    },
    "sbl.planners",
)
"""The planners, by name (``AgentConfig.planner.kind``; ``sbl run --planner``)."""

GOAL_SOURCES: Registry[GoalSource] = Registry(
    "goal source",
    GoalSource,
    {
        "shown": "sbl.agent.goal_sources:ShownGoal",
        "places": "sbl.agent.goal_sources:RememberedPlaces",
        "panorama": "sbl.agent.homing:PanoramaHoming",
        "shown-panorama": "sbl.agent.homing:ShownPanorama",
    },
    "sbl.goal_sources",
)
"""The goal sources, by name (``AgentConfig.goal.visible``, ``AgentConfig.goal.hidden``)."""

EXPLORERS: Registry[Explorer] = Registry(
    "explorer",
    Explorer,
    {"random": "sbl.agent.explorers:RandomExplorer", "sweep": "sbl.agent.explorers:SweepExplorer"},
    "sbl.explorers",
)
"""The explorers, by name (``AgentConfig.explorer.kind``)."""


def _methods(kind: type) -> list[str]:
    # The public methods of a part's kind, with state() and from_state().
    return sorted(
        name
        for name in dir(kind)
        if not name.startswith("_")
        and callable(getattr(kind, name))
        and not isinstance(getattr(kind, name), type)  # Settings is checked on its own
    )


def register_planner(name: str, part: PartClass[Planner]) -> PartClass[Planner]:
    """Make ``part`` the planner called ``name`` (see :meth:`Registry.register`)."""
    return PLANNERS.register(name, part)


def register_goal_source(name: str, part: PartClass[GoalSource]) -> PartClass[GoalSource]:
    """Make ``part`` the goal source called ``name`` (see :meth:`Registry.register`)."""
    return GOAL_SOURCES.register(name, part)


def register_explorer(name: str, part: PartClass[Explorer]) -> PartClass[Explorer]:
    """Make ``part`` the explorer called ``name`` (see :meth:`Registry.register`)."""
    return EXPLORERS.register(name, part)
