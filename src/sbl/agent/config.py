"""The SBL agent's parameters, one section per concern, checked from the fields themselves.

:class:`AgentConfig` holds the learner's parameters and one section for each part of the agent:
:class:`PlannerSettings`, :class:`GoalSettings`, :class:`ExplorerSettings`. Every field says in
its own metadata what it may be (a flag, a rate, a distance, a count from some least value, a
part's name), and :func:`check_fields` checks every section by that; no list of names is kept by
hand. :data:`PRESETS` names the configurations the agent is built with
(:func:`sbl.agent.build_agent`).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from dataclasses import dataclass, field, fields
from typing import Any

from sbl.agent.parts import EXPLORERS, GOAL_SOURCES, PLANNERS
from sbl.errors import ConfigError
from sbl.learner import LearnerConfig
from sbl.planner import PlannerConfig

__all__ = [
    "ARENA_AGENT",
    "GENERAL_AGENT",
    "MAX_COUNT",
    "PRESETS",
    "AgentConfig",
    "ExplorerSettings",
    "GoalSettings",
    "HomingSettings",
    "PlannerSettings",
    "check_fields",
    "with_overrides",
]

MAX_COUNT = 1_000_000
"""Largest value of any count among the agent's parameters."""


def _rate(default: float) -> Any:
    return field(default=default, metadata={"check": "rate"})


def _distance(default: float) -> Any:
    return field(default=default, metadata={"check": "distance"})


def _count(default: int, least: int) -> Any:
    return field(default=default, metadata={"check": "count", "least": least})


def _flag(default: bool) -> Any:
    return field(default=default, metadata={"check": "flag"})


def _part(default: str, registry: Mapping[str, Any], what: str) -> Any:
    return field(default=default, metadata={"check": "part", "registry": registry, "what": what})


_SECTION = {"check": "section"}


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and not math.isnan(value)


def check_fields(settings: Any, where: str) -> None:
    """Check every field of the dataclass ``settings`` by what its metadata says it may be.

    Raises:
        ConfigError: one line naming ``where``, the field and what it expected.
    """
    for item in fields(settings):
        name, value, meta = f"{where}.{item.name}", getattr(settings, item.name), item.metadata
        check = meta.get("check")
        if check == "flag" and not isinstance(value, bool):
            raise ConfigError(f"{name}: expected true or false, got {value!r}")
        if check == "rate" and not (_is_number(value) and 0 <= value <= 1):
            raise ConfigError(f"{name}: expected a number in [0, 1], got {value!r}")
        if check == "distance" and not (_is_number(value) and 0 < value < math.inf):
            raise ConfigError(f"{name}: expected a finite number > 0, got {value!r}")
        if check == "count":
            least = meta["least"]
            if not (isinstance(value, int) and not isinstance(value, bool)) or not (
                least <= value <= MAX_COUNT
            ):
                raise ConfigError(
                    f"{name}: expected an integer from {least} to {MAX_COUNT:,}, got {value!r}"
                )
        if check == "part" and value not in meta["registry"]:
            known = ", ".join(sorted(meta["registry"]))
            raise ConfigError(f"{name}: unknown {meta['what']} {value!r} (known: {known})")
        kind: Any = (
            item.default_factory if item.default is dataclasses.MISSING else type(item.default)
        )
        if check == "section" and type(value) is not kind:
            raise ConfigError(f"{name}: expected a {kind.__name__}, got {value!r}")


@dataclass(frozen=True, slots=True)
class PlannerSettings:
    """Which planner chooses the actions, and how its plans are followed.

    Attributes:
        kind: The planner's name in :data:`sbl.agent.PLANNERS`: ``search`` (best-first search
            over the scenes the model predicts) or ``regression`` (the paper's goal regression
            over abstracted rules, §IV.C), or one registered since.
        search: The search's parameters (:class:`sbl.planner.PlannerConfig`).
        regression_depth: How many times the regression planner may regress a wanted change.
        commit_steps: How many actions of a plan are taken before planning again from what is
            then seen; the rest of a plan is a prediction that slip and model errors spoil.
        replan_distance: How far (scene distance) what came may be from what the plan expected
            before the rest of the plan is dropped and a new one made.
    """

    kind: str = _part("search", PLANNERS, "planner")
    search: PlannerConfig = field(default_factory=PlannerConfig, metadata=_SECTION)
    regression_depth: int = _count(3, 0)
    commit_steps: int = _count(12, 1)
    replan_distance: float = _distance(0.6)

    def __post_init__(self) -> None:
        check_fields(self, "planner")


