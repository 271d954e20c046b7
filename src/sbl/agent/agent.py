"""The SBL agent: predict → act → observe → analyse → adapt (Fig. 2), with goals.

The agent sees only scenes (and, for hidden goals, the goal signal as a reward); it never reads
the simulator's state. Its loop learns the model and delegates the rest to three parts chosen by
name in its config (:mod:`sbl.agent.parts`): a **planner** that heads for target scenes over the
learned rules, a **goal source** that says what the targets are (the shown goal, or the hidden
goal's remembered places), and an **explorer** that acts where the model offers nothing.
"""

from __future__ import annotations

import sys
import warnings
from collections.abc import Callable, Collection, Mapping, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sbl.agent.config import GENERAL_AGENT, AgentConfig
from sbl.agent.config_io import config_from_json, config_to_json
from sbl.agent.goals import GoalMemory
from sbl.agent.motion import ActionRoles
from sbl.agent.parts import (
    EXPLORERS,
    GOAL_SOURCES,
    PLANNERS,
    Explorer,
    GoalSource,
    Planner,
    Registry,
)
from sbl.agent.state_io import Action, decode, encode, state_object
from sbl.contracts import ScenePredictor
from sbl.errors import ConfigError, ModelError, SblWarning
from sbl.io import atomic_write_json, gc_paused, loads_json, read_text, shown
from sbl.learner import Learner
from sbl.learner.model_io import MAX_MODEL_BYTES
from sbl.percepts import Scene
from sbl.planner import FeatureScales, goal_distance, scene_distance
from sbl.seeds import checked_seed

#: Builds, from a step's ``info``, the predictor the planner uses instead of the learned model
#: (benchmarks plug in the true next scene to measure the planner apart from the model).
PredictorFactory = Callable[[Mapping[str, Any]], ScenePredictor]

__all__ = ["PredictorFactory", "SblAgent"]

STATE_FORMAT = "sbl-agent"
STATE_VERSION = 3

#: The keys of a saved agent state (every one required, no other allowed).
_STATE_KEYS = (
    "format",
    "version",
    "actions",
    "config",
    "learner",
    "scales",
    "counters",
    "idle",
    "roles",
    "source",
    "parts",
)
_SOURCES = {"choices": ("hidden", "visible")}

#: Scene distance under which an action counts as having changed nothing (it was blocked).
IDLE_DISTANCE = 0.05

#: The parts, in the order their random streams are spawned from the agent's seed.
PART_NAMES = ("planner", "visible_goal", "hidden_goal", "explorer")


@dataclass
class _Counters:
    actions: int = 0
    planned: int = 0
    random: int = 0
    goal_signals: int = 0
    goal_failures: int = 0
    goal_moves_noticed: int = 0


