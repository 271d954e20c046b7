"""How far a scene is from a goal scene, in units the robot learned from its own sensors."""

from __future__ import annotations

import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass, field
from typing import TypeGuard

from sbl.errors import ModelError
from sbl.percepts import Blob, Scene, Sensor

__all__ = ["FeatureScales", "scene_distance"]


@dataclass
class FeatureScales:
    """Running spans of what the robot has seen, so distances need no prior knowledge of sensors.

    ``x_span`` and ``y_span`` approach the image size, ``value_span`` the range of each scalar
    sensor. Until something is observed they default to 1, which weights nothing unfairly.
    """

    x_span: float = 1.0
    y_span: float = 1.0
    value_lo: dict[str, float] = field(default_factory=dict)
    value_hi: dict[str, float] = field(default_factory=dict)

    def observe(self, scene: Scene) -> None:
        """Widen the spans to cover ``scene``."""
        for name, percept in scene.items():
            if isinstance(percept, Blob):
                self.x_span = max(self.x_span, percept.x)
                self.y_span = max(self.y_span, percept.y)
            else:
                self.value_lo[name] = min(self.value_lo.get(name, percept.value), percept.value)
                self.value_hi[name] = max(self.value_hi.get(name, percept.value), percept.value)

    def value_span(self, name: str) -> float:
        """The range seen of scalar ``name`` (1.0 until it has one)."""
        span = self.value_hi.get(name, 1.0) - self.value_lo.get(name, 0.0)
        return span if span > 1e-9 else 1.0

    def to_json(self) -> dict[str, object]:
        """The scales as JSON (inside an agent state)."""
        return {
            "x_span": self.x_span,
            "y_span": self.y_span,
            "value_lo": dict(sorted(self.value_lo.items())),
            "value_hi": dict(sorted(self.value_hi.items())),
        }

    @classmethod
    def from_json(cls, raw: object) -> FeatureScales:
        """Rebuild scales saved with :meth:`to_json`.

        Raises:
            ModelError: a field is missing, or a span or range is not a finite number.
        """
        if not isinstance(raw, dict):
            raise ModelError(f"scales: expected an object, got {type(raw).__name__}")
        lo, hi = raw.get("value_lo"), raw.get("value_hi")
        x_span, y_span = raw.get("x_span"), raw.get("y_span")
        if not (_finite(x_span) and _finite(y_span) and x_span > 0 and y_span > 0):
            raise ModelError("scales: x_span and y_span must be finite numbers > 0")
        for name, values in (("value_lo", lo), ("value_hi", hi)):
            if not isinstance(values, dict) or not all(
                isinstance(k, str) and _finite(v) for k, v in values.items()
            ):
                raise ModelError(f"scales: {name} must map sensor names to finite numbers")
        assert isinstance(lo, dict) and isinstance(hi, dict)
        return cls(float(x_span), float(y_span), dict(lo), dict(hi))


def _finite(value: object) -> TypeGuard[int | float]:
    return isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value)


MISSING_PENALTY = 1.0
EXTRA_PENALTY = 0.5


def scene_distance(
    scene: Scene,
    goal: Scene,
    scales: FeatureScales,
    *,
    percepts: Collection[str] | None = None,
    presence: Mapping[str, float] | None = None,
    cap: float | None = 1.0,
) -> float:
    """A sum over percepts of how unlike the goal each one is, each term in [0, ``cap``].

    A percept of the goal that is not seen costs 1, a seen one the goal lacks 0.5; a blob seen in
    both costs its normalised offset in x and y and the log ratio of its sizes; a scalar its
    normalised difference. Only ``percepts`` count, where given (the ones the model can change).
    ``presence`` gives, for percepts a prediction was unsure of, the chance that they are there.
    With ``cap`` None a blob's or a scalar's term is not capped (a slope far from the goal).
    """
    names = set(goal) | set(scene)
    if percepts is not None:
        names &= set(percepts)
    total = 0.0
    for name in sorted(names):
        want, have = goal.get(name), scene.get(name)
        if want is None:
            total += EXTRA_PENALTY
        elif have is None:
            # A wanted percept that may come into view costs less the likelier it is to.
            chance = presence.get(name, 0.0) if presence is not None else 0.0
            total += MISSING_PENALTY * (1.0 - 0.5 * chance)
        elif isinstance(want, Blob) and isinstance(have, Blob):
            dx = abs(have.x - want.x) / scales.x_span
            dy = abs(have.y - want.y) / scales.y_span
            ds = abs(math.log((have.size + 1.0) / (want.size + 1.0))) / 2.0
            term = dx + dy + ds
            total += term if cap is None else min(cap, term)
        elif isinstance(want, Sensor) and isinstance(have, Sensor):
            term = abs(have.value - want.value) / scales.value_span(name)
            total += term if cap is None else min(cap, term)
        else:
            total += MISSING_PENALTY
    return total