@dataclass(frozen=True, slots=True)
class HomingSettings:
    """How a panorama goal source homes on the panorama it took on the goal.

    Attributes:
        legs: Before the line searches of a try, drive legs by a scalar sensor (the range):
            face a panorama view that holds a wall within the sensor's reach and drive until
            the sensor reads as it did there; two such views a quarter turn apart, in turn.
        lines: Line searches in one homing try.
        patience: Steps of a line that come no closer to the view before it ends.
        line_share: Lines are a full turn over this many turns apart (6: a sixth of a turn).
        shift_lattice: Every second line turns one turn more, so the lattice of steps shifts.
        goal_axes: Lines only along the headings of the shown goal's view (and ``line_share``
            apart from it); a hidden goal has none.
        first_guess: Where what the robot faces looks larger than from the goal, a line starts
            with the step back.
        tries: Homing tries a trial (2 random actions between two).
        hits: Views as close to the panorama as past arrivals were, without the goal signal,
            before a try ends (the goal has moved, or the line missed it); 0: never.
        give_up: A place whose last try failed is debited (failed once): a moved goal.
    """

    legs: bool = _flag(True)
    lines: int = _count(6, 1)
    patience: int = _count(1, 1)
    line_share: int = _count(6, 2)
    shift_lattice: bool = _flag(False)
    goal_axes: bool = _flag(False)
    first_guess: bool = _flag(True)
    tries: int = _count(1, 1)
    hits: int = _count(2, 0)
    give_up: bool = _flag(True)

    def __post_init__(self) -> None:
        check_fields(self, "goal.homing")


SHOWN_HOMING = HomingSettings(goal_axes=True, tries=20, hits=0, give_up=False)
"""A shown goal does not move: lines on its axes, tries until the trial's cap, never given up."""


@dataclass(frozen=True, slots=True)
class GoalSettings:
    """Where the goal is looked for: the goal sources, and the hidden goal's memory.

    Attributes:
        visible: The goal source of a visible goal (:data:`sbl.agent.GOAL_SOURCES`).
        hidden: The goal source of a hidden goal.
        tolerance: Scene distance under which the robot counts a goal scene as reached.
            It must be wide relative to how far one turn moves a blob.
        similarity: A new goal view this close to a listed one is not added again.
        arrival_tolerance: Scene distance under which a hidden-goal view counts as reached; the
            goal signal must come there, so it is tighter than ``tolerance``.
        place_patience: Failed arrivals at a hidden-goal place, since the goal was last found
            there, before the place is given up.
        give_up_after: Actions spent heading for one hidden-goal place before it counts as failed.
        search_burst: Random actions taken around a place reached without the goal signal.
        homing: How the ``panorama`` source homes on a hidden goal's panorama.
        shown_homing: How the ``shown-panorama`` source homes on the shown goal's panorama.
        shown_patience: Actions of a trial the ``shown-panorama`` source heads for the shown
            goal while it has no panorama; then it gives no target and the explorer searches.
    """

    visible: str = _part("shown", GOAL_SOURCES, "goal source")
    hidden: str = _part("places", GOAL_SOURCES, "goal source")
    tolerance: float = _distance(0.6)
    similarity: float = _distance(0.3)
    arrival_tolerance: float = _distance(0.35)
    place_patience: int = _count(2, 1)
    give_up_after: int = _count(60, 1)
    search_burst: int = _count(4, 0)
    homing: HomingSettings = field(default_factory=HomingSettings, metadata=_SECTION)
    shown_homing: HomingSettings = field(default=SHOWN_HOMING, metadata=_SECTION)
    shown_patience: int = _count(60, 1)

    def __post_init__(self) -> None:
        check_fields(self, "goal")


