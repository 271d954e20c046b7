"""The SBL agent's parameters: the learner's, the parts used, and every part's own settings.

:class:`AgentConfig` holds the learner's parameters and one section for each kind of part:
:class:`PlannerSettings`, :class:`GoalSettings`, :class:`ExplorerSettings`. A section names the
part used (``kind``; a goal has ``visible`` and ``hidden``) and holds each part's settings by the
part's name, of the dataclass the part declares (``Settings``): ``planner.search.expansions``,
``goal.panorama.patience``, ``explorer.sweep.lane``. The parts are those registered
(:mod:`sbl.agent.parts`), so a part registered from Python brings its settings with no edit
here. Every field says in its metadata what it may be (:mod:`sbl.agent.settings`).
:data:`PRESETS` names the configurations the agent is built with (:func:`sbl.agent.build_agent`).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Iterator, Mapping
from dataclasses import dataclass, field, fields
from typing import Any

from sbl.agent.parts import EXPLORERS, GOAL_SOURCES, PLANNERS, Registry
from sbl.agent.settings import MAX_COUNT, SECTION, check_fields, count_field
from sbl.errors import ConfigError
from sbl.learner import LearnerConfig

__all__ = [
    "ARENA_AGENT",
    "GENERAL_AGENT",
    "MAX_COUNT",
    "PRESETS",
    "AgentConfig",
    "ExplorerSettings",
    "GoalSettings",
    "PlannerSettings",
    "check_fields",
    "settings_tree",
    "with_overrides",
]


def _part(default: str, registry: Mapping[str, Any], what: str) -> Any:
    return field(default=default, metadata={"check": "part", "registry": registry, "what": what})


def _parts(registry: Registry[Any]) -> Any:
    return field(default_factory=dict, metadata={"check": "parts", "registry": registry})


def _checked_parts(section: Any, where: str) -> None:
    # Each part's settings by its name: a registered part, its own Settings; a part at its
    # defaults is not kept, so that two equal configs compare equal.
    item = next(f for f in fields(section) if f.metadata.get("check") == "parts")
    registry: Registry[Any] = item.metadata["registry"]
    given = section.parts
    if not isinstance(given, Mapping):
        raise ConfigError(f"{where}: parts: expected a mapping of part names to settings")
    kept: dict[str, Any] = {}
    for name, settings in given.items():
        if name not in registry:
            known = ", ".join(sorted(registry))
            raise ConfigError(f"{where}: unknown {registry.what} {name!r} (known: {known})")
        kind = registry[name].Settings
        if type(settings) is not kind:
            raise ConfigError(f"{where}.{name}: expected a {kind.__name__}, got {settings!r}")
        if settings != kind():
            kept[name] = settings
    object.__setattr__(section, "parts", dict(sorted(kept.items())))


class _Parts:
    """What the three sections share: each part's settings by the part's name."""

    __slots__ = ()

    def of(self, name: str) -> Any:
        """The settings of the part called ``name``: as given, or the part's defaults."""
        parts: Mapping[str, Any] = self.parts  # type: ignore[attr-defined]  # each subclass's
        if name in parts:
            return parts[name]
        return _registry(self).get_part(name).Settings()


def _registry(section: Any) -> Registry[Any]:
    item = next(f for f in fields(section) if f.metadata.get("check") == "parts")
    registry: Registry[Any] = item.metadata["registry"]
    return registry


@dataclass(frozen=True, slots=True)
class PlannerSettings(_Parts):
    """Which planner chooses the actions, and each planner's own settings.

    Attributes:
        kind: The planner's name in :data:`sbl.agent.PLANNERS`: ``search`` (best-first search
            over the scenes the model predicts) or ``regression`` (the paper's goal regression
            over abstracted rules, §IV.C), or one registered since.
        parts: Each planner's settings by its name (``planner.search``), of the planner's own
            ``Settings``; a planner not given has its defaults.
    """

    kind: str = _part("search", PLANNERS, "planner")
    parts: Mapping[str, Any] = _parts(PLANNERS)

    def __post_init__(self) -> None:
        check_fields(self, "planner")
        _checked_parts(self, "planner")


@dataclass(frozen=True, slots=True)
class GoalSettings(_Parts):
    """Where the goal is looked for: the goal sources, and each source's own settings.

    Attributes:
        visible: The goal source of a visible goal (:data:`sbl.agent.GOAL_SOURCES`).
        hidden: The goal source of a hidden goal.
        search_burst: Random actions taken around a place reached without the goal signal.
        parts: Each source's settings by its name (``goal.panorama``), of the source's own
            ``Settings``; a source not given has its defaults.
    """

    visible: str = _part("shown", GOAL_SOURCES, "goal source")
    hidden: str = _part("places", GOAL_SOURCES, "goal source")
    search_burst: int = count_field(4, 0)
    parts: Mapping[str, Any] = _parts(GOAL_SOURCES)

    def __post_init__(self) -> None:
        check_fields(self, "goal")
        _checked_parts(self, "goal")


