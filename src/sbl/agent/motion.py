"""What the robot's actions do, learned from what changed when: turns, translations, full turns.

Nothing here knows an action by its name. :class:`ActionRoles` watches every transition and keeps,
per action, how far the blobs seen before and after moved sideways (in image widths, signed) and
how much they grew (mean log size ratio, signed). An action that shifts every blob the same way
and hardly changes their sizes **turns** the robot; its shift's sign says which way. An action
that makes blobs grow is a step **forward**, one that makes them shrink a step **back**. The
effects are medians of the latest uses, so that a swap of the turning actions mid-run (the
paper's fault) is learned within a few uses.

How many turns make a **full turn** is learned from runs of one turning action: the first view
of the run that comes back close to the run's first view (:func:`full_turn`). The dwell's
panorama is such a run; so is the sweep's scan.
"""

from __future__ import annotations

import itertools
import math
import statistics
from collections.abc import Collection, Sequence
from dataclasses import dataclass, field
from typing import Any

from sbl.agent.state_io import Action, load_fields, save_fields
from sbl.percepts import Blob, Scene, Sensor
from sbl.planner import FeatureScales, scene_distance

__all__ = [
    "ActionEffect",
    "ActionRoles",
    "below_reach",
    "clear_reading",
    "full_turn",
    "view_distance",
]

#: Latest uses of an action its effect is the median of (a swap of turns is learned in 5).
RECENT = 9
#: Latest uses of an action its turning magnitude is summed over (robust to odd uses).
LONG = 31
#: Uses a magnitude is shrunk by: a mean over few uses is pulled toward nothing.
SHRINK = 3
#: A turn's magnitude is at least this much of the image width a use (a step toward a wall at
#: an angle slides blobs sideways too, by up to about 0.03)...
TURN_MAGNITUDE = 0.04
#: ...and at least this share of the largest magnitude of any action (a world's small turns are
#: half its big ones).
MAGNITUDE_SHARE = 0.4
#: A reading this share of the sensor's seen span from either end is clear (not clipped).
CLEAR = 0.02
#: A step changes a sensor consistently when the median change is this many times its spread.
CONSISTENT = 2.0
#: Transitions of an action (that changed the scene) before its role is judged.
LEAST_SAMPLES = 2
#: A turn shifts blobs sideways by at least this much of the image width on average.
TURN_SHIFT = 0.06
#: Blobs within this much of the image width from its middle are what the robot faces.
CENTRE = 0.2
#: A turn shifts blobs at least this part of the largest median shift of any action.
TURN_SHARE = 0.3
#: Longest run of one action that is kept to look for a full turn.
MAX_RUN = 30
#: Fewest views of a run before a full turn is looked for in it (the median needs them).
LEAST_RUN = 7
#: A view a full turn on is this alike its first (a share of the run's median distance).
RETURN_SHARE = 0.34
#: A run's views differ from its first by at least this much (median) if it turns at all.
LEAST_CHANGE = 0.5
#: A turn's views differ from one to the next by at least this share of that median (a turn
#: changes the view every time; a step pressed against a wall hardly at all).
STEP_SHARE = 0.1
#: Views of a run in a row that hardly change before it counts as stalled...
STALL = 3
#: ...each changing less than this (a scene distance: a sensor's jitter, not a turn).
STILL = 0.1
#: Fewest turns a full turn may have (fewer would be a turn of 120° or more, not a scan).
LEAST_PERIOD = 3


def view_distance(scene: Scene, goal: Scene, scales: FeatureScales) -> float:
    """The planner's scene distance without its cap of 1 a percept: a slope far from the goal.

    With the cap, every far-off blob costs 1 wherever the robot stands and a line of steps has
    no slope to follow; without it, a wall's size and place keep telling how far off it is.
    """
    return scene_distance(scene, goal, scales, cap=None)


def clear_reading(name: str, value: float, scales: FeatureScales) -> bool:
    """Whether a reading of sensor ``name`` is clear of both ends of what it has shown."""
    lo, hi = scales.value_lo.get(name), scales.value_hi.get(name)
    if lo is None or hi is None or hi - lo <= 1e-9:
        return False
    margin = CLEAR * (hi - lo)
    return lo + margin < value < hi - margin


def below_reach(name: str, value: float, scales: FeatureScales) -> bool:
    """Whether a reading of sensor ``name`` is clear of the top of what it has shown (its reach).

    The least reading is not an end to avoid here: it is the nearest wall.
    """
    hi = scales.value_hi.get(name)
    return hi is not None and value < hi - CLEAR * scales.value_span(name)