@dataclass(frozen=True, slots=True)
class ExplorerSettings:
    """How the agent acts where it knows nothing, and when it is stuck.

    Attributes:
        kind: The explorer's name in :data:`sbl.agent.EXPLORERS`.
        rate: Chance of a random action even when a plan exists, so that learning goes on.
        persistence: Chance that a random action repeats the previous random action.
        run: The longest run of one action while exploring with nothing to head for (each
            run's length is drawn from 1 to this; a run ends early when blocked). 1 is a coin
            flip per step.
        stuck_patience: Actions without getting closer to the goal before a random burst.
        stuck_burst: How many random actions that burst takes.
        lane: The longest lane of the ``sweep`` explorer, in steps (a lane ends at a wall).
    """

    kind: str = _part("random", EXPLORERS, "explorer")
    rate: float = _rate(0.05)
    persistence: float = _rate(0.0)
    run: int = _count(1, 1)
    stuck_patience: int = _count(8, 1)
    stuck_burst: int = _count(2, 0)
    lane: int = _count(30, 1)

    def __post_init__(self) -> None:
        check_fields(self, "explorer")


@dataclass(frozen=True, slots=True)
class AgentConfig:
    """Parameters of the SBL agent: the learner's, and one section per part.

    Attributes:
        learner: The learner's parameters.
        planner: The planner and how plans are followed.
        goal: The goal sources and the hidden goal's memory.
        explorer: Exploration, random actions and being stuck.
    """

    learner: LearnerConfig = field(default_factory=LearnerConfig, metadata=_SECTION)
    planner: PlannerSettings = field(default_factory=PlannerSettings, metadata=_SECTION)
    goal: GoalSettings = field(default_factory=GoalSettings, metadata=_SECTION)
    explorer: ExplorerSettings = field(default_factory=ExplorerSettings, metadata=_SECTION)

    def __post_init__(self) -> None:
        check_fields(self, "agent config")


GENERAL_AGENT = AgentConfig()
"""The SBL agent's parameters for any environment (``sbl run --env``): MiniGrid's small grid
wants a coin flip per step and a 150-expansion search."""

ARENA_AGENT = AgentConfig(
    explorer=ExplorerSettings(kind="sweep", run=8),
    goal=GoalSettings(visible="shown-panorama", hidden="panorama", search_burst=0),
    planner=PlannerSettings(
        search=PlannerConfig(expansions=60, step_cost=0.03, gain_counts_steps=True)
    ),
)
"""The SBL agent's parameters in the arena: a hidden goal is remembered by the panorama seen
while dwelling on it and homed on by line searches (``panorama``), searched for by a sweep
(``sweep``; runs of up to 8 random actions where the sweep cannot learn its actions); it plans
with 60 expansions and a plan must gain more than its step cost, 0.03 an action. Why, and what each
changes, is measured by ``benchmarks/agent_quality.py`` (see the README's design choices)."""

PRESETS: Mapping[str, AgentConfig] = {"arena": ARENA_AGENT, "general": GENERAL_AGENT}
"""The named configurations :func:`sbl.agent.build_agent` starts from."""


def with_overrides(config: AgentConfig, overrides: Mapping[str, Any]) -> AgentConfig:
    """``config`` with settings replaced, each named by its path (``planner.search.expansions``).

    A section may also be given whole, by its name, as a mapping of its fields or as a settings
    object (``planner={"kind": "regression"}``, ``explorer=ExplorerSettings(run=4)``).

    Raises:
        ConfigError: an unknown setting, or a value its field refuses.
    """
    for path, value in overrides.items():
        config = _replaced(config, path.split("."), value, "agent config")
    return config


def _replaced(settings: Any, path: list[str], value: Any, where: str) -> Any:
    head, rest = path[0], path[1:]
    known = {item.name: item for item in fields(settings)}
    if head not in known:
        raise ConfigError(f"{where}: unknown setting {head!r} (known: {', '.join(sorted(known))})")
    current = getattr(settings, head)
    if rest:
        if not dataclasses.is_dataclass(current):
            raise ConfigError(f"{where}.{head}: has no settings of its own")
        new = _replaced(current, rest, value, f"{where}.{head}")
    elif isinstance(value, Mapping) and dataclasses.is_dataclass(current):
        new = current
        for name, inner in value.items():
            new = _replaced(new, [str(name)], inner, f"{where}.{head}")
    else:
        new = value
    try:
        return dataclasses.replace(settings, **{head: new})
    except TypeError as exc:
        raise ConfigError(f"{where}.{head}: {exc}") from None
