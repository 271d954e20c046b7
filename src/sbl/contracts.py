"""The typed seams where the parts of ``sbl`` meet: the one module their contracts live in.

World -> percepts -> learner/model -> planner -> action: each arrow is one of these protocols, so a
baseline can stand where SBL stands, a replayed log where the arena stands, and a perfect model
where the learned one does. :mod:`sbl.runner`, :mod:`sbl.session` and :mod:`sbl.planner` import
their contracts from here and from nowhere else.

- :class:`TrialEnv`: the world a trial runs in (Gymnasium's ``reset``/``step`` with scenes in
  ``info``); the world owns what its visible goal looks like (``goal_scene``).
- :class:`Agent`: the decision maker that SBL and every baseline implement; an agent that learns
  rules is also a :class:`LearningAgent`, whose :class:`LearnerStats` the runner reports; one that
  looks around on a found goal is a :class:`DwellingAgent`; one that reads the world's privileged
  extras says so as a :class:`PrivilegedAgent`.
- :class:`PredictiveModel`, :class:`RuleLike`, :class:`ChangeLike`: what the planner's numeric
  prediction needs of a learned model; :class:`ScenePredictor` what its search needs;
  :class:`AbstractModel` what the paper's goal regression needs.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from typing import Any, Protocol, runtime_checkable

from sbl.percepts import Feature, Scene

__all__ = [
    "AbstractModel",
    "Agent",
    "ChangeLike",
    "DwellingAgent",
    "LearnerStats",
    "LearningAgent",
    "PredictiveModel",
    "PrivilegedAgent",
    "RuleLike",
    "ScenePredictor",
    "TrialEnv",
]


class TrialEnv(Protocol):
    """The world a trial runs in: Gymnasium's ``reset`` and ``step``.

    ``info`` of ``reset`` and ``step`` must carry ``"scene"`` (a :class:`Scene`), and the
    environment (or a wrapper of it) must have ``action_names``, the name of each action index.
    The reward is the goal signal: any reward above 0 (or ``info["on_platform"]``) means the
    robot is on the goal. Optional, as the arena's :class:`~sbl.arena.ArenaEnv` has them:
    ``info["pose"]`` ``(x, y, heading)``; a ``platform`` attribute (the current platform
    ``(x, y, radius)`` or None); ``scene_at(pose, noise=False, faults=False)``, the scene seen from
    a pose; and ``goal_scene()``, what the visible goal looks like now (the world owns
    its goal: a trial with a visible goal is shown this scene).
    """

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Start an episode; ``info["scene"]`` is the first scene."""
        ...

    def step(self, action: Any) -> tuple[Any, Any, bool, bool, dict[str, Any]]:
        """Carry out the action of index ``action``; ``info["scene"]`` is what came of it."""
        ...


@runtime_checkable
class Agent(Protocol):
    """A decision maker that SBL and every baseline implement, selectable by :attr:`name`.

    One trial is ``begin_trial``, then ``act`` / ``observe`` pairs, then ``end_trial``. ``info`` is
    the environment's info dict: privileged baselines (``qlearning-pose``, ``oracle``) may read the
    true pose from it; SBL and the model-free baselines on percepts must not. Extras the runner
    adds (the platform) reach only a :class:`PrivilegedAgent` that asks for them.
    """

    name: str

    def begin_trial(self, scene: Scene, info: Mapping[str, Any], goal: Scene | None) -> None:
        """Start a trial in ``scene``; ``goal`` is the visible goal scene, or None for hidden."""

    def act(self, scene: Scene, info: Mapping[str, Any]) -> str:
        """Choose the next action's name in ``scene``."""
        ...

    def observe(
        self, before: Scene, action: str, after: Scene, reward: float, info: Mapping[str, Any]
    ) -> None:
        """Learn from one transition; ``reward`` is 1.0 where the hidden-goal signal is on."""

    def end_trial(self, reached: bool) -> None:
        """Close the trial; ``reached`` says whether the goal was reached."""


class LearnerStats(Protocol):
    """The learner statistics a run reports after every step (:class:`sbl.learner.Learner`)."""

    @property
    def rules(self) -> Sequence[Any]:
        """The active rules."""
        ...

    @property
    def rejected_count(self) -> int:
        """Rules forgotten so far."""
        ...

    @property
    def surprise_count(self) -> int:
        """Surprises so far."""
        ...


@runtime_checkable
class LearningAgent(Agent, Protocol):
    """An agent that learns rules (SBL): the runner reports its learner's statistics."""

    @property
    def learner(self) -> LearnerStats:
        """The agent's learner."""
        ...


@runtime_checkable
class DwellingAgent(Agent, Protocol):
    """An agent that looks around on a found hidden goal before the trial ends (SBL).

    After the goal signal of a hidden-goal trial, the runner asks it for up to ``dwell`` more
    actions (:func:`sbl.runner.run_trial`) while the environment lets the episode go on; each is
    observed as usual. Agents without ``dwell`` end their trial at the signal. On a shown
    (visible) goal the runner dwells only for an agent whose ``dwells_on_shown_goal`` is true.
    """

    def dwell(self, scene: Scene, info: Mapping[str, Any]) -> str:
        """The next action's name while staying on the goal."""
        ...


@runtime_checkable
class PrivilegedAgent(Agent, Protocol):
    """An agent that reads what the world knows and a robot cannot (the oracle's platform).

    ``privileged_info`` names the extras it wants in ``info``: ``"platform"``, the platform centre
    ``(x, y)`` or None. Only such agents get them; SBL and the baselines on percepts do not.
    """

    privileged_info: frozenset[str]


class ChangeLike(Protocol):
    """The running statistics one rule keeps about one feature (``sbl.learner.ChangeStats``)."""

    @property
    def n(self) -> int:
        """Times the rule held and the feature was seen before and after."""
        ...

    @property
    def mean_delta(self) -> float:
        """Mean before→after change."""
        ...

    @property
    def mean_after(self) -> float:
        """Mean value after."""
        ...

    def expected_delta(self, before: float) -> float:
        """The change expected from the value ``before``."""
        ...


class RuleLike(Protocol):
    """What prediction needs of a learned rule."""

    @property
    def successes(self) -> int:
        """Times the rule's prediction came true."""
        ...

    @property
    def failures(self) -> int:
        """Times it did not."""
        ...

    @property
    def effects(self) -> Mapping[Feature, ChangeLike]:
        """The statistics of each feature the rule's predictions name."""
        ...


class PredictiveModel(Protocol):
    """A learned model that can say which of its rules apply to a scene and action."""

    def matching(self, scene: Scene, action: str) -> Sequence[RuleLike]:
        """The rules for ``action`` whose conditions hold in ``scene``."""
        ...


class ScenePredictor(Protocol):
    """Anything that predicts the next scene and how likely each percept is to be in it."""

    def predict_with_presence(
        self, scene: Scene, action: str
    ) -> tuple[Scene, dict[str, float]] | None:
        """The expected scene after ``action`` and each percept's presence, or None (no idea)."""
        ...


class AbstractModel(Protocol):
    """What goal regression needs of a learned model (:class:`sbl.learner.Learner` has it)."""

    def abstracted_rules(self) -> Sequence[Any]:
        """The abstracted rules ``C0 → A → P_X`` (eq. 11)."""
        ...

    def rule(self, rule_id: int) -> Any:
        """The rule of id ``rule_id``."""
        ...

    @property
    def tolerance(self) -> Any:
        """The comparison tolerance the model's conditions use."""
        ...