@dataclass(frozen=True, slots=True)
class ExplorerSettings(_Parts):
    """How the agent acts where it knows nothing, and each explorer's own settings.

    Attributes:
        kind: The explorer's name in :data:`sbl.agent.EXPLORERS`.
        parts: Each explorer's settings by its name (``explorer.sweep``), of the explorer's own
            ``Settings``; an explorer not given has its defaults.
    """

    kind: str = _part("random", EXPLORERS, "explorer")
    parts: Mapping[str, Any] = _parts(EXPLORERS)

    def __post_init__(self) -> None:
        check_fields(self, "explorer")
        _checked_parts(self, "explorer")


@dataclass(frozen=True, slots=True)
class AgentConfig:
    """Parameters of the SBL agent: the learner's, and one section per kind of part.

    Attributes:
        learner: The learner's parameters.
        planner: The planner, and each planner's settings.
        goal: The goal sources, and each source's settings.
        explorer: The explorer, and each explorer's settings.
    """

    learner: LearnerConfig = field(default_factory=LearnerConfig, metadata=SECTION)
    planner: PlannerSettings = field(default_factory=PlannerSettings, metadata=SECTION)
    goal: GoalSettings = field(default_factory=GoalSettings, metadata=SECTION)
    explorer: ExplorerSettings = field(default_factory=ExplorerSettings, metadata=SECTION)

    def __post_init__(self) -> None:
        check_fields(self, "agent config")


def settings_tree(settings: Any) -> Iterator[tuple[str, Any, dataclasses.Field[Any] | None]]:
    """The settings and sections right under ``settings``: ``(name, value, field)``.

    A section's ``parts`` are given by part name, one for every registered part (field None);
    every other field as it is. A value that is a dataclass is a section.
    """
    for item in fields(settings):
        if item.metadata.get("check") == "parts":
            for name in item.metadata["registry"]:
                yield name, settings.of(name), None
        else:
            yield item.name, getattr(settings, item.name), item


def with_overrides(config: AgentConfig, overrides: Mapping[str, Any]) -> AgentConfig:
    """``config`` with settings replaced, each named by its path (``planner.search.expansions``).

    A section may also be given whole, by its name, as a mapping of its fields or as a settings
    object (``planner={"kind": "regression"}``, ``explorer={"sweep": {"lane": 4}}``).

    Raises:
        ConfigError: an unknown setting, or a value its field refuses.
    """
    for path, value in overrides.items():
        config = _replaced(config, path.split("."), value, "agent config")
    return config


def _replaced(settings: Any, path: list[str], value: Any, where: str) -> Any:
    head, rest = path[0], path[1:]
    known = {name: item for name, _, item in settings_tree(settings)}
    if head not in known:
        raise ConfigError(f"{where}: unknown setting {head!r} (known: {', '.join(sorted(known))})")
    is_part = known[head] is None
    current = settings.of(head) if is_part else getattr(settings, head)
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
        if is_part:
            return dataclasses.replace(settings, parts={**settings.parts, head: new})
        return dataclasses.replace(settings, **{head: new})
    except TypeError as exc:
        raise ConfigError(f"{where}.{head}: {exc}") from None


GENERAL_AGENT = AgentConfig()
"""The SBL agent's parameters for any environment (``sbl run --env``): MiniGrid's small grid
wants a coin flip per step and a 150-expansion search."""

ARENA_AGENT = with_overrides(
    AgentConfig(),
    {
        "explorer.kind": "sweep",
        "explorer.sweep.run": 8,
        "goal.visible": "shown-panorama",
        "goal.hidden": "panorama",
        "goal.search_burst": 0,
        "planner.search.expansions": 60,
        "planner.search.step_cost": 0.03,
        "planner.search.gain_counts_steps": True,
    },
)
"""The SBL agent's parameters in the arena: a hidden goal is remembered by the panorama seen
while dwelling on it and homed on by line searches (``panorama``), searched for by a sweep
(``sweep``; runs of up to 8 random actions where the sweep cannot learn its actions); it plans
with 60 expansions and a plan must gain more than its step cost, 0.03 an action. Why, and what each
changes, is measured by ``benchmarks/agent_quality.py`` (see the README's design choices)."""

PRESETS: Mapping[str, AgentConfig] = {"arena": ARENA_AGENT, "general": GENERAL_AGENT}
"""The named configurations :func:`sbl.agent.build_agent` starts from."""
