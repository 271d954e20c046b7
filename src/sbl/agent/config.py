"""The SBL agent's parameters, checked when made (a saved agent state carries them too)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

from sbl.errors import ConfigError
from sbl.learner import LearnerConfig
from sbl.planner import PlannerConfig

__all__ = ["ARENA_AGENT", "PLANNERS", "AgentConfig"]

PLANNERS = ("search", "regression")
"""The planners the agent can use (``AgentConfig.planner_kind``)."""

_RATES = ("explore_rate", "explore_persistence")
_DISTANCES = ("goal_tolerance", "goal_similarity", "arrival_tolerance", "replan_distance")
_AT_LEAST_ONE = ("place_patience", "give_up_after", "stuck_patience", "commit_steps", "explore_run")
_AT_LEAST_ZERO = ("search_burst", "stuck_burst")
MAX_COUNT = 1_000_000
"""Largest value of any count among the agent's parameters."""


@dataclass(frozen=True, slots=True)
class AgentConfig:
    """Parameters of the SBL agent.

    Attributes:
        learner: The learner's parameters.
        planner: The planner's parameters.
        explore_rate: Chance of a random action even when a plan exists, so that learning goes on.
        goal_tolerance: Scene distance under which the robot counts a goal scene as reached.
            It must be wide relative to how far one turn moves a blob.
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

    def __post_init__(self) -> None:
        if not isinstance(self.learner, LearnerConfig):
            raise ConfigError(
                f"agent config learner: expected a LearnerConfig, got {self.learner!r}"
            )
        if not isinstance(self.planner, PlannerConfig):
            raise ConfigError(
                f"agent config planner: expected a PlannerConfig, got {self.planner!r}"
            )
        for item in fields(self):
            name, value = item.name, getattr(self, item.name)
            if name in _RATES and not (_is_number(value) and 0 <= value <= 1):
                raise ConfigError(
                    f"agent config {name}: expected a number in [0, 1], got {value!r}"
                )
            if name in _DISTANCES and not (_is_number(value) and 0 < value < math.inf):
                raise ConfigError(
                    f"agent config {name}: expected a finite number > 0, got {value!r}"
                )
            least = 1 if name in _AT_LEAST_ONE else 0 if name in _AT_LEAST_ZERO else None
            if least is not None and not (
                isinstance(value, int)
                and not isinstance(value, bool)
                and least <= value <= MAX_COUNT
            ):
                raise ConfigError(
                    f"agent config {name}: expected an integer from {least} to {MAX_COUNT:,}, "
                    f"got {value!r}"
                )
        if self.planner_kind not in PLANNERS:
            raise ConfigError(
                f"planner: expected one of {', '.join(PLANNERS)}, got {self.planner_kind!r}"
            )


def _is_number(value: object) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool) and not math.isnan(value)


ARENA_AGENT = AgentConfig(
    explore_run=8,
    planner=PlannerConfig(expansions=60, step_cost=0.03, gain_counts_steps=True),
)
"""The SBL agent's parameters in the arena. It explores in runs, which find a hidden platform
more often there (``benchmarks/agent_quality.py --goal hidden``, 20 seeds, measured with the
planner rule of the time: trial 1 found on 13 against 10 of 20, trials 2-3 at 16.7× against 24.6×
the oracle; with the gain rule below, 15.1× [10.6, 18.9]); in MiniGrid's small grid, runs of
turns are wasted, and a coin flip per step does better (``tests/runner/test_any_env.py``). It
plans with 60 expansions, not 150, which keeps ``sbl experiment all`` within its budget (in
MiniGrid 150 are needed: later trials' median 17 against 32.5). A plan must gain more than its
step cost, 0.03 an action (``gain_counts_steps``): with the learned model this is what the arena
needs (``benchmarks/agent_quality.py``, visible goal, 80 seeds: trials 2-3 at 5.10× [4.00, 6.76]
the oracle against 7.60× [5.75, 10.57] with MiniGrid's rule and 0.1 an action; also better on the
colours and small worlds and the hidden goal), where MiniGrid needs the other rule."""