class SblAgent:
    """Surprise-based learner that plans over its own rules; implements :class:`sbl.Agent`.

    It is also a :class:`~sbl.contracts.LearningAgent` (the runner reports its learner) and a
    :class:`~sbl.contracts.DwellingAgent` (on a found hidden goal it looks around).
    """

    name = "sbl"

    def __init__(
        self,
        action_names: Sequence[str],
        *,
        seed: int,
        config: AgentConfig | None = None,
        predictor: PredictorFactory | None = None,
    ) -> None:
        # What the state reader (from_json) refuses is refused here too: what is saved loads.
        checked_seed(seed, where="SblAgent")
        if isinstance(action_names, str | bytes) or not isinstance(action_names, Collection):
            kind = type(action_names).__name__
            raise TypeError(f"SblAgent: action_names must be a sequence of names, got {kind}")
        if not action_names:
            raise ConfigError("SblAgent needs at least one action")
        self.actions: tuple[str, ...] = tuple(action_names)
        for k, name in enumerate(self.actions):
            if not isinstance(name, str):
                raise TypeError(f"SblAgent: action_names[{k}] must be a string, got {name!r}")
            if not name or name in self.actions[:k]:
                why = "is empty" if not name else "is given twice"
                raise ConfigError(f"SblAgent: action_names[{k}] {name!r} {why}")
        self.config = config or GENERAL_AGENT
        self.learner = Learner(self.config.learner)
        self.scales = FeatureScales()
        self.counters = _Counters()
        self._predictor = predictor
        self._rngs = _streams(seed)
        self._planner: Planner = self._built("planner")
        self._visible: GoalSource = self._built("visible_goal")
        self._hidden: GoalSource = self._built("hidden_goal")
        self._explorer: Explorer = self._built("explorer")
        self._source: GoalSource = self._hidden
        self._idle: set[str] = set()
        self._roles = ActionRoles()
        self._dwelling = False
        self.decision = ""
        """How the last action was chosen: homing, plan, explore, random (or dwell)."""
        self._controllable_cache: tuple[tuple[int, int], set[str]] = ((0, -1), set())

    def _kind(self, role: str) -> tuple[Registry[Any], str, Any]:
        # The registry, the part's name and its own settings, for one of PART_NAMES.
        config = self.config
        kinds: dict[str, tuple[Registry[Any], Any, str]] = {
            "planner": (PLANNERS, config.planner, config.planner.kind),
            "visible_goal": (GOAL_SOURCES, config.goal, config.goal.visible),
            "hidden_goal": (GOAL_SOURCES, config.goal, config.goal.hidden),
            "explorer": (EXPLORERS, config.explorer, config.explorer.kind),
        }
        registry, section, name = kinds[role]
        return registry, name, section.of(name)

    def _built(self, role: str) -> Any:
        registry, name, settings = self._kind(role)
        return registry.get_part(name)(settings, self._rngs[role])

    # -- what the parts see of the agent (sbl.agent.parts.AgentContext) ------------------------

    @property
    def idle(self) -> Collection[str]:
        """Actions that changed nothing the last time they were taken (blocked)."""
        return self._idle

    @property
    def roles(self) -> ActionRoles:
        """What the actions do, learned from what changed when (:mod:`sbl.agent.motion`)."""
        return self._roles

    @property
    def goals(self) -> GoalMemory:
        """The hidden goal's memory (the ``places`` goal source's; empty for another source)."""
        memory = getattr(self._hidden, "memory", None)
        return memory if isinstance(memory, GoalMemory) else GoalMemory()

    @property
    def parts(self) -> Mapping[str, Planner | GoalSource | Explorer]:
        """The agent's parts by role: planner, visible_goal, hidden_goal, explorer."""
        return dict(zip(PART_NAMES, self._part_list(), strict=True))

    def _part_list(self) -> tuple[Planner, GoalSource, GoalSource, Explorer]:
        return (self._planner, self._visible, self._hidden, self._explorer)

    def controllable(self) -> set[str]:
        """Only percepts the model knows how to change can guide the search or judge arrival."""
        # The model changes only in observe, so one look at its rules serves a whole step.
        key = (id(self.learner), self.learner.steps)
        cached, percepts = self._controllable_cache
        if cached != key:
            percepts = {f.percept for rule in self.learner.rules for f in rule.effects}
            self._controllable_cache = (key, percepts)
        return percepts

    def predictor(self, info: Mapping[str, Any]) -> ScenePredictor | None:
        """The predictor plugged in instead of the learned model, if any."""
        return None if self._predictor is None else self._predictor(info)

    def drop_plan(self) -> None:
        """Forget the planner's plan."""
        self._planner.drop()

    def burst(self, actions: int) -> None:
        """Ask the explorer for ``actions`` random actions next."""
        self._explorer.burst(actions)

    # -- the Agent protocol -------------------------------------------------------------------

    def begin_trial(self, scene: Scene, info: Mapping[str, Any], goal: Scene | None) -> None:
        """Start a trial; ``goal`` is a visible goal scene, or None to seek the hidden goal."""
        self._planner.begin_trial()
        self._visible.begin_trial(goal)
        self._hidden.begin_trial(goal)
        self._source = self._hidden if goal is None else self._visible
        self._explorer.begin_trial()
        self.scales.observe(scene)
        if goal is not None:
            self.scales.observe(goal)

    def act(self, scene: Scene, info: Mapping[str, Any]) -> str:
        """Follow the planner towards the goal source's targets, or explore."""
        self.counters.actions += 1
        steered = self._source.steer(self, scene)
        if steered is not None:
            self.counters.planned += 1
            self._planner.drop()
            self.decision = "homing"
            return steered
        self._source.retarget(self)
        targets = self._source.targets(self)
        if targets is None:
            self.decision = "explore"
            return self._random(self._explorer.explore(self))
        interjected = self._explorer.interject(self)
        if interjected is not None:
            self.decision = "random"
            return self._random(interjected)
        chosen = self._planner.choose(self, scene, targets, info)
        if chosen is None:
            self.decision = "random"
            return self._random(self._explorer.fallback(self))
        self.counters.planned += 1
        self.decision = "plan"
        return chosen

    @property
    def dwells_on_shown_goal(self) -> bool:
        """Whether the visible goal's source asks to dwell on a reached shown goal."""
        return bool(getattr(self._visible, "dwells_on_shown_goal", False))

    def dwell(self, scene: Scene, info: Mapping[str, Any]) -> str:
        """An action while staying on a found goal (``DwellingAgent``).

        A hidden goal, or a shown one where the visible goal's source asks to dwell.
        """
        self.counters.actions += 1
        chosen = self._source.dwell_action(self)
        self._dwelling = True
        self.decision = "dwell"
        return chosen if chosen is not None else self._random(self._explorer.fallback(self))

    def _random(self, action: str) -> str:
        self.counters.random += 1
        self._planner.drop()
        return action

    def observe(
        self, before: Scene, action: str, after: Scene, reward: float, info: Mapping[str, Any]
    ) -> None:
        """Learn from the transition, then tell the parts what came of it."""
        self.learner.observe(before, action, after)
        if self._dwelling:
            self._source.dwelt(action, reward > 0)
            self._dwelling = False
        changed = scene_distance(after, before, self.scales) >= IDLE_DISTANCE
        if changed:
            self._idle = set()
        else:
            self._idle.add(action)  # it changed nothing here (blocked): try another
        self._explorer.observe(action, changed)
        self.scales.observe(after)
        self._roles.observe(before, action, after, self.scales, changed)
        self._planner.observe(self, action, after)
        if reward > 0:
            self.counters.goal_signals += 1
            self._source.signal(self, after)
        else:
            miss = self._source.check(self, after)
            if miss is not None:
                self.counters.goal_failures += 1
                self._planner.drop()
                # The platform is often a step or two away from where its view matched.
                self._explorer.burst(self.config.goal.search_burst)
                if miss.moved:
                    self.counters.goal_moves_noticed += 1
        self._source.retarget(self)
        targets = self._source.targets(self)
        if targets is not None:
            distance = goal_distance(after, targets, self.scales, self.controllable())
            if self._explorer.progress(distance):
                self._planner.drop()

    def end_trial(self, reached: bool) -> None:
        """What was learned is kept for the next trial; the plan is not."""
        self._planner.drop()

    # -- state -----------------------------------------------------------------------------

    def to_json(self) -> dict[str, Any]:
        """The agent's whole state: model, parts with their random streams, scales, counters.

        A state saved between trials (or at any step outside ``act`` → ``observe``) continues
        exactly as the original would (format version 3). Not saved: the predictor plugged in
        (a benchmark's, given again), ``decision`` (how the last action was chosen: a report,
        not a state), the dwell under way (only inside ``dwell`` → ``observe``) and the cache of
        controllable percepts (rebuilt from the model).
        """
        return {
            "format": STATE_FORMAT,
            "version": STATE_VERSION,
            "actions": list(self.actions),
            # The learner's own JSON: it leaves out later settings at their defaults.
            "config": config_to_json(self.config),
            "learner": self.learner.to_json(),
            "scales": self.scales.to_json(),
            "counters": encode(self.counters, _Counters),
            "idle": encode(self._idle, set[str]),
            "roles": self._roles.to_json(),
            "source": "hidden" if self._source is self._hidden else "visible",
            "parts": {
                role: {"state": part.state(), "rng": self._rngs[role].bit_generator.state}
                for role, part in self.parts.items()
            },
        }

    @classmethod
    def from_json(cls, raw: Any, *, where: str = "agent state") -> SblAgent:
        """Rebuild an agent saved with :meth:`to_json`; it continues exactly as the original.

        Strict: every key :meth:`to_json` writes is required and no other is allowed, and each
        value is checked (types, signs, finiteness, the agent's own action names).

        Raises:
            ModelError: one line naming ``where`` and the key.
        """
        if not isinstance(raw, dict) or raw.get("format") != STATE_FORMAT:
            raise ModelError(f"{where}: not an sbl agent state (format {STATE_FORMAT!r} expected)")
        version = raw.get("version")
        if version in (1, 2):
            raise ModelError(
                f"{where}: an agent state of version {version} (an older sbl); this sbl reads "
                f"version {STATE_VERSION}: adopt its model with sbl learn, or run again to save "
                "a new one"
            )
        if version != STATE_VERSION:
            raise ModelError(f"{where}: unsupported version {version!r}")
        _check_keys(raw, _STATE_KEYS, f"{where}: ")
        actions = raw["actions"]
        if (
            not isinstance(actions, list)
            or not actions
            or not all(isinstance(a, str) and a for a in actions)
            or len(set(actions)) != len(actions)
        ):
            raise ModelError(f"{where}: actions: expected a list of distinct action names")
        try:
            config = config_from_json(raw["config"])
        except (ConfigError, ModelError) as exc:
            raise ModelError(f"{where}: config: {exc}") from None
        parts = state_object(raw["parts"], f"{where}: parts")
        _check_keys(parts, PART_NAMES, f"{where}: parts.")
        try:
            agent = cls(actions, seed=0, config=config)
            agent.learner = Learner.from_json(raw["learner"], where=f"{where}: learner")
            agent.scales = FeatureScales.from_json(raw["scales"])
            agent.counters = decode(raw["counters"], _Counters, f"{where}: counters")
            agent._idle = decode(raw["idle"], set[Action], f"{where}: idle", actions=actions)
            agent._roles = ActionRoles.from_json(
                raw["roles"], where=f"{where}: roles", actions=actions
            )
            agent._restore_parts(parts, where=f"{where}: parts")
            source = decode(raw["source"], str, f"{where}: source", meta=_SOURCES)
            agent._source = agent._hidden if source == "hidden" else agent._visible
        except ModelError as exc:
            message = str(exc)
            raise ModelError(
                message if message.startswith(where) else f"{where}: {message}"
            ) from None
        except (KeyError, TypeError, ValueError, AssertionError, OverflowError) as exc:
            raise ModelError(f"{where}: malformed agent state ({exc!r})") from None
        return agent

    def _restore_parts(self, parts: Mapping[str, Any], *, where: str) -> None:
        built: dict[str, Any] = {}
        for role in PART_NAMES:
            saved = state_object(parts[role], f"{where}.{role}")
            _check_keys(saved, ("state", "rng"), f"{where}.{role}.")
            rng = self._rngs[role]
            try:  # numpy checks the state it is given
                rng.bit_generator.state = saved["rng"]
            except (TypeError, ValueError, KeyError) as exc:
                raise ModelError(f"{where}.{role}.rng: not a generator's state ({exc})") from None
            registry, name, settings = self._kind(role)
            at = f"{where}.{role}.state"
            built[role] = registry.get_part(name).from_state(
                saved["state"], settings, rng, where=at, actions=self.actions
            )
        self._planner = built["planner"]
        self._visible = built["visible_goal"]
        self._hidden = built["hidden_goal"]
        self._explorer = built["explorer"]

    def save(self, path: str | Path) -> Path:
        """Write the state as JSON, atomically."""
        return atomic_write_json(path, self.to_json(), indent=None)

    @classmethod
    def load(cls, path: str | Path) -> SblAgent:
        """Read a state written by :meth:`save`; errors name the file."""
        return cls.from_json(_read_json(path), where=shown(str(path)))

    @classmethod
    def load_or_adopt(
        cls,
        path: str | Path,
        actions: Sequence[str],
        *,
        seed: int,
        config: AgentConfig | None = None,
    ) -> SblAgent:
        """Read an agent state, or adopt a learner model (``sbl learn --model-out``).

        A model becomes a new agent with these ``actions``, ``seed`` and ``config``; a saved
        agent keeps its own config. Errors name the file.
        """
        raw = _read_json(path)
        if isinstance(raw, dict) and raw.get("format") == "sbl-model":
            agent = cls(actions, seed=seed, config=config)
            agent.learner = Learner.from_json(raw, where=shown(str(path)))
            _warn_of_unknown_actions(agent.learner, actions, path)
            return agent
        agent = cls.from_json(raw, where=shown(str(path)))
        if agent.actions != tuple(actions):
            raise ModelError(
                f"{shown(str(path))}: the agent knows actions {agent.actions}, not {actions}"
            )
        return agent


