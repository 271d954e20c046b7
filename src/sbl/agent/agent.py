"""The SBL agent: predict → act → observe → analyse → adapt (Fig. 2), with goals.

The agent sees only scenes (and, for hidden goals, the goal signal as a reward); it never reads
the simulator's state. It plans towards a goal scene with the lookahead planner over its learned
rules and explores at random where the model offers nothing relevant.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Mapping, Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from sbl.agent.goals import GoalMemory, GoalScene
from sbl.errors import ConfigError, ModelError
from sbl.io import atomic_write_json
from sbl.learner import Learner, LearnerConfig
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

__all__ = ["ARENA_AGENT", "AgentConfig", "SblAgent"]

PLANNERS = ("search", "regression")
STATE_FORMAT = "sbl-agent"
STATE_VERSION = 1


@dataclass(frozen=True, slots=True)
class AgentConfig:
    """Parameters of the SBL agent.

    Attributes:
        learner: The learner's parameters.
        planner: The planner's parameters.
        explore_rate: Chance of a random action even when a plan exists, so that learning goes on.
        goal_tolerance: Scene distance under which the robot counts a goal scene as reached.
            It must be wide relative to how far one turn moves a blob (SPEC §13).
        goal_similarity: A new goal view this close to a listed one is not added again.
        arrival_tolerance: Scene distance under which a hidden-goal view counts as reached; the
            goal signal must come there, so it is tighter than ``goal_tolerance``.
        place_patience: Failed arrivals at a hidden-goal place, since the goal was last found
            there, before the place is given up.
        search_burst: Random actions taken around a place reached without the goal signal.
        give_up_after: Actions spent heading for one hidden-goal place before it counts as failed.
        stuck_patience: Actions without getting closer to the goal before a random burst.
        stuck_burst: How many random actions that burst takes.
        explore_persistence: Chance that a random action repeats the previous random action.
        commit_steps: How many actions of a plan are taken before planning again from what is
            then seen; the rest of a plan is a prediction that slip and model errors spoil.
        replan_distance: How far (scene distance) what came may be from what the plan expected
            before the rest of the plan is dropped and a new one made.
        explore_run: The longest run of one action while exploring with nothing to head for
            (each run's length is drawn from 1 to this; a run ends early when blocked). 1 is a
            coin flip per step; :data:`ARENA_AGENT` explores the arena in runs of up to 8.
        planner_kind: ``search`` (best-first search over the scenes the model predicts) or
            ``regression`` (the paper's goal regression over abstracted rules, §IV.C).
    """

    def __post_init__(self) -> None:
        if self.planner_kind not in PLANNERS:
            raise ConfigError(
                f"planner: expected one of {', '.join(PLANNERS)}, got {self.planner_kind!r}"
            )

    learner: LearnerConfig = field(default_factory=LearnerConfig)
    planner: PlannerConfig = field(default_factory=PlannerConfig)
    explore_rate: float = 0.05
    goal_tolerance: float = 0.6
    goal_similarity: float = 0.3
    arrival_tolerance: float = 0.35
    place_patience: int = 2
    search_burst: int = 4
    give_up_after: int = 60
    stuck_patience: int = 8
    stuck_burst: int = 2
    explore_persistence: float = 0.0
    commit_steps: int = 12
    explore_run: int = 1
    replan_distance: float = 0.6
    planner_kind: str = "search"


ARENA_AGENT = AgentConfig(explore_run=8, planner=PlannerConfig(expansions=60))
"""The SBL agent's parameters in the arena. It explores in runs, which find a hidden platform
more often there (``benchmarks/agent_quality.py --goal hidden``, 20 seeds: trial 1 found on 13
against 10 of 20, trials 2-3 at 16.7× against 24.6× the oracle); in MiniGrid's small grid, runs of
turns are wasted, and a coin flip per step does better (``tests/runner/test_any_env.py``). It
plans with 60 expansions, not 150: on 10 seeds of the visible goal 7.4× against 6.1× the oracle,
at a third of the decision time (18 against about 54 ms an action), which keeps ``sbl experiment
all`` within its budget; in MiniGrid 150 are needed (later trials' median 17 against 32.5)."""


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
            raise ValueError("SblAgent needs at least one action")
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
        try:
            agent = cls(raw["actions"], seed=0, config=_config_from_json(raw["config"]))
            agent.learner = Learner.from_json(raw["learner"], where=f"{where}.learner")
            agent.goals = GoalMemory.from_json(raw["goals"], where=f"{where}.goals")
            agent.scales = FeatureScales.from_json(raw["scales"])
            agent.counters = _Counters(**raw["counters"])
            agent._dwell_stats = {
                str(name): (int(v[0]), int(v[1])) for name, v in raw.get("dwell", {}).items()
            }
            agent._rng.bit_generator.state = raw["rng"]
        except ModelError:
            raise
        except (KeyError, TypeError, ValueError, AssertionError) as exc:
            raise ModelError(f"{where}: malformed agent state ({exc!r})") from exc
        return agent

    def save(self, path: str | Path) -> Path:
        """Write the state as JSON, atomically."""
        return atomic_write_json(path, self.to_json(), indent=None)

    @classmethod
    def load(cls, path: str | Path) -> SblAgent:
        """Read a state written by :meth:`save`; errors name the file."""
        return cls.from_json(_read_json(path), where=str(path))

    @classmethod
    def load_or_adopt(cls, path: str | Path, actions: Sequence[str], *, seed: int) -> SblAgent:
        """Read an agent state, or adopt a learner model (``sbl learn --model-out``) into a new
        agent with these ``actions`` and ``seed``; errors name the file."""
        raw = _read_json(path)
        if isinstance(raw, dict) and raw.get("format") == "sbl-model":
            agent = cls(actions, seed=seed)
            agent.learner = Learner.from_json(raw, where=str(path))
            return agent
        agent = cls.from_json(raw, where=str(path))
        if agent.actions != tuple(actions):
            raise ModelError(f"{path}: the agent knows actions {agent.actions}, not {actions}")
        return agent


def _read_json(path: str | Path) -> Any:
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError) as exc:
        raise ModelError(f"{path}: cannot read ({exc})") from exc
    except json.JSONDecodeError as exc:
        raise ModelError(f"{path}:{exc.lineno}: not valid JSON ({exc.msg})") from exc


def _config_from_json(raw: dict[str, Any]) -> AgentConfig:
    values = dict(raw)
    learner = LearnerConfig(**values.pop("learner"))
    planner = PlannerConfig(**values.pop("planner"))
    return AgentConfig(learner=learner, planner=planner, **values)
