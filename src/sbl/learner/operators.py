"""The comparison operators the robot is given at the outset, and the noise dead-band.

There is no order among the operators (§III). The same seven operators serve both uses:

* in a **condition**, on one scene: ``%`` present, ``~`` absent, and on a value ``↓ v`` (<),
  ``↓= v`` (≤), ``= v`` (equal within the dead-band), ``↑= v`` (≥), ``↑ v`` (>);
* in a **prediction**, from the scene before an action to the scene after it: ``%`` present after,
  ``~`` absent after, and on a value ``↓`` decreased, ``↓=`` did not increase, ``=`` unchanged,
  ``↑=`` did not decrease, ``↑`` increased — a change counting only beyond the dead-band.

On a location attribute the symbol carries the axis (``x↑``, ``y↓``); the range reading's difference
is the value operators on ``range.value``.

>>> band = DeadBand(abs_tol=1.0, rel_tol=0.1)
>>> band.width(50.0), changed(band, 50.0, 54.0), changed(band, 50.0, 56.0)
(5.0, False, True)
>>> symbol(Op.LT, "y"), symbol(Op.LT, "y", ascii=True), symbol(Op.GE, "size")
('y↓', 'y-', '↑=')
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import Enum
from typing import Final

from sbl.errors import ModelError
from sbl.percepts import Attribute

__all__ = [
    "DeadBand",
    "Op",
    "Tolerance",
    "changed",
    "compare_change",
    "compare_value",
    "direction",
    "symbol",
]


class Op(Enum):
    """A comparison operator; its value is the stable name used in saved models."""

    PRESENT = "present"
    ABSENT = "absent"
    LT = "lt"
    LE = "le"
    EQ = "eq"
    GE = "ge"
    GT = "gt"


EXISTENCE_OPS: Final = frozenset({Op.PRESENT, Op.ABSENT})
VALUE_OPS: Final = frozenset({Op.LT, Op.LE, Op.EQ, Op.GE, Op.GT})

_PAPER: Final[dict[Op, str]] = {
    Op.PRESENT: "%",
    Op.ABSENT: "~",
    Op.LT: "↓",
    Op.LE: "↓=",
    Op.EQ: "=",
    Op.GE: "↑=",
    Op.GT: "↑",
}
# ASCII: sizes and values read "down"/"up"; locations read "x-"/"x+" (the axis keeps it short).
_ASCII: Final[dict[Op, str]] = {
    Op.PRESENT: "%",
    Op.ABSENT: "~",
    Op.LT: "down",
    Op.LE: "down=",
    Op.EQ: "=",
    Op.GE: "up=",
    Op.GT: "up",
}
_ASCII_LOCATION: Final[dict[Op, str]] = {
    Op.LT: "-",
    Op.LE: "-=",
    Op.EQ: "=",
    Op.GE: "+=",
    Op.GT: "+",
}


def symbol(op: Op, attr: Attribute, *, ascii: bool = False) -> str:
    """The printed operator for ``attr``: the paper's symbol, or its ASCII fallback."""
    if attr in ("x", "y") and op in VALUE_OPS:
        return attr + (_ASCII_LOCATION[op] if ascii else _PAPER[op])
    return (_ASCII if ascii else _PAPER)[op]


@dataclass(frozen=True, slots=True)
class DeadBand:
    """What counts as a change under noise: more than ``max(abs_tol, rel_tol * |reference|)``."""

    abs_tol: float
    rel_tol: float

    def width(self, reference: float) -> float:
        """The half-width of the band around ``reference``."""
        return max(self.abs_tol, self.rel_tol * abs(reference))


@dataclass(frozen=True, slots=True)
class Tolerance:
    """One dead-band per attribute kind: sizes, locations (x and y), scalar sensor values."""

    size: DeadBand
    location: DeadBand
    value: DeadBand

    def band(self, attr: Attribute) -> DeadBand:
        """The dead-band that applies to ``attr``."""
        if attr == "size":
            return self.size
        if attr in ("x", "y"):
            return self.location
        return self.value


def changed(band: DeadBand, before: float, after: float) -> bool:
    """Whether ``before -> after`` is a change beyond the dead-band."""
    return abs(after - before) > band.width(before)


def direction(band: DeadBand, before: float, after: float) -> int:
    """+1 for an increase beyond the band, -1 for a decrease, 0 within it."""
    delta = after - before
    width = band.width(before)
    if delta > width:
        return 1
    if delta < -width:
        return -1
    return 0


def compare_value(op: Op, value: float, threshold: float, band: DeadBand) -> bool:
    """A condition's value test: ``value op threshold`` (``=`` within the band)."""
    if op is Op.LT:
        return value < threshold
    if op is Op.LE:
        return value <= threshold
    if op is Op.GT:
        return value > threshold
    if op is Op.GE:
        return value >= threshold
    if op is Op.EQ:
        return abs(value - threshold) <= band.width(threshold)
    raise ModelError(f"operator {op.value!r} does not compare values")


def compare_change(op: Op, before: float, after: float, band: DeadBand) -> bool:
    """A prediction's change test from ``before`` to ``after``, under the dead-band."""
    delta = after - before
    width = band.width(before)
    if op is Op.GT:
        return delta > width
    if op is Op.LT:
        return delta < -width
    if op is Op.EQ:
        return abs(delta) <= width
    if op is Op.GE:
        return delta >= -width
    if op is Op.LE:
        return delta <= width
    raise ModelError(f"operator {op.value!r} does not compare changes")
