"""The planners the agent can use, by name: best-first search and the paper's goal regression.

Both are thin parts over :mod:`sbl.planner`, which knows nothing of the agent: ``search`` keeps
a plan of a few actions and follows it while what comes is what the plan expected; ``regression``
chooses one action at a time (§IV.C).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from sbl.agent.parts import AgentContext, Info, Planner, Targets
from sbl.agent.state_io import Action
from sbl.percepts import Scene
from sbl.planner import goal_distance, plan
from sbl.planner.regression import regression_action

if TYPE_CHECKING:
    from sbl.agent.config import AgentConfig

__all__ = ["RegressionPlanner", "SearchPlanner"]


@dataclass(init=False, repr=False, eq=False)
class _SearchState:
    _plan: list[tuple[Action, Scene]] = field(default_factory=list)
    """The plan left: actions and the scenes they are expected to bring."""


class SearchPlanner(_SearchState, Planner):
    """Best-first search over the scenes the model predicts (:func:`sbl.planner.plan`).

    The first ``commit_steps`` actions of a plan are followed, the plan dropped when what came
    is further than ``replan_distance`` from what it expected.
    """

    EXCLUDED = Planner.EXCLUDED | {"_config": "the agent's config: saved with the agent"}

    def __init__(self, config: AgentConfig, rng: np.random.Generator) -> None:
        super().__init__(config, rng)
        self._config = config

    def begin_trial(self) -> None:
        """No plan yet."""
        self._plan = []

    def choose(self, ctx: AgentContext, scene: Scene, targets: Targets, info: Info) -> str | None:
        """The plan's next action; a new plan when there is none; None when none is found."""
        if not self._plan:
            found = plan(
                ctx.learner,
                scene,
                targets,
                ctx.actions,
                ctx.scales,
                self._config.planner.search,
                percepts=ctx.controllable(),
                predictor=ctx.predictor(info),
            )
            if found is None:
                return None
            steps = list(zip(found.actions, found.predicted, strict=True))
            self._plan = steps[: self._config.planner.commit_steps]
        return self._plan[0][0]

    def observe(self, context: AgentContext, action: str, after: Scene) -> None:
        """Keep the rest of the plan while what came is what it expected."""
        if not self._plan or self._plan[0][0] != action:
            self._plan = []
            return
        _, expected = self._plan.pop(0)
        # A surprise revises the model, but the plan stands while what came is what the plan
        # expected: replanning on every surprise replanned on most steps, at great cost.
        off_course = goal_distance(after, [expected], context.scales, context.controllable())
        if off_course > self._config.planner.replan_distance:
            self._plan = []

    def drop(self) -> None:
        """Forget the plan."""
        self._plan = []


class RegressionPlanner(Planner):
    """The paper's goal regression over abstracted rules (:func:`~sbl.planner.regression`).

    Greedy and without a plan: one action is chosen at a time, to ``regression_depth``.
    """

    EXCLUDED = SearchPlanner.EXCLUDED

    def __init__(self, config: AgentConfig, rng: np.random.Generator) -> None:
        super().__init__(config, rng)
        self._config = config

    def choose(self, ctx: AgentContext, scene: Scene, targets: Targets, info: Info) -> str | None:
        """The action of the most reliable rule that achieves the largest wanted change."""
        return regression_action(
            ctx.learner,
            scene,
            targets,
            ctx.scales,
            percepts=ctx.controllable(),
            avoid=ctx.idle,
            depth=self._config.planner.regression_depth,
        )
