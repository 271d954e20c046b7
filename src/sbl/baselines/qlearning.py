"""``qlearning`` and ``qlearning-pose``: tabular Q-learning, the model-free comparison.

Both share one learner and one hyper-parameter dataclass (:class:`QLearningConfig`); each agent
has one set of values, the same in every experiment (:data:`QLEARNING`, :data:`QLEARNING_POSE`).
They differ in what they call a state:

* ``qlearning`` discretises the **same percepts SBL sees** (:class:`PerceptStates`): every blob by
  where its centre is in the image (``x_bins`` columns) and how big it is (small / large, split at
  ``size_split`` of the image area), absent blobs are simply missing from the state, and every
  scalar sensor -- the range sensor *and* any extra constant or random sensor -- into
  ``sensor_bins`` equal bins of its value range. Extra sensors are discretised too, not ignored:
  that is the honest comparison, since SBL has to cope with them without being told.
* ``qlearning-pose`` discretises the **true pose** from ``info["pose"]`` (:class:`PoseStates`):
  privileged information, so it is an upper bound for model-free learning, not a rival.

The Q-table starts at ``q_init`` and is kept across trials, so the agent learns over trials as
SBL does. The reward is the world's (1.0 on the platform) minus ``step_cost``; reaching the
platform is terminal. Actions are ε-greedy with random tie-breaking, ε going linearly from
``epsilon_start`` to ``epsilon_end`` over the agent's first ``epsilon_decay_steps`` steps.

**The values, and why.** ``benchmarks/baselines_sweep.py`` chose the learning rate, the
exploration schedule and the start of the Q-values of each agent by a small sweep (α 0.1 or 0.5;
ε 0.3 or 0.5 throughout, 0.3 → 0.05 or 1.0 → 0.1; ``q_init`` 0 or 0.5) on the training experiment
(``sbl experiment training``'s task, 30 trials) over seeds 100-104, which the report does not
use: of the values that beat the random walk on most seeds, those with the fewest actions in all.
``qlearning``: α 0.1, ε 0.5 throughout, ``q_init`` 0 (0.75× random's actions, fewer on 5 of 5
seeds; the values before the sweep, α 0.5 and ε 0.3, took 1.02× random's, fewer on 2 of 5).
``qlearning-pose``: α 0.1, ε 0.3 → 0.05 over 2,000 steps, ``q_init`` 0.5 (0.90×, 4 of 5; before,
α 0.5 and ``q_init`` 0: 0.91×, 4 of 5). Both picks held on seeds 100-109 (0.77×, 9 of 10; 0.90×,
8 of 10); on the report's seeds 0-3 the margin is smaller (0.96×, 2 of 4; 0.99×, 3 of 4).
The discount and the states were not swept: on the
pose a discount of 0.9 (0.95 on percepts) keeps the values of neighbouring cells apart where slip
and the grid blur them (from a fixed start, ``dynaq-pose``'s last 30 of 300 trials took 1.9× the
oracle's actions with 0.9, 2.5× with 0.95); blob centres fall into 5 image columns (3 left
``qlearning`` with fewer views to tell places apart). A step cost on a table that starts at 0 is
a little optimism already (every action tried looks worse than one never tried); an optimistic
start of 0.5 is more: on the pose it changed the total by 4% at most, either way, over the sweep;
on percepts it made things worse (1.02× to 1.10× random's actions), since one view stands for
many places, so an action tried in a view is not tried in the place.

**What the percept learners cannot do, and what they keep.** A view stands for many places: over
a grid of poses (every 5 cm and 15°, noise-free), two in five of the poses more than 0.5 m from the
platform show a view also seen on it, so no policy on these states can head for the platform from
everywhere (``benchmarks/baselines_soundness.py`` measures it). A nearly greedy policy on such
states is worse than a random walk: it repeats the one action it prefers in a view wherever the
view is seen, and gets stuck. Without state, a stochastic policy can do better than any
deterministic one (Singh, Jaakkola & Jordan, *Learning without state-estimation in partially
observable Markovian decision processes*, ICML 1994), so on percepts ε stays at 0.5, and a slow
learning rate keeps one lucky or unlucky step from swinging a view's preference. On the 9 trials
of the water maze ``qlearning`` is about as good as a random walk whatever its values;
``dynaq``, on the same states with its own values (``qlearning``'s before the sweep), does
better, its replays spreading the little it learns further.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Final

import numpy as np

from sbl.errors import ConfigError
from sbl.percepts import Blob, Scene, Sensor

__all__ = [
    "QLEARNING",
    "QLEARNING_POSE",
    "PerceptStates",
    "PoseStates",
    "QLearningAgent",
    "QLearningConfig",
]

State = Hashable
StateFn = Callable[[Scene, Mapping[str, Any]], State]


@dataclass(frozen=True, slots=True)
class QLearningConfig:
    """Hyper-parameters of the Q-learning baselines.

    Each agent's values: :data:`QLEARNING`, :data:`QLEARNING_POSE`.
    """

    alpha: float = 0.5
    """Learning rate of the one-step Q update."""
    gamma: float = 0.95
    """Discount factor."""
    epsilon_start: float = 0.3
    """Exploration rate at the agent's first step."""
    epsilon_end: float = 0.05
    """Exploration rate after ``epsilon_decay_steps`` steps (and from then on)."""
    epsilon_decay_steps: int = 2000
    """Steps over which ε falls linearly from ``epsilon_start`` to ``epsilon_end``."""
    step_cost: float = 0.01
    """Subtracted from the world's reward at every step (the Q-table starts at 0, so unexplored
    actions look better than explored ones: optimism that drives exploration; 0: none)."""
    q_init: float = 0.0
    """Every Q-value's start (an optimistic start above 0 makes each untried action look worth
    that much until it is tried: exploration directed at what has not been done yet)."""
    x_bins: int = 5
    """Columns of the image a blob centre is binned into."""
    size_split: float = 0.1
    """Fraction of the image area separating a small blob from a large one."""
    sensor_bins: int = 3
    """Equal-width bins of every scalar sensor's value range."""
    pose_cells: int = 10
    """``qlearning-pose``: cells per side of the arena grid (10: 0.2 m, one forward step)."""
    heading_bins: int = 12
    """``qlearning-pose``: heading sectors (12: 30° each, one per default turn)."""

    def __post_init__(self) -> None:
        if not 0.0 < self.alpha <= 1.0:
            raise ConfigError(f"alpha must be in (0, 1], got {self.alpha}")
        if not 0.0 <= self.gamma <= 1.0:
            raise ConfigError(f"gamma must be in [0, 1], got {self.gamma}")
        for name in ("epsilon_start", "epsilon_end"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ConfigError(f"{name} must be in [0, 1], got {getattr(self, name)}")
        if self.step_cost < 0.0:
            raise ConfigError(f"step_cost must be >= 0, got {self.step_cost}")
        if not -10.0 <= self.q_init <= 10.0:
            raise ConfigError(f"q_init must be in [-10, 10], got {self.q_init}")
        for name in ("epsilon_decay_steps", "x_bins", "sensor_bins", "pose_cells", "heading_bins"):
            if getattr(self, name) < 1:
                raise ConfigError(f"{name} must be >= 1, got {getattr(self, name)}")


#: ``qlearning``'s values: a slow learning rate and ε at 0.5 throughout on aliased percepts
#: (``benchmarks/baselines_sweep.py`` chose them; see the module's docstring).
QLEARNING: Final = QLearningConfig(alpha=0.1, epsilon_start=0.5, epsilon_end=0.5)
#: ``qlearning-pose``'s values: a discount of 0.9, a slow learning rate and an optimistic start
#: (``benchmarks/baselines_sweep.py`` chose them; see the module's docstring).
QLEARNING_POSE: Final = QLearningConfig(alpha=0.1, gamma=0.9, q_init=0.5)


def _bin(value: float, lo: float, hi: float, bins: int) -> int:
    if hi <= lo:
        return 0
    return min(bins - 1, max(0, int((value - lo) / (hi - lo) * bins)))


@dataclass(frozen=True, slots=True)
class PerceptStates:
    """Discretises a :class:`Scene` into a state (what ``qlearning`` sees).

    >>> states = PerceptStates(image_width=64, image_height=48, sensor_ranges={"range": (0, 1)})
    >>> states(Scene({"Red": Blob(500, 10, 20), "range": Sensor(0.9)}), {})
    (('Red', 0, 1), ('range', 2))
    """

    image_width: float
    image_height: float
    sensor_ranges: Mapping[str, tuple[float, float]]
    """Value range per sensor name; a sensor not listed is binned over ``default_sensor_range``."""
    default_sensor_range: tuple[float, float] = (0.0, 1.0)
    x_bins: int = 5
    size_split: float = 0.1
    sensor_bins: int = 3

    def __call__(self, scene: Scene, info: Mapping[str, Any]) -> State:
        """The discrete state of ``scene``."""
        area = self.image_width * self.image_height
        state: list[tuple[Any, ...]] = []
        for name, percept in scene.items():  # sorted by name: deterministic
            if isinstance(percept, Blob):
                column = _bin(percept.x, 0.0, self.image_width, self.x_bins)
                state.append((name, column, int(percept.size >= self.size_split * area)))
            elif isinstance(percept, Sensor):
                lo, hi = self.sensor_ranges.get(name, self.default_sensor_range)
                state.append((name, _bin(percept.value, lo, hi, self.sensor_bins)))
        return tuple(state)


@dataclass(frozen=True, slots=True)
class PoseStates:
    """Discretises the true pose ``info["pose"]`` (what ``qlearning-pose`` sees).

    Heading sector ``k`` holds the headings in ``[(k - shift) * sector, (k + 1 - shift) *
    sector)``. With the default ``shift`` of a quarter, every multiple of half a sector (every
    15° with 12 sectors: each start pose of the experiments) lies a quarter sector from a sector's
    edge, not on one, so a start's state does not flip with a turn's slip.

    >>> states = PoseStates(width=2.0, height=2.0, cells=4, heading_bins=4)
    >>> states(Scene(), {"pose": (0.1, 1.9, 0.0)})
    (0, 3, 0)
    >>> [PoseStates(2.0, 2.0)(Scene(), {"pose": (1, 1, math.radians(d))})[2] for d in (0, 15, 45)]
    [0, 0, 1]
    """

    width: float
    height: float
    cells: int = 10
    heading_bins: int = 12
    shift: float = 0.25

    def __call__(self, scene: Scene, info: Mapping[str, Any]) -> State:
        """The discrete state of the true pose in ``info``."""
        x, y, heading = info["pose"]
        sectors = (float(heading) % (2 * math.pi)) / (2 * math.pi) * self.heading_bins
        return (
            _bin(float(x), 0.0, self.width, self.cells),
            _bin(float(y), 0.0, self.height, self.cells),
            math.floor(sectors + self.shift) % self.heading_bins,
        )


class QLearningAgent:
    """Tabular ε-greedy Q-learning over the states of ``states``; the table outlives trials."""

    def __init__(
        self,
        action_names: Sequence[str],
        *,
        seed: int,
        states: StateFn,
        config: QLearningConfig | None = None,
        name: str = "qlearning",
    ) -> None:
        self.name = name
        self.action_names = tuple(action_names)
        self.config = config or QLearningConfig()
        self.states = states
        self.q: dict[State, np.ndarray] = {}
        self.steps = 0
        self._rng = np.random.default_rng(seed)
        self._index = {a: i for i, a in enumerate(self.action_names)}
        self._state: State | None = None

    def _row(self, state: State) -> np.ndarray:
        row = self.q.get(state)
        if row is None:
            row = self.q[state] = np.full(len(self.action_names), self.config.q_init)
        return row

    @property
    def epsilon(self) -> float:
        """The current exploration rate."""
        c = self.config
        frac = min(1.0, self.steps / c.epsilon_decay_steps)
        return c.epsilon_start + frac * (c.epsilon_end - c.epsilon_start)

    def begin_trial(self, scene: Scene, info: Mapping[str, Any], goal: Scene | None) -> None:
        """Start a trial (the goal scene is not used: the reward is the only goal signal)."""
        self._state = None

    def act(self, scene: Scene, info: Mapping[str, Any]) -> str:
        """ε-greedy on the Q-row of the current state, ties broken at random."""
        self._state = self.states(scene, info)
        row = self._row(self._state)
        if self._rng.random() < self.epsilon:
            choice = int(self._rng.integers(len(row)))
        else:
            best = np.flatnonzero(row == row.max())
            choice = int(best[self._rng.integers(len(best))])
        return self.action_names[choice]

    def observe(
        self, before: Scene, action: str, after: Scene, reward: float, info: Mapping[str, Any]
    ) -> None:
        """One-step Q update; reaching the platform (reward >= 1) is terminal."""
        state = self._state if self._state is not None else self.states(before, info)
        self.steps += 1
        self._update(state, self._index[action], reward, self._next_state(after, reward, info))
        self._state = None

    def _next_state(self, after: Scene, reward: float, info: Mapping[str, Any]) -> State | None:
        # None: the platform ended the trial, there is no next state to bootstrap from.
        return None if reward >= 1.0 else self.states(after, info)

    def _update(self, state: State, action: int, reward: float, after: State | None) -> None:
        c = self.config
        target = reward - c.step_cost
        if after is not None:
            target += c.gamma * float(self._row(after).max())
        row = self._row(state)
        row[action] += c.alpha * (target - row[action])

    def end_trial(self, reached: bool) -> None:
        """Nothing to close: the table is kept for the next trial."""
