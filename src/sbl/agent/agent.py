"""The SBL agent: predict → act → observe → analyse → adapt (Fig. 2), with goals.

The agent sees only scenes (and, for hidden goals, the goal signal as a reward); it never reads
the simulator's state. It plans towards a goal scene with the lookahead planner over its learned
rules and explores at random where the model offers nothing relevant.
"""

from __future__ import annotations

import re
import sys
import warnings
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass
from pathlib import Path
from typing import Any

import numpy as np

from sbl.agent.config import ARENA_AGENT, PLANNERS, AgentConfig
from sbl.agent.goals import GoalMemory, GoalScene
from sbl.errors import ConfigError, ModelError, SblWarning
from sbl.io import atomic_write_json, gc_paused, loads_json, read_text, shown
from sbl.learner import Learner, LearnerConfig
from sbl.learner.model_io import MAX_MODEL_BYTES
from sbl.percepts import Scene
from sbl.planner import (
    FeatureScales,
    PlannerConfig,
    ScenePredictor,
    goal_distance,
    plan,
    scene_distance,
)
from sbl.planner.regression import regression_action

#: Builds, from a step's ``info``, the predictor the planner uses instead of the learned model
#: (benchmarks plug in the true next scene to measure the planner apart from the model).
PredictorFactory = Callable[[Mapping[str, Any]], ScenePredictor]

__all__ = ["ARENA_AGENT", "PLANNERS", "AgentConfig", "SblAgent"]

STATE_FORMAT = "sbl-agent"
STATE_VERSION = 1


@dataclass
class _Counters:
    actions: int = 0
    planned: int = 0
    random: int = 0
    goal_signals: int = 0
    goal_failures: int = 0
    goal_moves_noticed: int = 0


