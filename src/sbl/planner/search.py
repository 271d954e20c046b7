"""Look ahead over predicted scenes for the action sequence that brings a goal scene closest.

The paper plans by goal regression with greedy search over abstracted rules. A one-step greedy
choice gets stuck in local minima of the scene distance even with a perfect model (SPEC §13: 7.3×
the oracle's actions); a shallow beam search over the scenes the learned rules predict fixes most
of it (depth 3: 2.7×). So the search here is greedy best-first with a bounded beam and depth, over
the learned rules' numeric predictions, and ties are broken by action order, never hash order.
"""

from __future__ import annotations

from collections.abc import Collection, Sequence
from dataclasses import dataclass

from sbl.percepts import Scene
from sbl.planner.distance import FeatureScales, scene_distance
from sbl.planner.prediction import PredictiveModel, predict_scene

__all__ = ["Plan", "PlannerConfig", "goal_distance", "plan"]


@dataclass(frozen=True, slots=True)
class PlannerConfig:
    """Parameters of the lookahead planner.

    Attributes:
        depth: How many actions ahead the search looks.
        beam: How many predicted scenes are kept at each depth.
        step_cost: Distance charged per action, so that shorter plans win ties.
        min_gain: How much closer (in distance units) a plan must bring the goal to be worth
            following; below it the planner reports that the model offers nothing relevant.
    """

    depth: int = 3
    beam: int = 8
    step_cost: float = 0.02
    min_gain: float = 0.05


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
) -> float:
    """The distance from ``scene`` to the nearest of ``goals``."""
    return min(scene_distance(scene, goal, scales, percepts=percepts) for goal in goals)


def plan(
    model: PredictiveModel,
    scene: Scene,
    goals: Sequence[Scene],
    actions: Sequence[str],
    scales: FeatureScales,
    config: PlannerConfig = PlannerConfig(),
    *,
    percepts: Collection[str] | None = None,
) -> Plan | None:
    """The best plan towards the nearest goal scene, or ``None`` if no plan improves on standing.

    Returns:
        The action sequence whose predicted scenes come closest to a goal (charging
        ``step_cost`` per action), cut at its closest point; ``None`` when the learned rules
        predict nothing for any action or no sequence gains ``min_gain``.
    """
    if not goals or not actions:
        return None
    start = goal_distance(scene, goals, scales, percepts)
    memo: dict[tuple[Scene, str], Scene | None] = {}

    def predicted(state: Scene, action: str) -> Scene | None:
        key = (state, action)
        if key not in memo:
            memo[key] = predict_scene(model, state, action)
        return memo[key]

    # A frontier node: (score, order, scene, actions so far, scenes so far).
    frontier: list[tuple[float, int, Scene, tuple[str, ...], tuple[Scene, ...]]] = [
        (start, 0, scene, (), ())
    ]
    best: Plan | None = None
    best_score = start - config.min_gain
    order = 0
    for depth in range(1, config.depth + 1):
        children: list[tuple[float, int, Scene, tuple[str, ...], tuple[Scene, ...]]] = []
        for _, _, state, done, seen in frontier:
            for action in actions:
                nxt = predicted(state, action)
                if nxt is None:
                    continue
                order += 1
                distance = goal_distance(nxt, goals, scales, percepts)
                score = distance + config.step_cost * depth
                path, scenes = (*done, action), (*seen, nxt)
                children.append((score, order, nxt, path, scenes))
                if score < best_score:
                    best_score = score
                    best = Plan(path, scenes, distance)
        children.sort(key=lambda node: (node[0], node[1]))
        frontier = children[: config.beam]
        if not frontier:
            break
    return best
