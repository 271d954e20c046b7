"""The paper's planner (§IV.C): goal regression with a greedy search over abstracted rules.

A goal scene differs from the scene now in some features: a percept to bring into view or out of
it, a blob to make bigger or smaller, to move left, right, up or down, a reading to raise or lower.
Each difference is a wanted change. An abstracted rule ``C0 → A → P_X`` (eq. 11) achieves a wanted
change when ``P_X`` is that change; it applies when ``C0`` holds now. The planner takes the wanted
changes largest first and, for each, the most reliable rule that achieves it: if it applies, its
action is the next one; if not, making its ``C0`` true becomes the wanted change (the regression),
to a bounded depth. A rule whose full condition (not only ``C0``) matches the scene is preferred:
it predicts the change in this very situation; a rule whose mean change is more than twice the one
wanted is passed over (it would overshoot, and the next step undo it). Greedy: one action is
chosen, carried out, and the plan made again.

>>> from types import SimpleNamespace as NS
>>> from sbl.percepts import Blob, Feature, Scene
>>> grow = NS(c0=NS(holds=lambda scene, tol: "Red" in scene), action="forward",
...           prediction=NS(feature=Feature("Red", "size"), op=NS(value="gt")), source=1)
>>> source = NS(successes=3, failures=0, matches=lambda scene: True, effects={})
>>> model = NS(abstracted_rules=lambda: [grow], rule=lambda i: source, tolerance=None)
>>> regression_action(model, Scene({"Red": Blob(100, 32, 20)}), [Scene({"Red": Blob(900, 32, 20)})],
...                   FeatureScales())
'forward'
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from typing import Any

from sbl.contracts import AbstractModel
from sbl.counting import success_ratio
from sbl.percepts import Blob, Scene, Sensor
from sbl.planner.distance import FeatureScales, scene_distance

__all__ = ["AbstractModel", "Want", "regression_action", "wanted_changes"]

# Prediction operators by their value names (``sbl.learner.Op``): what each says happens.
_RISES = ("gt", "ge")
_FALLS = ("lt", "le")


@dataclass(frozen=True, slots=True)
class Want:
    """A wanted change: ``percept``'s ``attr`` should go ``way``.

    ``way`` is ``up``, ``down``, ``present`` or ``absent``; ``weight`` is how much of the distance
    to the goal it accounts for, ``amount`` the change wanted in the attribute's own units.
    """

    percept: str
    attr: str
    way: str
    weight: float
    amount: float = math.inf


def wanted_changes(
    scene: Scene, goal: Scene, scales: FeatureScales, percepts: Collection[str] | None = None
) -> list[Want]:
    """The differences from ``scene`` to ``goal`` as wanted changes, largest first."""
    names = set(goal) | set(scene)
    if percepts is not None:
        names &= set(percepts)
    wants: list[Want] = []
    for name in sorted(names):
        want, have = goal.get(name), scene.get(name)
        if want is None:
            wants.append(Want(name, "exists", "absent", 0.5))
        elif have is None:
            wants.append(Want(name, "exists", "present", 1.0))
        elif isinstance(want, Blob) and isinstance(have, Blob):
            ratio = math.log((want.size + 1.0) / (have.size + 1.0)) / 2.0
            for attr, delta, amount in (
                ("size", ratio, want.size - have.size),
                ("x", (want.x - have.x) / scales.x_span, want.x - have.x),
                ("y", (want.y - have.y) / scales.y_span, want.y - have.y),
            ):
                if abs(delta) > 0.02:
                    way = "up" if delta > 0 else "down"
                    wants.append(Want(name, attr, way, abs(delta), abs(amount)))
        elif isinstance(want, Sensor) and isinstance(have, Sensor):
            delta = (want.value - have.value) / scales.value_span(name)
            if abs(delta) > 0.02:
                way = "up" if delta > 0 else "down"
                wants.append(Want(name, "value", way, abs(delta), abs(want.value - have.value)))
    wants.sort(key=lambda w: (-w.weight, w.percept, w.attr))
    return wants


def _achieves(prediction: Any, want: Want) -> bool:
    feature, op = prediction.feature, prediction.op.value
    if feature.percept != want.percept or feature.attr != want.attr:
        return False
    if want.way == "present":
        return bool(op == "present")
    if want.way == "absent":
        return bool(op == "absent")
    return op in (_RISES if want.way == "up" else _FALLS)


def _reliability(model: AbstractModel, source: int) -> float:
    rule = model.rule(source)
    return success_ratio(rule.successes, rule.failures)


def regression_action(
    model: AbstractModel,
    scene: Scene,
    goals: Sequence[Scene],
    scales: FeatureScales,
    *,
    percepts: Collection[str] | None = None,
    depth: int = 3,
    avoid: Collection[str] = (),
) -> str | None:
    """The next action towards the nearest goal scene, or ``None`` where no rule helps.

    ``avoid`` names actions not to take (the agent's: those that just changed nothing here).
    """
    if not goals:
        return None
    goal = min(goals, key=lambda g: scene_distance(scene, g, scales, percepts=percepts))
    rules = list(model.abstracted_rules())
    ranked = sorted(
        ((rule, _reliability(model, rule.source)) for rule in rules),
        key=lambda pair: (-pair[1], pair[0].source),
    )
    tolerance = model.tolerance

    def overshoots(rule: Any, want: Want) -> bool:
        # A change much bigger than the one wanted would only have to be undone next.
        stats = model.rule(rule.source).effects.get(rule.prediction.feature)
        return stats is not None and stats.n > 0 and abs(stats.mean_delta) > 2.0 * want.amount

    def solve(want: Want, left: int) -> str | None:
        achieving = [
            rule
            for rule, _ in ranked
            if _achieves(rule.prediction, want)
            and rule.action not in avoid
            and not overshoots(rule, want)
        ]
        # An abstracted rule whose full rule matches too predicts its change here and now.
        for rule in achieving:
            if model.rule(rule.source).matches(scene):
                return str(rule.action)
        for rule in achieving:
            if rule.c0.holds(scene, tolerance):
                return str(rule.action)
        for rule in achieving:
            if left > 0:  # regress: bring about the rule's C0 first
                c0 = rule.c0.feature
                way = "present" if rule.c0.op.value == "present" else "absent"
                sub = solve(Want(c0.percept, "exists", way, want.weight), left - 1)
                if sub is not None:
                    return sub
        return None

    for want in wanted_changes(scene, goal, scales, percepts):
        action = solve(want, depth)
        if action is not None:
            return action
    return None