def full_turn(views: Sequence[Scene], scales: FeatureScales) -> int | None:
    """How many turns of a run of one turning action bring its views back, or None.

    The least j >= 3 such that every view j turns on from another is like it: the mean distance
    of the pairs (view i, view i + j) is under a third of the median distance of the run's views
    to its first one, over at least two pairs. One pair alone is fooled by a wall seen close up,
    which looks alike from many headings.
    """
    if len(views) < LEAST_RUN:
        return None
    middle = statistics.median(view_distance(view, views[0], scales) for view in views[1:])
    if middle < LEAST_CHANGE:
        return None  # the views hardly change: not a turn (a step pressed against a wall)
    steps = statistics.median(view_distance(b, a, scales) for a, b in itertools.pairwise(views))
    if steps < STEP_SHARE * middle:
        # Far from the first view but hardly changing from one to the next: a step that drove
        # into a wall and stays there, every later view alike, not a turn.
        return None
    scores = {}
    for j in range(LEAST_PERIOD, len(views) - 1):
        pairs = [view_distance(views[i + j], views[i], scales) for i in range(len(views) - j)]
        if len(pairs) >= 2:
            scores[j] = statistics.fmean(pairs)
    passing = {j: score for j, score in scores.items() if score < RETURN_SHARE * middle}
    if not passing:
        return None
    # The least that is nearly as good as the best: a turn short of a full one also passes
    # on a wall seen close up; two full turns pass as well as one.
    best = min(passing.values())
    return min(j for j, score in passing.items() if score <= 1.5 * best + 1e-9)


def stalled(views: Sequence[Scene], scales: FeatureScales) -> bool:
    """Whether the last :data:`STALL` views of a run hardly changed from one to the next.

    A turn changes the view every time (but facing a wall close up, once or twice); a step
    pressed against a wall, taken for a turn, keeps showing the same wall.
    """
    if len(views) <= STALL:
        return False
    recent = views[-STALL - 1 :]
    return all(view_distance(b, a, scales) < STILL for a, b in itertools.pairwise(recent))


@dataclass
class ActionEffect:
    """What one action did to the view at its latest uses (medians: odd views do not count)."""

    shifts: list[float] = field(default_factory=list, metadata={"most": LONG})
    """Sideways moves of the blobs seen before and after, in image widths (signed), latest last."""
    growths: list[float] = field(default_factory=list, metadata={"most": RECENT})
    """Log ratios of the sizes of the blobs in the middle of the image (signed)."""
    samples: int = 0
    """Transitions that changed the scene."""

    @property
    def shift(self) -> float:
        """The median sideways move of the latest :data:`RECENT` uses."""
        return statistics.median(self.shifts[-RECENT:]) if self.shifts else 0.0

    @property
    def growth(self) -> float:
        """The median growth of the latest uses."""
        return statistics.median(self.growths) if self.growths else 0.0

    @property
    def magnitude(self) -> float:
        """How far a use turns the view: the sum of |shift| over the latest uses, plus a few.

        A turn made facing a wall that fills the view shifts nothing; a median of nine uses is
        pulled under any threshold by three of them, a shrunk mean of 31 is not.
        """
        return sum(abs(s) for s in self.shifts) / (len(self.shifts) + SHRINK)

    @property
    def size(self) -> float:
        """How far a use turns the view on average: the mean |shift|, not shrunk.

        Which of two known turns is finer: a shrunk mean would favour the one used least.
        """
        return sum(abs(s) for s in self.shifts) / len(self.shifts) if self.shifts else 0.0

    @property
    def way(self) -> int:
        """Which way it turns the view: the sign of the sum of the recent shifts (else of all).

        A sum, not a median: the uses that turned the view shift it far, the ones made facing a
        wall hardly at all (and either way), so a few of those cannot flip it; a swap of the
        turning actions still shows within a few uses.
        """
        recent = sum(self.shifts[-RECENT:])
        if recent == 0:
            recent = sum(self.shifts)
        return 1 if recent > 0 else -1

    def update(self, shift: float, growth: float) -> None:
        """Fold in one transition; shifts beyond :data:`LONG`, growths beyond :data:`RECENT` go."""
        self.shifts = [*self.shifts, shift][-LONG:]
        self.growths = [*self.growths, growth][-RECENT:]
        self.samples += 1


_PERIODS = {"values": {"least": 1}}
_CHANGES = {"values": {"values": {"most": RECENT}}}


