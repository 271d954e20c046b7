"""``qlearning`` and ``qlearning-pose``: tabular Q-learning, the model-free comparison.

Both share one learner and one set of hyper-parameters (:class:`QLearningConfig`, the same in every
experiment); they differ only in what they call a state:

* ``qlearning`` discretises the **same percepts SBL sees** (:class:`PerceptStates`): every blob by
  where its centre is in the image (``x_bins`` columns) and how big it is (small / large, split at
  ``size_split`` of the image area), absent blobs are simply missing from the state, and every
  scalar sensor -- the range sensor *and* any extra constant or random sensor -- into
  ``sensor_bins`` equal bins of its value range. Extra sensors are discretised too, not ignored:
  that is the honest comparison, since SBL has to cope with them without being told.
* ``qlearning-pose`` discretises the **true pose** from ``info["pose"]`` (:class:`PoseStates`):
  privileged information, so it is an upper bound for model-free learning, not a rival.

The Q-table is kept across trials, so the agent learns over trials as SBL does. The reward is the
world's (1.0 on the platform) minus a small step cost; reaching the platform is terminal. Actions
are ε-greedy with random tie-breaking, ε decaying linearly over the agent's lifetime steps.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Hashable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from sbl.errors import ConfigError
from sbl.percepts import Blob, Scene, Sensor

__all__ = ["PerceptStates", "PoseStates", "QLearningAgent", "QLearningConfig"]

State = Hashable
StateFn = Callable[[Scene, Mapping[str, Any]], State]


@dataclass(frozen=True, slots=True)
class QLearningConfig:
    """Hyper-parameters of both Q-learning baselines (one set for every experiment)."""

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
    actions look better than explored ones: optimism that drives exploration)."""
    x_bins: int = 3
    """Columns of the image a blob centre is binned into (3: left / centre / right)."""
    size_split: float = 0.1
    """Fraction of the image area separating a small blob from a large one."""
    sensor_bins: int = 3
    """Equal-width bins of every scalar sensor's value range."""
    pose_cells: int = 8
    """``qlearning-pose``: cells per side of the arena grid."""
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
        for name in ("epsilon_decay_steps", "x_bins", "sensor_bins", "pose_cells", "heading_bins"):
            if getattr(self, name) < 1:
                raise ConfigError(f"{name} must be >= 1, got {getattr(self, name)}")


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
    x_bins: int = 3
    size_split: float = 0.1
    sensor_bins: int = 3

    def __call__(self, scene: Scene, info: Mapping[str, Any]) -> State:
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

    >>> states = PoseStates(width=2.0, height=2.0, cells=4, heading_bins=4)
    >>> states(Scene(), {"pose": (0.1, 1.9, 0.0)})
    (0, 3, 0)
    """

    width: float
    height: float
    cells: int = 8
    heading_bins: int = 12

    def __call__(self, scene: Scene, info: Mapping[str, Any]) -> State:
        x, y, heading = info["pose"]
        sector = 2 * math.pi / self.heading_bins
        h = round((float(heading) % (2 * math.pi)) / sector) % self.heading_bins
        return (
            _bin(float(x), 0.0, self.width, self.cells),
            _bin(float(y), 0.0, self.height, self.cells),
            h,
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
            row = self.q[state] = np.zeros(len(self.action_names))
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
        c = self.config
        self.steps += 1
        target = reward - c.step_cost
        if reward < 1.0:
            target += c.gamma * float(self._row(self.states(after, info)).max())
        row = self._row(state)
        a = self._index[action]
        row[a] += c.alpha * (target - row[a])
        self._state = None

    def end_trial(self, reached: bool) -> None:
        """Nothing to close: the table is kept for the next trial."""
