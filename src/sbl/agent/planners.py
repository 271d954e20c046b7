"""The planners the agent can use, by name: best-first search and the paper's goal regression.

Both are thin parts over :mod:`sbl.planner`, which knows nothing of the agent: ``search`` keeps
a plan of a few actions and follows it while what comes is what the plan expected; ``regression``
chooses one action at a time (§IV.C).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sbl.agent.parts import AgentContext, Info, Planner, Targets
from sbl.agent.settings import check_fields, choice_field, count_field, distance_field
from sbl.agent.state_io import Action
from sbl.contracts import ScenePredictor
from sbl.percepts import Scene
from sbl.planner import PlannerConfig, goal_distance, plan
from sbl.planner.outcomes import OutcomeModel
from sbl.planner.regression import regression_action

__all__ = ["RegressionPlanner", "RegressionSettings", "SearchPlanner", "SearchSettings"]


@dataclass(frozen=True, slots=True)
class SearchSettings(PlannerConfig):
    """The ``search`` planner's settings: the search's, and how its plans are followed.

    The search's are those of :class:`sbl.planner.PlannerConfig`.

    Attributes:
        commit_steps: How many actions of a plan are taken before planning again from what is
            then seen; the rest of a plan is a prediction that slip and model errors spoil.
        replan_distance: How far (scene distance) what came may be from what the plan expected
            before the rest of the plan is dropped and a new one made.
        predictor: What predicts the scenes searched: ``compiled`` (each rule's running means
            where it held, :class:`sbl.planner.compiled.CompiledModel`) or ``outcomes`` (every
            matching rule's recorded outcomes, :class:`sbl.planner.outcomes.OutcomeModel`).
    """

    commit_steps: int = count_field(12, 1)
    replan_distance: float = distance_field(0.6)
    predictor: str = choice_field("compiled", "outcomes")

    def __post_init__(self) -> None:
        PlannerConfig.__post_init__(self)
        check_fields(self, "planner.search")


@dataclass(frozen=True, slots=True)
class RegressionSettings:
    """The ``regression`` planner's settings.

    Attributes:
        depth: How many times the regression planner may regress a wanted change.
    """

    depth: int = count_field(3, 0)

    def __post_init__(self) -> None:
        check_fields(self, "planner.regression")


@dataclass(init=False, repr=False, eq=False)
class _SearchState:
    _plan: list[tuple[Action, Scene]] = field(default_factory=list)
    """The plan left: actions and the scenes they are expected to bring."""


class SearchPlanner(_SearchState, Planner):
    """Best-first search over the scenes the model predicts (:func:`sbl.planner.plan`).

    The first ``commit_steps`` actions of a plan are followed, the plan dropped when what came
    is further than ``replan_distance`` from what it expected.
    """

    Settings = SearchSettings

    def __init__(self, settings: SearchSettings, rng: np.random.Generator) -> None:
        super().__init__(settings, rng)
        self._settings = settings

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
                self._settings,
                percepts=ctx.controllable(),
                predictor=self._predictor(ctx, info),
            )
            if found is None:
                return None
            steps = list(zip(found.actions, found.predicted, strict=True))
            self._plan = steps[: self._settings.commit_steps]
        return self._plan[0][0]

    def _predictor(self, ctx: AgentContext, info: Info) -> ScenePredictor | None:
        # A benchmark's predictor first; else the one of the settings (None: the compiled model).
        plugged = ctx.predictor(info)
        if plugged is None and self._settings.predictor == "outcomes":
            return OutcomeModel(ctx.learner)
        return plugged

    def observe(self, context: AgentContext, action: str, after: Scene) -> None:
        """Keep the rest of the plan while what came is what it expected."""
        if not self._plan or self._plan[0][0] != action:
            self._plan = []
            return
        _, expected = self._plan.pop(0)
        # A surprise revises the model, but the plan stands while what came is what the plan
        # expected: replanning on every surprise replanned on most steps, at great cost.
        off_course = goal_distance(after, [expected], context.scales, context.controllable())
        if off_course > self._settings.replan_distance:
            self._plan = []

    def drop(self) -> None:
        """Forget the plan."""
        self._plan = []


class RegressionPlanner(Planner):
    """The paper's goal regression over abstracted rules (:func:`~sbl.planner.regression`).

    Greedy and without a plan: one action is chosen at a time, to ``regression_depth``.
    """

    Settings = RegressionSettings

    def __init__(self, settings: RegressionSettings, rng: np.random.Generator) -> None:
        super().__init__(settings, rng)
        self._settings = settings

    def choose(self, ctx: AgentContext, scene: Scene, targets: Targets, info: Info) -> str | None:
        """The action of the most reliable rule that achieves the largest wanted change."""
        return regression_action(
            ctx.learner,
            scene,
            targets,
            ctx.scales,
            percepts=ctx.controllable(),
            avoid=ctx.idle,
            depth=self._settings.depth,
        )
