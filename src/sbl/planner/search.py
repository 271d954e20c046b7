"""Greedy best-first search over predicted scenes for the actions that bring a goal scene closest.

The paper plans by goal regression with greedy search (:mod:`sbl.planner.regression`). A
one-step greedy choice gets stuck in local minima of the scene distance even with a perfect
model, and so does a shallow lookahead when the goal view is behind the robot. So the search
here is greedy best-first over the scenes the learned rules predict: the frontier is ordered by
distance to the goal plus a cost per action, scenes that look the same (on a coarse grid) are
expanded once, and the budget is a number of expansions, not a depth. Ties are broken by
insertion order, never hash order. How far from the shortest path it takes the robot, with the
learned model or a perfect one, is measured by ``benchmarks/agent_quality.py`` (``--model
perfect`` plugs in the true next scene).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Collection, Mapping, Sequence
from dataclasses import dataclass

from sbl.contracts import PredictiveModel, ScenePredictor
from sbl.errors import ConfigError
from sbl.percepts import Blob, Scene
from sbl.planner.compiled import CompiledModel
from sbl.planner.distance import FeatureScales, scene_distance

__all__ = ["Plan", "PlannerConfig", "goal_distance", "plan"]


MAX_EXPANSIONS = 100_000
"""Most predicted scenes one plan may expand (a plan then takes seconds, not hours)."""

MAX_PLAN_DEPTH = 100
"""Longest plan the search may consider."""


@dataclass(frozen=True, slots=True)
class PlannerConfig:
    """Parameters of the best-first planner.

    Attributes:
        expansions: How many predicted scenes the search may expand per plan.
        max_depth: The longest plan considered.
        step_cost: Distance charged per action, so that shorter plans win.
        min_gain: How much closer (in distance units) a plan must bring the goal to be worth
            following; below it the planner reports that the model offers nothing relevant.
        grid_size: Size bin (pixels) of the grid on which predicted scenes count as the same.
        grid_position: Position bin (pixels) of that grid.
        grid_value: Scalar-sensor bin of that grid.
        gain_counts_steps: Whether a plan must end closer to the goal than standing still by
            ``min_gain`` plus ``step_cost`` an action (True), or by ``min_gain`` alone (False).
    """

    expansions: int = 150
    max_depth: int = 12
    step_cost: float = 0.1
    min_gain: float = 0.02
    grid_size: float = 40.0
    grid_position: float = 3.0
    grid_value: float = 0.05
    gain_counts_steps: bool = False

    def __post_init__(self) -> None:
        for name, most in (
            ("expansions", MAX_EXPANSIONS),
            ("max_depth", MAX_PLAN_DEPTH),
        ):
            value = getattr(self, name)
            if not (isinstance(value, int) and not isinstance(value, bool) and 1 <= value <= most):
                raise ConfigError(
                    f"planner config {name}: expected an integer from 1 to {most:,}, got {value!r}"
                )
        for name in (
            "step_cost",
            "min_gain",
            "grid_size",
            "grid_position",
            "grid_value",
        ):
            value = getattr(self, name)
            low_ok = value >= 0 if name in ("step_cost", "min_gain") else value > 0
            if (
                isinstance(value, bool)
                or not isinstance(value, int | float)
                or not (low_ok and value < math.inf)
            ):
                raise ConfigError(
                    f"planner config {name}: expected a finite number "
                    f"{'>= 0' if name in ('step_cost', 'min_gain') else '> 0'}, got {value!r}"
                )
        if not isinstance(self.gain_counts_steps, bool):
            raise ConfigError(
                f"planner config gain_counts_steps: expected true or false, "
                f"got {self.gain_counts_steps!r}"
            )


@dataclass(frozen=True, slots=True)
class Plan:
    """A sequence of actions, the scenes the model expects after each, and the end distance."""

    actions: tuple[str, ...]
    predicted: tuple[Scene, ...]
    distance: float


def goal_distance(
    scene: Scene,
    goals: Sequence[Scene],
    scales: FeatureScales,
    percepts: Collection[str] | None = None,
    presence: Mapping[str, float] | None = None,
) -> float:
    """The distance from ``scene`` to the nearest of ``goals``."""
    return min(
        scene_distance(scene, goal, scales, percepts=percepts, presence=presence) for goal in goals
    )


# A search node: (priority, order, scene, actions so far, scenes so far, distance).
_Node = tuple[float, int, Scene, tuple[str, ...], tuple[Scene, ...], float]


def _grid_key(scene: Scene, config: PlannerConfig) -> tuple[tuple[str, int, int, int], ...]:
    cells = []
    for name, percept in scene.items():
        if isinstance(percept, Blob):
            cells.append(
                (
                    name,
                    round(percept.size / config.grid_size),
                    round(percept.x / config.grid_position),
                    round(percept.y / config.grid_position),
                )
            )
        else:
            cells.append((name, round(percept.value / config.grid_value), 0, 0))
    return tuple(cells)


def plan(
    model: PredictiveModel,
    scene: Scene,
    goals: Sequence[Scene],
    actions: Sequence[str],
    scales: FeatureScales,
    config: PlannerConfig = PlannerConfig(),
    *,
    percepts: Collection[str] | None = None,
    predictor: ScenePredictor | None = None,
) -> Plan | None:
    """The best plan towards the nearest goal scene, or ``None`` if no plan improves on standing.

    Returns:
        The path to the predicted scene with the lowest distance plus ``step_cost`` per action
        among those the search expanded; ``None`` when the learned rules predict nothing for any
        action or no path gains ``min_gain``.
    """
    if not goals or not actions:
        return None
    start = goal_distance(scene, goals, scales, percepts)
    compiled = predictor if predictor is not None else CompiledModel(model)
    frontier: list[_Node] = [(start, 0, scene, (), (), start)]
    seen = {_grid_key(scene, config)}
    best: Plan | None = None
    # A plan must end closer to the goal than standing still (by min_gain, plus step_cost an
    # action if gain_counts_steps); among those, the step cost ranks.
    worth = start - config.min_gain
    best_priority = worth if config.gain_counts_steps else float("inf")
    order = 0
    for _ in range(config.expansions):
        if not frontier:
            break
        _, _, state, done, scenes, _ = heapq.heappop(frontier)
        if len(done) >= config.max_depth:
            continue
        for action in actions:
            predicted = compiled.predict_with_presence(state, action)
            if predicted is None:
                continue
            nxt, presence = predicted
            key = _grid_key(nxt, config)
            if key in seen:
                continue
            seen.add(key)
            order += 1
            distance = goal_distance(nxt, goals, scales, percepts, presence)
            path, path_scenes = (*done, action), (*scenes, nxt)
            priority = distance + config.step_cost * len(path)
            heapq.heappush(frontier, (priority, order, nxt, path, path_scenes, distance))
            if distance < worth and priority < best_priority:
                best_priority = priority
                best = Plan(path, path_scenes, distance)
    return best