class SblAgent:
    """Surprise-based learner that plans over its own rules; implements :class:`sbl.Agent`."""

    name = "sbl"

    def __init__(
        self,
        action_names: Sequence[str],
        *,
        seed: int,
        config: AgentConfig | None = None,
        predictor: PredictorFactory | None = None,
    ) -> None:
        if not action_names:
            raise ConfigError("SblAgent needs at least one action")
        self.actions: tuple[str, ...] = tuple(action_names)
        self.config = config or AgentConfig()
        self.learner = Learner(self.config.learner)
        self.goals = GoalMemory(patience=self.config.place_patience)
        self.scales = FeatureScales()
        self.counters = _Counters()
        self._predictor = predictor
        self._rng = np.random.default_rng(seed)
        self._goal: Scene | None = None
        self._plan: list[tuple[str, Scene]] = []
        self._target: int | None = None
        self._towards_target = 0
        self._best_distance = float("inf")
        self._no_progress = 0
        self._burst = 0
        self._last_place: int | None = None
        self._last_random: str | None = None
        self._dwell_stats: dict[str, tuple[int, int]] = {}
        self._dwelling: str | None = None

        self._idle: set[str] = set()
        self._run_action: str | None = None
        self._run_left = 0
        self._controllable_cache: tuple[tuple[int, int], set[str]] = ((0, -1), set())

    # -- the Agent protocol -------------------------------------------------------------------

    def begin_trial(self, scene: Scene, info: Mapping[str, Any], goal: Scene | None) -> None:
        """Start a trial; ``goal`` is a visible goal scene, or None to seek the hidden goal."""
        self._goal = goal
        self._plan = []
        self._target = None
        self._towards_target = 0
        self._best_distance = float("inf")
        self._no_progress = 0
        self._burst = 0
        self._last_place = None
        self.scales.observe(scene)
        if goal is not None:
            self.scales.observe(goal)

    def act(self, scene: Scene, info: Mapping[str, Any]) -> str:
        """Follow the current plan, replan, or explore."""
        self.counters.actions += 1
        if info.get("dwelling"):
            return self._dwell_action()
        targets = self._targets()
        if targets is None:
            return self._explore()
        if self._burst > 0 or self._rng.random() < self.config.explore_rate:
            self._burst = max(0, self._burst - 1)
            return self._random_action()
        if self.config.planner_kind == "regression":
            chosen = regression_action(
                self.learner,
                scene,
                targets,
                self.scales,
                percepts=self._controllable(),
                avoid=self._idle,
            )
            if chosen is None:
                return self._random_action()
            self.counters.planned += 1
            return chosen
        if not self._plan:
            found = plan(
                self.learner,
                scene,
                targets,
                self.actions,
                self.scales,
                self.config.planner,
                percepts=self._controllable(),
                predictor=None if self._predictor is None else self._predictor(info),
            )
            if found is None:
                return self._random_action()
            steps = list(zip(found.actions, found.predicted, strict=True))
            self._plan = steps[: self.config.commit_steps]
        self.counters.planned += 1
        return self._plan[0][0]

    def observe(
        self, before: Scene, action: str, after: Scene, reward: float, info: Mapping[str, Any]
    ) -> None:
        """Learn from the transition, then keep or drop the plan and update the goal memory."""
        self.learner.observe(before, action, after)
        if self._dwelling is not None:
            tried, stayed = self._dwell_stats.get(self._dwelling, (0, 0))
            self._dwell_stats[self._dwelling] = (tried + 1, stayed + int(reward > 0))
            self._dwelling = None
        if scene_distance(after, before, self.scales) < 0.05:
            self._idle.add(action)  # it changed nothing here (blocked): try another
            if action == self._run_action:
                self._run_left = 0  # this run is over
        else:
            self._idle = set()
        self.scales.observe(after)
        self._follow_up(action, after)
        if reward > 0:
            self._goal_signal(after)
        elif self._goal is None and self._target is not None:
            self._check_target(after)
        self._track_progress(after)

    def end_trial(self, reached: bool) -> None:
        """Nothing to close: what was learned is kept for the next trial."""
        self._plan = []

    # -- planning helpers ------------------------------------------------------------------

    def _dwell_action(self) -> str:
        # On the platform, look around with the action that has best kept the goal signal (an
        # untried one first, at random): turning on the spot, as it turns out, not driving off.
        def score(action: str) -> float:
            tried, stayed = self._dwell_stats.get(action, (0, 0))
            return (stayed + 1.0) / (tried + 2.0)

        best = max(score(action) for action in self.actions)
        choices = [action for action in self.actions if score(action) == best]
        self._dwelling = choices[int(self._rng.integers(len(choices)))]
        return self._dwelling

    def _explore(self) -> str:
        # Run and tumble: repeat one action for a random run, cut short when it stops changing
        # what the robot sees (it is blocked); covers ground a coin flip per step would not.
        self.counters.random += 1
        self._plan = []
        if self._run_left <= 0 or self._run_action is None:
            self._run_action = self.actions[int(self._rng.integers(len(self.actions)))]
            self._run_left = int(self._rng.integers(1, self.config.explore_run + 1))
        self._run_left -= 1
        return self._run_action

    def _random_action(self) -> str:
        self.counters.random += 1
        self._plan = []
        # Keeping a random action for a while covers ground a coin flip per step would not.
        persistence = self.config.explore_persistence
        if self._last_random is not None and persistence > 0 and self._rng.random() < persistence:
            return self._last_random
        self._last_random = self.actions[int(self._rng.integers(len(self.actions)))]
        return self._last_random

    def _targets(self) -> list[Scene] | None:
        if self._goal is not None:
            return [self._goal]
        live = self.goals.live_places()
        if not live:
            return None
        if self._target not in live:
            self._target = live[0]
            self._towards_target = 0
            self._plan = []
        views = self.goals.live_views_of(self._target)
        return views or None

    def _controllable(self) -> set[str]:
        # Only percepts the model knows how to change can guide the search or judge arrival.
        # The model changes only in observe, so one look at its rules serves a whole step.
        key = (id(self.learner), self.learner.steps)
        cached, percepts = self._controllable_cache
        if cached != key:
            percepts = {f.percept for rule in self.learner.rules for f in rule.effects}
            self._controllable_cache = (key, percepts)
        return percepts

    def _follow_up(self, action: str, after: Scene) -> None:
        if not self._plan or self._plan[0][0] != action:
            self._plan = []
            return
        _, expected = self._plan.pop(0)
        # A surprise revises the model, but the plan stands while what came is what the plan
        # expected: replanning on every surprise replanned on most steps, at great cost.
        off_course = goal_distance(after, [expected], self.scales, self._controllable())
        if off_course > self.config.replan_distance:
            self._plan = []

    def _track_progress(self, after: Scene) -> None:
        targets = self._targets()
        if targets is None:
            return
        distance = goal_distance(after, targets, self.scales, self._controllable())
        if distance < self._best_distance - 1e-9:
            self._best_distance = distance
            self._no_progress = 0
            return
        self._no_progress += 1
        if self._no_progress >= self.config.stuck_patience:
            self._no_progress = 0
            self._best_distance = float("inf")
            self._burst = self.config.stuck_burst
            self._plan = []

    # -- hidden goals ----------------------------------------------------------------------

    def _nearest_place(self, scene: Scene) -> tuple[int | None, float]:
        best: tuple[int | None, float] = (None, float("inf"))
        for view in self.goals.views:
            d = goal_distance(scene, [view.scene], self.scales)
            if d < best[1]:
                best = (view.place, d)
        return best

    def _goal_signal(self, scene: Scene) -> None:
        self.counters.goal_signals += 1
        if self._goal is not None:
            return
        place, distance = self._nearest_place(scene)
        if self._last_place is not None:
            place = self._last_place
        elif place is None or distance > self.config.goal_tolerance:
            place = self.goals.new_place()
        else:
            self.goals.credit(place)
        self._last_place = place
        if distance > self.config.goal_similarity:
            self.goals.add(GoalScene(scene, place, successes=1))
        self._target = None

    def _check_target(self, after: Scene) -> None:
        assert self._target is not None
        self._towards_target += 1
        views = self.goals.live_views_of(self._target)
        controllable = self._controllable()
        distances = [goal_distance(after, [view], self.scales, controllable) for view in views]
        nearest = min(range(len(views)), key=distances.__getitem__) if views else None
        timed_out = self._towards_target > self.config.give_up_after
        if nearest is not None and distances[nearest] < self.config.arrival_tolerance:
            self.goals.debit_view(views[nearest])
        elif timed_out:
            self.goals.debit(self._target)
        if timed_out or (
            nearest is not None and distances[nearest] < self.config.arrival_tolerance
        ):
            self.counters.goal_failures += 1
            self._target = None
            self._plan = []
            # The platform is often a step or two away from where its view matched: look around.
            self._burst = self.config.search_burst
            if self.goals.goal_moved:
                self.counters.goal_moves_noticed += 1

    # -- state -----------------------------------------------------------------------------

    def to_json(self) -> dict[str, Any]:
        """All the agent keeps across trials: model, goal scenes, scales, counters, generator.

        A state saved between trials continues exactly; a trial's own progress (its goal, plan,
        target) is not kept, so a state saved mid-trial resumes at the start of a new trial.
        """
        return {
            "format": STATE_FORMAT,
            "version": STATE_VERSION,
            "actions": list(self.actions),
            "config": asdict(self.config),
            "learner": self.learner.to_json(),
            "goals": self.goals.to_json(),
            "scales": self.scales.to_json(),
            "counters": asdict(self.counters),
            "dwell": {name: list(v) for name, v in sorted(self._dwell_stats.items())},
            "rng": self._rng.bit_generator.state,
        }

    @classmethod
    def from_json(cls, raw: Any, *, where: str = "agent state") -> SblAgent:
        """Rebuild an agent saved with :meth:`to_json`; it continues exactly as the original."""
        if not isinstance(raw, dict) or raw.get("format") != STATE_FORMAT:
            raise ModelError(f"{where}: not an sbl agent state (format {STATE_FORMAT!r} expected)")
        if raw.get("version") != STATE_VERSION:
            raise ModelError(f"{where}: unsupported version {raw.get('version')!r}")
        actions = raw.get("actions")
        if (
            not isinstance(actions, list)
            or not actions
            or not all(isinstance(a, str) and a for a in actions)
            or len(set(actions)) != len(actions)
        ):
            raise ModelError(f"{where}: actions: expected a list of distinct action names")
        try:
            config = _config_from_json(raw.get("config"))
        except (ConfigError, ModelError) as exc:
            raise ModelError(f"{where}: config: {exc}") from None
        counters = raw.get("counters")
        if not isinstance(counters, dict) or not all(
            isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in counters.values()
        ):
            raise ModelError(f"{where}: counters: expected an object of counts >= 0")
        try:
            agent = cls(actions, seed=0, config=config)
            agent.learner = Learner.from_json(raw["learner"], where=f"{where}.learner")
            agent.goals = GoalMemory.from_json(raw["goals"], where=f"{where}.goals")
            agent.scales = FeatureScales.from_json(raw["scales"])
            agent.counters = _Counters(**counters)
            agent._dwell_stats = _dwell_from_json(raw.get("dwell", {}))
            agent._rng.bit_generator.state = raw["rng"]
        except ModelError as exc:
            message = str(exc)
            raise ModelError(
                message if message.startswith(where) else f"{where}: {message}"
            ) from None
        except (KeyError, TypeError, ValueError, AssertionError, OverflowError) as exc:
            raise ModelError(f"{where}: malformed agent state ({exc!r})") from None
        return agent

    def save(self, path: str | Path) -> Path:
        """Write the state as JSON, atomically."""
        return atomic_write_json(path, self.to_json(), indent=None)

    @classmethod
    def load(cls, path: str | Path) -> SblAgent:
        """Read a state written by :meth:`save`; errors name the file."""
        return cls.from_json(_read_json(path), where=shown(str(path)))

    @classmethod
    def load_or_adopt(cls, path: str | Path, actions: Sequence[str], *, seed: int) -> SblAgent:
        """Read an agent state, or adopt a learner model (``sbl learn --model-out``).

        A model becomes a new agent with these ``actions`` and ``seed``; errors name the file.
        """
        raw = _read_json(path)
        if isinstance(raw, dict) and raw.get("format") == "sbl-model":
            agent = cls(actions, seed=seed)
            agent.learner = Learner.from_json(raw, where=shown(str(path)))
            _warn_of_unknown_actions(agent.learner, actions, path)
            return agent
        agent = cls.from_json(raw, where=shown(str(path)))
        if agent.actions != tuple(actions):
            raise ModelError(
                f"{shown(str(path))}: the agent knows actions {agent.actions}, not {actions}"
            )
        return agent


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