def _check_keys(raw: Mapping[str, Any], keys: Sequence[str], prefix: str) -> None:
    # Every key required, no other allowed; ``prefix`` names the object (``FILE: parts.``).
    missing = [key for key in keys if key not in raw]
    if missing:
        raise ModelError(f"{prefix}{missing[0]}: missing")
    extra = sorted(str(key) for key in set(raw) - set(keys))
    if extra:
        raise ModelError(f"{prefix}{shown(extra[0])}: unknown key (known: {', '.join(keys)})")


def _streams(seed: int) -> dict[str, np.random.Generator]:
    # Every part draws from a generator of its own, so that changing one part's use of random
    # numbers never shifts another's.
    children = np.random.SeedSequence(seed).spawn(len(PART_NAMES))
    return {
        name: np.random.default_rng(child) for name, child in zip(PART_NAMES, children, strict=True)
    }


def _warn_of_unknown_actions(learner: Learner, actions: Sequence[str], path: str | Path) -> None:
    # A model of another robot's actions is kept (its rules stay), but never silently.
    spoken = set(learner.actions) | {rule.action for rule in learner.rules}
    missing = sorted(spoken - set(actions))
    if missing:
        listed = ", ".join(shown(repr(name)) for name in missing[:5])
        more = f" and {len(missing) - 5} more" if len(missing) > 5 else ""
        warnings.warn(
            SblWarning(
                f"{shown(str(path))}: the model has rules for actions this agent lacks "
                f"({listed}{more}); they are kept but never used"
            ),
            stacklevel=3,
        )


def _read_json(path: str | Path) -> Any:
    text = read_text(path, what="agent state", error=ModelError, limit=MAX_MODEL_BYTES)
    # Any finite number: a long run's second moments pass 1e12; Learner.from_json checks them.
    with gc_paused():  # a large state's load time in proportion to its size
        return loads_json(
            text, where=shown(str(path)), error=ModelError, magnitude=sys.float_info.max
        )