@dataclass
class ActionRoles:
    """Which actions turn (and which way), which step forward or back, and full turns."""

    effects: dict[Action, ActionEffect] = field(default_factory=dict)
    periods: dict[Action, int] = field(default_factory=dict, metadata=_PERIODS)
    evidence: dict[Action, int] = field(default_factory=dict)
    """How many pairs of views a full turn was learned from: a longer run's period wins."""
    run_action: Action | None = None
    run_views: list[Scene] = field(default_factory=list)
    sensor_changes: dict[Action, dict[str, list[float]]] = field(
        default_factory=dict, metadata=_CHANGES
    )
    """Per action and scalar sensor, the latest changes of the reading (both readings clear)."""

    def observe(
        self, before: Scene, action: str, after: Scene, scales: FeatureScales, changed: bool
    ) -> None:
        """Learn from one transition."""
        if not changed:
            views = self.run_views
            if (
                action == self.run_action
                and views
                and (len(views) < 3 or not views[-1] == views[-2] == views[-3])
                and action in self.turns()
            ):
                # A turn facing a wall that fills the view changes nothing, yet it turns: the
                # run goes on through one such view, or a scan pressed against a wall never sees
                # a full turn. Two in a row are a step blocked by a wall (a step taken for a
                # turn), which ends the run.
                self._follow_run(before, action, before, scales)
            else:
                self.run_action, self.run_views = None, []  # a blocked step ends any run
            return
        self._follow_run(before, action, after, scales)
        self._follow_sensors(before, action, after, scales)
        shifts, growths = [], []
        for name, have in after.items():
            was = before.get(name)
            if isinstance(have, Blob) and isinstance(was, Blob):
                shifts.append((have.x - was.x) / scales.x_span)
                # What the robot faces is in the middle of the image; blobs at the edges also
                # grow or shrink as they slide in or out of view, whichever way it moves.
                if (
                    abs(was.x / scales.x_span - 0.5) < CENTRE
                    and abs(have.x / scales.x_span - 0.5) < CENTRE
                ):
                    growths.append(math.log((have.size + 1.0) / (was.size + 1.0)))
        if shifts:
            effect = self.effects.setdefault(action, ActionEffect())
            effect.update(statistics.fmean(shifts), statistics.fmean(growths) if growths else 0.0)

    def _follow_sensors(
        self, before: Scene, action: str, after: Scene, scales: FeatureScales
    ) -> None:
        # A clipped reading (the range sensor at its reach) says nothing of how far a step goes.
        for name, have in after.items():
            was = before.get(name)
            if (
                isinstance(have, Sensor)
                and isinstance(was, Sensor)
                and clear_reading(name, was.value, scales)
                and clear_reading(name, have.value, scales)
            ):
                changes = self.sensor_changes.setdefault(action, {})
                changes[name] = [*changes.get(name, []), have.value - was.value][-RECENT:]

    def sensor_step(self, action: str, sensor: str, inverse: str | None = None) -> float | None:
        """How much ``action`` changes ``sensor``'s reading (the recent median), or None.

        Where the action's own is unknown, minus that of its ``inverse`` (a step back undoes a
        step ahead).
        """
        own = self.sensor_changes.get(action, {}).get(sensor)
        if own:
            return statistics.median(own)
        other = None if inverse is None else self.sensor_changes.get(inverse, {}).get(sensor)
        return -statistics.median(other) if other else None

    def stepping_sensor(
        self, ahead: str, back: str | None, scales: FeatureScales, *, least: int = 3
    ) -> str | None:
        """The scalar sensor a step changes consistently (a range sensor), or None.

        Its recent changes by the step ahead (and minus those by the step back) have a median
        at least twice their spread and 2 % of the sensor's span: a random sensor's do not.
        """
        best: tuple[float, str] | None = None
        names = set(self.sensor_changes.get(ahead, {}))
        if back is not None:
            names |= set(self.sensor_changes.get(back, {}))
        for name in sorted(names):
            changes = list(self.sensor_changes.get(ahead, {}).get(name, []))
            if back is not None:
                changes += [-c for c in self.sensor_changes.get(back, {}).get(name, [])]
            if len(changes) < least:
                continue
            median = statistics.median(changes)
            spread = statistics.median(abs(c - median) for c in changes)
            span = scales.value_span(name)
            if median == 0 or abs(median) < CONSISTENT * spread or abs(median) < 0.02 * span:
                continue
            score = abs(median) / span
            if best is None or score > best[0]:
                best = (score, name)
        return None if best is None else best[1]

    def _follow_run(self, before: Scene, action: str, after: Scene, scales: FeatureScales) -> None:
        if action != self.run_action or not self.run_views:
            self.run_action, self.run_views = action, [before]
        self.run_views.append(after)
        if len(self.run_views) > MAX_RUN:
            self.run_views = []
            return
        # A run can only beat the evidence it was learned from by being longer (and the search
        # is quadratic in the run): skip runs too short for that.
        longest_pairs = len(self.run_views) - LEAST_PERIOD
        if longest_pairs > self.evidence.get(action, 0) and action in self.turns():
            period = full_turn(self.run_views, scales)
            pairs = 0 if period is None else len(self.run_views) - period
            if period is not None and pairs > self.evidence.get(action, 0):
                self.periods[action] = period
                self.evidence[action] = pairs

    def turns(self) -> dict[str, int]:
        """The turning actions and which way each turns (+1 or -1: the sign of the blobs' shift).

        A turn by its shrunk mean magnitude (:attr:`ActionEffect.magnitude`) or by the median
        of its latest uses; its way by the recent median, so that a swap is learned in a few uses.
        """
        known = {a: e for a, e in self.effects.items() if e.samples >= LEAST_SAMPLES}
        if not known:
            return {}
        largest = max(abs(e.shift) for e in known.values())
        strongest = max(e.magnitude for e in known.values())
        return {
            action: effect.way
            for action, effect in known.items()
            if effect.magnitude >= max(TURN_MAGNITUDE, MAGNITUDE_SHARE * strongest)
            or abs(effect.shift) >= max(TURN_SHIFT, TURN_SHARE * largest)
        }

    def translations(self) -> list[str]:
        """The actions that change the view and do not turn, most growing first.

        The first is taken as the step ahead and the last as the step back: a line search and
        a sweep need only a step and its inverse, and which of them the camera faces does not
        matter to either. A world with one such action (MiniGrid's ``forward``) has no step back.
        """
        turns = self.turns()
        # One use is enough for a step that hardly shifts the view (a step back seldom used).
        moves = [
            (-effect.growth, action)
            for action, effect in self.effects.items()
            if action not in turns
            and (effect.samples >= LEAST_SAMPLES or abs(effect.shift) < 0.5 * TURN_SHIFT)
        ]
        return [action for _, action in sorted(moves)]

    def known(self, action: str) -> bool:
        """Whether ``action`` has changed the view often enough for its role to be judged."""
        effect = self.effects.get(action)
        return effect is not None and effect.samples >= LEAST_SAMPLES

    def finest_turn(self, way: int | None = None, exclude: Sequence[str] = ()) -> str | None:
        """The turning action that turns least (of direction ``way``, if given), or None.

        Actions in ``exclude`` are passed over while another turn is known.
        """
        turns = self.turns()
        choices = [(self.effects[a].size, a) for a, w in turns.items() if way is None or w == way]
        kept = [choice for choice in choices if choice[1] not in exclude]
        return min(kept or choices)[1] if choices else None

    def period(self, action: str) -> int | None:
        """How many ``action`` turns make a full turn, if learned."""
        return self.periods.get(action)

    def period_of(self, turn: str) -> int | None:
        """The full turn of ``turn``: its own, or that of an opposite turn as large, if learned."""
        own = self.period(turn)
        if own is not None or turn not in self.effects:
            return own
        size = self.effects[turn].size
        way = self.turns().get(turn)
        for other, other_way in self.turns().items():
            other_size = self.effects[other].size
            if other_way != way and abs(other_size - size) <= 0.25 * max(size, other_size):
                period = self.period(other)
                if period is not None:
                    return period
        return None

    def full_turn_of(self, way: int) -> tuple[str, int] | None:
        """A turn of direction ``way`` whose full turn is known (or the opposite's, by symmetry)."""
        turn = self.finest_turn(way)
        if turn is None:
            return None
        period = self.period(turn)
        if period is None:
            opposite = self.finest_turn(-way)
            period = None if opposite is None else self.period(opposite)
        return None if period is None else (turn, period)

    def to_json(self) -> dict[str, Any]:
        """The roles as JSON (inside an agent state): every field."""
        return save_fields(self)

    @classmethod
    def from_json(
        cls, raw: Any, *, where: str, actions: Collection[str] | None = None
    ) -> ActionRoles:
        """Rebuild roles saved with :meth:`to_json`, strictly; errors name ``where`` and the key.

        Action names are checked against ``actions`` where they are given.
        """
        roles = cls()
        load_fields(roles, raw, where, actions=actions)
        return roles
