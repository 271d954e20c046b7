"""``dynaq`` and ``dynaq-pose``: Dyna-Q, the model-based peer of tabular Q-learning.

Dyna-Q (Sutton & Barto, *Reinforcement Learning: An Introduction*, 2nd ed., §8.2, "Tabular
Dyna-Q") is the Q-learning of :mod:`sbl.baselines.qlearning` plus a learned model of the world.
At every real step it

1. updates ``Q(s, a)`` from the transition it just made, exactly as Q-learning does;
2. records the transition in a **deterministic model**: ``(s, a) -> (reward, s')``, the last
   outcome seen (``s'`` is None where the platform ended the trial);
3. replays ``planning_steps`` transitions drawn uniformly from the model, each a one-step Q update
   as if it had just happened.

Planning is what spreads the platform's reward back along every path the agent has walked, one
replay at a time, without walking them again: it is the model-based learner SBL should be measured
against, on the same states as the model-free one. ``dynaq`` uses the same percept discretisation
as ``qlearning`` (what SBL sees, :class:`~sbl.baselines.qlearning.PerceptStates`); ``dynaq-pose``
the true pose (:class:`~sbl.baselines.qlearning.PoseStates`, privileged).

The world is not deterministic (moves slip) and, on percepts, not Markov (one state stands for many
places), so the last-outcome model is sometimes wrong; it is the textbook algorithm all the same,
and the real updates correct what the replays get wrong.

Hyper-parameters: :class:`DynaQConfig` (Q-learning's, plus ``planning_steps``); each agent has one
set of values, the same in every experiment (:data:`DYNAQ`, :data:`DYNAQ_POSE`). They are the
values Q-learning had before ``benchmarks/baselines_sweep.py`` tuned it (α 0.5, ε 0.3 on
percepts and 0.3 → 0.05 on the pose, Q-values from 0), with two choices of Dyna-Q's own: 10
replays a step (more, and the last-outcome model's mistakes outweigh the real steps) and, on the
pose, a learning rate of 0.2, which averages the outcomes that slip makes differ; both were chosen
on ``benchmarks/baselines_soundness.py``'s fixed start and platform, which prints the figures.

On percepts the last-outcome model is misled: the platform's views are also seen elsewhere, so
the model says the platform is a few steps from almost everywhere and the replays raise every
state's value towards the same level. ``dynaq`` learns a small fixed task erratically for it
(some seeds unlearn what they had), though on the water maze it does better than ``random``.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from sbl.baselines.qlearning import QLearningAgent, QLearningConfig, State, StateFn
from sbl.errors import ConfigError
from sbl.percepts import Scene

__all__ = ["DYNAQ", "DYNAQ_POSE", "DynaQAgent", "DynaQConfig"]


@dataclass(frozen=True, slots=True)
class DynaQConfig(QLearningConfig):
    """Hyper-parameters of both Dyna-Q baselines: Q-learning's, and the planning budget."""

    planning_steps: int = 10
    """Model transitions replayed (one Q update each) after every real step (Sutton & Barto's
    ``n``; 0 is plain Q-learning)."""

    def __post_init__(self) -> None:
        QLearningConfig.__post_init__(self)
        if self.planning_steps < 0:
            raise ConfigError(f"planning_steps must be >= 0, got {self.planning_steps}")


#: ``dynaq``'s values: as ``qlearning``'s, ε staying at 0.3 on percepts.
DYNAQ: Final = DynaQConfig(epsilon_end=0.3)
#: ``dynaq-pose``'s values: as ``qlearning-pose``'s, and a learning rate of 0.2.
DYNAQ_POSE: Final = DynaQConfig(alpha=0.2, gamma=0.9)


class DynaQAgent(QLearningAgent):
    """Tabular Dyna-Q over the states of ``states``; Q-table and model outlive trials.

    >>> from sbl.baselines.qlearning import PoseStates
    >>> agent = DynaQAgent(["forward", "left"], seed=0, states=PoseStates(1.0, 1.0, cells=2))
    >>> agent.observe(Scene(), "forward", Scene(), 1.0, {"pose": (0.2, 0.2, 0.0)})
    >>> len(agent.model)
    1
    """

    def __init__(
        self,
        action_names: Sequence[str],
        *,
        seed: int,
        states: StateFn,
        config: DynaQConfig | None = None,
        name: str = "dynaq",
    ) -> None:
        self.config: DynaQConfig
        super().__init__(
            action_names, seed=seed, states=states, config=config or DynaQConfig(), name=name
        )
        #: ``(state, action index) -> (reward, next state or None when terminal)``
        self.model: dict[tuple[State, int], tuple[float, State | None]] = {}
        self._keys: list[tuple[State, int]] = []  # the model's keys in the order first seen
        # Planning draws from a stream of its own, so replays never shift the action choices'.
        self._plan_rng = np.random.default_rng([seed, 1])

    def observe(
        self, before: Scene, action: str, after: Scene, reward: float, info: Mapping[str, Any]
    ) -> None:
        """Q-learning's update, then the model's, then ``planning_steps`` replays."""
        state = self._state if self._state is not None else self.states(before, info)
        key = (state, self._index[action])
        outcome = (reward, self._next_state(after, reward, info))
        self.steps += 1
        self._update(*key, *outcome)
        self._state = None
        if key not in self.model:
            self._keys.append(key)
        self.model[key] = outcome
        self._plan()

    def _plan(self) -> None:
        n = self.config.planning_steps
        if n == 0 or not self._keys:
            return
        for i in self._plan_rng.integers(len(self._keys), size=n):
            key = self._keys[int(i)]
            reward, after = self.model[key]
            self._update(key[0], key[1], reward, after)