def _dwell_from_json(raw: Any) -> dict[str, tuple[int, int]]:
    if not isinstance(raw, dict) or not all(
        isinstance(v, list)
        and len(v) == 2
        and all(isinstance(n, int) and not isinstance(n, bool) and n >= 0 for n in v)
        for v in raw.values()
    ):
        raise ModelError("dwell: expected an object of [kept, tried] counts by action")
    return {str(name): (v[0], v[1]) for name, v in raw.items()}


def _config_from_json(raw: Any) -> AgentConfig:
    if not isinstance(raw, dict):
        raise ModelError(f"expected an object of settings, got {type(raw).__name__}")
    values = dict(raw)
    try:
        learner = LearnerConfig(**_settings(values.pop("learner", {}), "learner"))
        planner = PlannerConfig(**_settings(values.pop("planner", {}), "planner"))
        return AgentConfig(learner=learner, planner=planner, **values)
    except TypeError as exc:  # an unknown key
        unknown = re.search(r"keyword argument '([^']*)'", str(exc))
        name = unknown.group(1) if unknown else str(exc)
        raise ModelError(f"unknown setting {name!r}") from None


def _settings(raw: Any, name: str) -> dict[str, Any]:
    if not isinstance(raw, dict):
        raise ModelError(f"{name}: expected an object of settings, got {type(raw).__name__}")
    return raw
