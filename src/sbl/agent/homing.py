"""Panorama goal sources: remember the goal by a panorama, home on it by legs and lines.

The Morris water maze of §IV.F (``panorama``, a hidden goal) and the shown goal
(``shown-panorama``), both done by snapshot homing on the real views:

1. **Dwell as a panorama.** On the goal the robot turns the same way at every dwell action (the
   finest turning action it has learned, :mod:`sbl.agent.motion`); the arrival view and the views
   after it, cut to one full turn, are the place's panorama (the newest replaces the older).
2. **Homing**, each try:

   a. *Compass*: the panorama view the robot faces is the nearest by blob x-positions alone.
   b. *Axis legs* (where a scalar sensor reads a wall within its reach from the goal): face the
      panorama view with the least reading (the wall faced most squarely), align once or twice on
      its largest blob (at most one turn at a time), and drive until the sensor reads as it did on
      the goal, by the learned change of a step; then the view a quarter turn from it; in turn.
   c. *Line searches*: step while the uncapped view distance to the panorama view faced (the
      nearest of its neighbours) shrinks; at the first step that does not (``patience``), or a
      blocked one, walk back to the best point; if the very first step was worse, search the other
      way. Then turn a ``line_share`` of a full turn, next line. For a shown goal the lines run
      only along the goal view's heading and those ``line_share`` apart from it.

   The goal signal ends the trial wherever it comes.
3. **A moved goal noticed fast** (``panorama``): a try ends when the view has matched as well as
   at past arrivals ``hits`` times without the signal; a place whose last try failed has failed
   once (``give_up``), and a place failed ``place_patience`` times is given up: the goal has moved
   and the explorer searches.

Nothing here reads an action's name, the turn angle, the step length or the arena's size: the
roles, the full turn and each step's sensor change are learned (:class:`ActionRoles`).
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Collection
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from sbl.agent.goal_sources import PlaceMiss, PlacesSettings, RememberedPlaces, _PlacesState
from sbl.agent.motion import clear_reading, full_turn, view_distance
from sbl.agent.parts import AgentContext
from sbl.agent.settings import check_fields, count_field, flag_field
from sbl.agent.state_io import INFINITE, SIGNED, Action
from sbl.errors import ModelError
from sbl.percepts import Blob, Scene, Sensor

__all__ = [
    "PanoramaHoming",
    "PanoramaSettings",
    "ShownPanorama",
    "ShownPanoramaSettings",
    "compass_distance",
]

#: A line step must come this much closer to the view to count as better.
BETTER = 1e-6
#: Arrival distances kept to judge what "as well as at past arrivals" means.
ARRIVALS_KEPT = 20
#: Random actions between two homing tries (a fresh lattice of lines).
SHAKE = 2
#: Legs driven, as a multiple of the axis views (a1, a2, a1, a2, ...).
LEG_ROUNDS = 3
#: Alignments on the leg view's largest blob before driving.
ALIGNMENTS = 2
#: Most steps of one leg's drive, in full turns' worth of steps (a bound, not a tuning).
MOST_DRIVE = 2
#: Uses of an action before its role is trusted for homing; a probe is a run of as many.
PROBE_USES = 3
#: Probe runs of each action at most, a trial.
PROBE_RUNS = 2
#: The stages of a leg, in order.
_STAGES = ("turn", "align", "sense", "drive")


@dataclass(frozen=True, slots=True)
class PanoramaSettings(PlacesSettings):
    """The ``panorama`` source's settings: the remembered places', and how it homes on them.

    Attributes:
        legs: Before the line searches of a try, drive legs by a scalar sensor (the range):
            face a panorama view that holds a wall within the sensor's reach and drive until
            the sensor reads as it did there; two such views a quarter turn apart, in turn.
        lines: Line searches in one homing try.
        patience: Steps of a line that come no closer to the view before it ends.
        line_share: Lines are a full turn over this many turns apart (6: a sixth of a turn).
        shift_lattice: Every second line turns one turn more, so the lattice of steps shifts.
        goal_axes: Lines only along the headings of the shown goal's view (and ``line_share``
            apart from it); a hidden goal has none.
        first_guess: Where what the robot faces looks larger than from the goal, a line starts
            with the step back.
        tries: Homing tries a trial (2 random actions between two).
        hits: Views as close to the panorama as past arrivals were, without the goal signal,
            before a try ends (the goal has moved, or the line missed it); 0: never.
        give_up: A place whose last try failed is debited (failed once): a moved goal.
    """

    legs: bool = flag_field(True)
    lines: int = count_field(6, 1)
    patience: int = count_field(1, 1)
    line_share: int = count_field(6, 2)
    shift_lattice: bool = flag_field(False)
    goal_axes: bool = flag_field(False)
    first_guess: bool = flag_field(True)
    tries: int = count_field(1, 1)
    hits: int = count_field(2, 0)
    give_up: bool = flag_field(True)

    def __post_init__(self) -> None:
        check_fields(self, "goal.panorama")


@dataclass(frozen=True, slots=True)
class ShownPanoramaSettings(PanoramaSettings):
    """The ``shown-panorama`` source's settings: by default, those of a goal that does not move.

    Its lines run on the goal's axes, it tries until the trial's cap and never gives up.

    Attributes:
        shown_patience: Actions of a trial the source heads for the shown goal while it has no
            panorama; then it gives no target and the explorer searches.
    """

    goal_axes: bool = flag_field(True)
    tries: int = count_field(20, 1)
    hits: int = count_field(0, 0)
    give_up: bool = flag_field(False)
    shown_patience: int = count_field(60, 1)

    def __post_init__(self) -> None:
        check_fields(self, "goal.shown-panorama")


def compass_distance(scene: Scene, view: Scene, x_span: float) -> float:
    """How unlike two views' headings are: blob x-positions only (1 per blob seen in one only).

    Sizes change with where the robot stands; which way it faces shows in where the blobs are.
    """
    total = 0.0
    for name in sorted(set(scene) | set(view)):  # in order: the same sum in every process
        have, want = scene.get(name), view.get(name)
        if isinstance(have, Blob) and isinstance(want, Blob):
            total += abs(have.x - want.x) / x_span
        elif isinstance(have, Blob) or isinstance(want, Blob):
            total += 1.0
    return total


@dataclass
class _Line:
    direction: int = field(default=1, metadata={"choices": (1, -1)})  # +1: ahead; -1: back
    best: float = field(default=0.0, metadata=INFINITE)
    moved_since_best: int = 0
    fails: int = 0
    improved: bool = False
    reversed: bool = False
    waiting: bool = True  # the first step of the line (or of its other half) is not taken yet


@dataclass
class _Homing:
    place: int
    k: int = field(metadata=SIGNED)
    lines: int = 0
    tries: int = 0
    hits: int = 0
    ahead: Action = ""
    back: Action | None = None
    plus: Action | None = None  # the finest turn the panorama's way, frozen for the trial
    minus: Action | None = None  # and the other way
    axis: int | None = None  # the shown goal's panorama index: lines along its headings
    sensor: str | None = None  # the scalar sensor the legs drive by
    legs: list[int] = field(default_factory=list)  # panorama indices of the legs still to go
    # turn → align → sense (stepping while clipped) → drive
    leg_stage: str = field(default="turn", metadata={"choices": _STAGES})
    aligns: int = 0
    approach: int = 0
    drive: int = field(default=0, metadata=SIGNED)  # steps of the leg's drive (negative: back)
    driven: int = 0
    still: int = 0  # legs in a row that drove no step: the legs have converged
    line: _Line | None = None


@dataclass(init=False, repr=False, eq=False)
class _PanoramaState(_PlacesState):
    _panoramas: dict[int, list[Scene]] = field(
        default_factory=dict, metadata={"values": {"non_empty": True}}
    )
    """By place: the panorama, one full turn of views from the arrival view on."""
    _ways: dict[int, int] = field(default_factory=dict, metadata={"values": {"choices": (1, -1)}})
    """By place: the way its panorama turns."""
    _recording: list[Scene] = field(default_factory=list)
    """The views of the dwell under way."""
    _recording_turn: Action | None = None
    """The turn the dwell under way records with."""
    _dwell_step: Action | None = None
    """The last dwell action, whose view comes next."""
    _arrivals: list[float] = field(default_factory=list, metadata={"most": ARRIVALS_KEPT})
    """How well the view matched the panorama at past arrivals by homing."""
    _home: _Homing | None = None
    """The homing try under way."""
    _queue: list[Action] = field(default_factory=list)
    """Actions decided on and still to take."""
    _given_up: bool = False
    """Homing was given up in this trial."""
    _pending: PlaceMiss | None = None
    """A miss to report at the next check."""
    _probes: int = 0
    """Probe runs taken in this trial."""


class PanoramaHoming(_PanoramaState, RememberedPlaces):
    """Hidden-goal memory by place, with a panorama per place and homing by legs and lines."""

    Settings = PanoramaSettings
    EXCLUDED = RememberedPlaces.EXCLUDED | {"_homing": "the settings again, as homing's"}

    def __init__(self, settings: PanoramaSettings, rng: np.random.Generator) -> None:
        super().__init__(settings, rng)
        self._homing = settings

    def begin_trial(self, goal: Scene | None) -> None:
        """No homing under way; the last dwell's recording is over."""
        super().begin_trial(goal)
        self._recording, self._recording_turn, self._dwell_step = [], None, None
        self._home, self._queue, self._given_up, self._pending = None, [], False, None
        self._probes = 0

    # -- the panorama ----------------------------------------------------------------------

    def dwell_action(self, context: AgentContext) -> str | None:
        """The finest turn, the same way all dwell long; what kept the signal until one is known."""
        roles = context.roles
        turn = self._recording_turn
        if turn is None:
            with_period = [a for a in roles.turns() if roles.period(a) is not None]
            # The finest turn whose full turn is known: the most views in the panorama.
            turn = max(with_period, key=lambda a: roles.period(a) or 0) if with_period else None
        turn = turn or roles.finest_turn()
        return turn if turn is not None else super().dwell_action(context)

    def dwelt(self, action: str, kept_signal: bool) -> None:
        """Count the dwell action; its view (if the signal stayed) comes next, in ``signal``."""
        super().dwelt(action, kept_signal)
        self._dwell_step = action

    def signal(self, context: AgentContext, scene: Scene) -> None:
        """An arrival starts a panorama; a dwell turn's view extends it."""
        dwell_step, self._dwell_step = self._dwell_step, None
        if dwell_step is None:
            self._arrived(context, scene)
        elif (
            self._recording
            and dwell_step == (self._recording_turn or dwell_step)
            and dwell_step in context.roles.turns()
        ):
            self._recording_turn = dwell_step
            self._recording.append(scene)
            self._keep_panorama(context)
        super().signal(context, scene)

    def _arrived(self, context: AgentContext, scene: Scene) -> None:
        home = self._home
        if home is not None and home.place in self._panoramas:
            # Found by homing: this is how well the view matches the panorama on the platform.
            best = min(
                view_distance(scene, view, context.scales) for view in self._panoramas[home.place]
            )
            self._arrivals = [*self._arrivals, best][-ARRIVALS_KEPT:]
        self._recording, self._recording_turn = [scene], None

    def _keep_panorama(self, context: AgentContext) -> None:
        # The full turn learned from the longest run of this turn (the sweep's scan) is surer
        # than one dwell's: 12 dwell views show a 12-turn period by a single pair of views.
        turn = self._recording_turn
        period = None if turn is None else context.roles.period_of(turn)
        if period is None:
            period = full_turn(self._recording, context.scales)
        if period is not None and len(self._recording) < period:
            return
        place = self._last_place
        if period is None or place is None or turn is None:
            return
        way = context.roles.turns().get(turn)
        if way is None:
            return
        # The newest panorama of a place replaces the older: it was taken where the goal is now.
        self._panoramas[place] = list(self._recording[:period])
        self._ways[place] = way

    # -- homing ----------------------------------------------------------------------------

    def targets(self, context: AgentContext) -> list[Scene] | None:
        """The best live place's views; none once homing gave it up, or where it has no panorama.

        Heading for a place's views by the model leads nowhere as often as not, while the sweep
        finds the goal (again, or where it has moved to) and the dwell then takes its panorama.
        A place found before the robot knew a full turn (in its first actions) has no panorama;
        one is taken on the next arrival.
        """
        if self._given_up:
            return None  # homed on and given up: the goal has moved (or homing fell short)
        views = super().targets(context)
        if (
            views is not None
            and self._target not in self._panoramas
            and any(context.roles.full_turn_of(way) is not None for way in (1, -1))
        ):
            return None
        return views

    def steer(self, context: AgentContext, scene: Scene) -> str | None:
        """The next action of a homing try, or None (no panorama to home on, or given up)."""
        if self._queue:
            return self._queue.pop(0)
        home = self._home
        if home is None:
            probe = self._probe(context)
            if probe is not None:
                return probe
            home = self._start(context)
            if home is None:
                return None
        views = self._panoramas.get(home.place)
        if views is None:
            self._home = None
            return None
        hits = self._homing.hits
        if hits and self._matched_without_signal(context, scene, views):
            home.hits += 1
            if home.hits >= hits:
                return self._end_try(context)
        if home.legs:
            action = self._leg(context, scene, home, views)
            if action is not None:
                return action
        return self._line_step(context, scene, home, views)

    def _probe(self, context: AgentContext) -> str | None:
        # Homing needs a step, its inverse and the turns both ways, judged from enough uses: a
        # turn made facing a wall shifts nothing, so an action is tried in runs of a few (trial 1
        # often never takes the step back). At most a few runs of each action a trial.
        if self._given_up or not self._may_probe(context):
            return None
        roles = context.roles
        samples = {
            a: (roles.effects[a].samples if a in roles.effects else 0) for a in context.actions
        }
        unsure = [a for a in context.actions if samples[a] < PROBE_USES]
        if not unsure and len(roles.translations()) >= 2:
            return None
        if self._probes >= PROBE_RUNS * len(context.actions):
            return None
        if not unsure:  # one translation only: the least used action may be the other
            unsure = [min(context.actions, key=lambda a: (samples[a], context.actions.index(a)))]
        fewest = min(samples[a] for a in unsure)
        choices = [a for a in unsure if samples[a] == fewest]
        self._probes += 1
        action = choices[int(self._rng.integers(len(choices)))]
        self._queue = [action] * (PROBE_USES - 1)
        return action

    def _may_probe(self, context: AgentContext) -> bool:
        return self._homable(context)

    def _homable(self, context: AgentContext) -> bool:
        return any(place in self._panoramas for place in self.memory.live_places())

    def _start(self, context: AgentContext) -> _Homing | None:
        if self._given_up:
            return None
        live = [place for place in self.memory.live_places() if place in self._panoramas]
        roles = context.roles
        translations = roles.translations()
        if not live or not translations or not roles.turns():
            return None
        place = live[0]
        way = self._ways[place]
        back = translations[-1] if len(translations) > 1 else None
        home = _Homing(place=place, k=-1, ahead=translations[0], back=back)
        # The roles are frozen for the trial: medians of later uses drift near walls.
        home.plus, home.minus = roles.finest_turn(way), roles.finest_turn(-way)
        home.axis = self._axis(context, self._panoramas[place])
        self._home = home
        self._begin_try(context, home)
        return home

    def _axis(self, context: AgentContext, views: list[Scene]) -> int | None:
        return None

    def _begin_try(self, context: AgentContext, home: _Homing) -> None:
        home.lines, home.hits, home.line, home.k = 0, 0, None, -1
        home.legs, home.leg_stage, home.aligns, home.approach, home.still = [], "turn", 0, 0, 0
        if not self._homing.legs:
            return
        views = self._panoramas[home.place]
        home.sensor = self._leg_sensor(context, home, views)
        if home.sensor is None:
            return
        axes = self._axis_views(context, views, home.sensor)
        home.legs = axes * LEG_ROUNDS

    def _leg_sensor(self, context: AgentContext, home: _Homing, views: list[Scene]) -> str | None:
        """The scalar sensor whose reading a step changes consistently (the range), or None."""
        name = context.roles.stepping_sensor(home.ahead, home.back, context.scales)
        return name if name is not None and any(name in view for view in views) else None

    def _axis_views(self, context: AgentContext, views: list[Scene], sensor: str) -> list[int]:
        """a1, the view with the least clear reading, and a2, the least a quarter turn from it."""
        readings = {}
        for i, view in enumerate(views):
            reading = view.get(sensor)
            if isinstance(reading, Sensor) and clear_reading(sensor, reading.value, context.scales):
                readings[i] = reading.value
        if not readings:
            return []
        a1 = min(readings, key=lambda i: (readings[i], i))
        period = len(views)
        quarter = max(1, round(period / 4))
        near = {
            (a1 + sign * quarter + offset) % period for sign in (1, -1) for offset in (-1, 0, 1)
        }
        across = [i for i in sorted(near) if i in readings and i != a1]
        if not across:
            return [a1]
        return [a1, min(across, key=lambda i: (readings[i], i))]

    # -- legs --------------------------------------------------------------------------------

    def _leg(
        self, context: AgentContext, scene: Scene, home: _Homing, views: list[Scene]
    ) -> str | None:
        while home.legs:
            target = home.legs[0]
            if home.leg_stage == "turn":
                if home.k < 0:
                    home.k = self._compass(context, scene, views)
                home.leg_stage, home.aligns, home.approach = "align", 0, 0
                self._queue = self._turn_to(home, target)
                if self._queue:
                    return self._queue.pop(0)
                continue
            if home.leg_stage == "align":
                if home.aligns < ALIGNMENTS:
                    home.aligns += 1
                    turn = self._alignment(context, scene, views, target, home)
                    if turn is not None:
                        return turn
                home.leg_stage = "sense"
                continue
            assert home.sensor is not None
            if home.leg_stage == "drive":
                # Step by step, so that a wall met on the way ends the drive.
                last = self._step(home, home.drive)
                if home.driven < abs(home.drive) and last not in context.idle:
                    home.driven += 1
                    return last
                self._leg_done(home, moved=home.driven > 0 or home.approach > 0)
                continue
            want = views[target].get(home.sensor)
            have = scene.get(home.sensor)
            step = context.roles.sensor_step(home.ahead, home.sensor, home.back)
            if not isinstance(want, Sensor) or not isinstance(have, Sensor) or not step:
                self._leg_done(home, moved=False)
                continue
            if not clear_reading(home.sensor, have.value, context.scales):
                # Clipped here, clear in the view: one step at a time toward it.
                toward = 1 if (want.value - have.value) * step > 0 else -1
                action = self._step(home, toward)
                blocked = home.approach > 0 and action in context.idle
                if home.approach < MOST_DRIVE * len(views) and not blocked:
                    home.approach += 1
                    return action
                self._leg_done(home, moved=home.approach > 0)
                continue
            most = MOST_DRIVE * len(views)
            steps = max(-most, min(most, round((want.value - have.value) / step)))
            if steps == 0:
                self._leg_done(home, moved=home.approach > 0)
                continue
            home.leg_stage, home.drive, home.driven = "drive", steps, 1
            return self._step(home, steps)
        return None

    def _leg_done(self, home: _Homing, *, moved: bool) -> None:
        home.legs.pop(0)
        home.leg_stage, home.aligns, home.approach, home.drive, home.driven = "turn", 0, 0, 0, 0
        home.still = 0 if moved else home.still + 1
        if home.still >= 2:
            home.legs = []  # two legs in a row found the robot where the sensor wants it

    def _alignment(
        self, context: AgentContext, scene: Scene, views: list[Scene], target: int, home: _Homing
    ) -> str | None:
        """One turn that brings the leg view's largest blob toward its place, or None."""
        view = views[target]
        floor = set.intersection(*(set(v) for v in views))
        blobs = [(p.size, n) for n, p in view.items() if isinstance(p, Blob) and n not in floor]
        if not blobs:
            return None
        name = max(blobs)[1]
        want = view[name]
        have = scene.get(name)
        assert isinstance(want, Blob)
        x_span = context.scales.x_span
        if isinstance(have, Blob):
            offset = (want.x - have.x) / x_span  # the shift wanted, in image widths
            turn = self._turn_shift(context, home, 1 if offset > 0 else -1)
            if turn is None:
                return None
            action, shift = turn
            if abs(offset) / shift < 0.5:
                return None
            return action
        # Out of sight: one turn toward the side it was on (blobs must shift that way).
        turn = self._turn_shift(context, home, 1 if want.x < 0.5 * x_span else -1)
        return None if turn is None else turn[0]

    def _turn_shift(
        self, context: AgentContext, home: _Homing, shift_way: int
    ) -> tuple[str, float] | None:
        """The frozen turn that shifts blobs ``shift_way`` and how far (image widths) a use."""
        way = self._ways[home.place]
        action = home.plus if shift_way == way else home.minus
        if action is None:
            return None
        effect = context.roles.effects.get(action)
        shift = 0.0 if effect is None else abs(effect.shift)
        return (action, shift) if shift > 0 else None

    # -- lines -------------------------------------------------------------------------------

    def _line_step(
        self, context: AgentContext, scene: Scene, home: _Homing, views: list[Scene]
    ) -> str | None:
        line = home.line
        if line is None:
            if home.k < 0:
                home.k = self._compass(context, scene, views)
            if home.axis is not None and home.lines == 0:
                # Turn the short way onto the nearest of the goal's headings.
                share = max(1, round(len(views) / self._homing.line_share))
                offsets = [(home.axis - home.k + j * share) for j in range(-len(views), len(views))]
                nearest = min(offsets, key=lambda d: (abs(_signed(d, len(views))), d))
                self._queue = self._turn_to(home, (home.k + nearest) % len(views))
                if self._queue:
                    return self._queue.pop(0)
            else:
                home.k = self._facing(context, scene, views, home.k)
            line = home.line = _Line(best=self._distance(context, scene, views, home.k))
            if (
                self._homing.first_guess
                and home.back is not None
                and _looks_larger(scene, views[home.k])
                and self._ahead_grows(context, home)
            ):
                line.direction = -1
        if line.waiting:
            line.waiting = False
            return self._step(home, line.direction)
        distance = self._distance(context, scene, views, home.k)
        last = self._step(home, line.direction)
        blocked = last in context.idle
        if not blocked and distance < line.best - BETTER:
            line.best, line.moved_since_best, line.fails, line.improved = distance, 0, 0, True
            return last
        line.fails += 1
        line.moved_since_best += int(not blocked)
        if not line.improved and not line.reversed:
            # The very first step is worse (or blocked): go back and search the other way.
            self._queue = self._walk_back(home, line.moved_since_best)
            self._reverse(home, line)
            line.moved_since_best, line.fails, line.reversed, line.waiting = 0, 0, True, True
            return self._next(context, scene)
        if not blocked and line.fails < self._homing.patience:
            return last
        self._queue = self._walk_back(home, line.moved_since_best)
        home.line = None
        home.lines += 1
        if home.lines >= self._homing.lines:
            self._queue = []
            return self._end_try(context)
        share = max(1, round(len(views) / self._homing.line_share))
        extra = self._homing.shift_lattice and home.axis is None and home.lines % 2 == 1
        self._queue += self._turns(home, share + int(extra))
        return self._next(context, scene)

    def _ahead_grows(self, context: AgentContext, home: _Homing) -> bool:
        effect = context.roles.effects.get(home.ahead)
        return effect is not None and effect.growth > 0

    def _next(self, context: AgentContext, scene: Scene) -> str | None:
        return self._queue.pop(0) if self._queue else self.steer(context, scene)

    def _compass(self, context: AgentContext, scene: Scene, views: list[Scene]) -> int:
        x_span = context.scales.x_span
        return min(range(len(views)), key=lambda i: (compass_distance(scene, views[i], x_span), i))

    def _facing(self, context: AgentContext, scene: Scene, views: list[Scene], k: int) -> int:
        # After a turn the heading is known within one view.
        x_span = context.scales.x_span
        around = [(k + offset) % len(views) for offset in (0, -1, 1)]
        return min(around, key=lambda i: compass_distance(scene, views[i], x_span))

    def _distance(self, context: AgentContext, scene: Scene, views: list[Scene], k: int) -> float:
        # Slip turns the robot a little off the panorama's headings: the nearest of k's
        # neighbours is the view it faces.
        return min(
            view_distance(scene, views[(k + offset) % len(views)], context.scales)
            for offset in (-1, 0, 1)
        )

    def _matched_without_signal(
        self, context: AgentContext, scene: Scene, views: list[Scene]
    ) -> bool:
        if not self._arrivals:
            return False
        threshold = statistics.median(self._arrivals)
        return min(view_distance(scene, view, context.scales) for view in views) <= threshold

    def _step(self, home: _Homing, direction: int) -> str:
        if direction < 0 and home.back is not None:
            return home.back
        return home.ahead

    def _turn_to(self, home: _Homing, target: int) -> list[str]:
        """The turns from the view faced to ``target``, the short way (k follows)."""
        period = len(self._panoramas[home.place])
        return self._turns(home, _signed(target - home.k, period))

    def _turns(self, home: _Homing, turns: int) -> list[str]:
        """``turns`` turns the panorama's way (negative: the other way); k follows.

        With a turn of one way only, the other way is the rest of a full turn.
        """
        period = len(self._panoramas[home.place])
        turns = _signed(turns, period) if abs(turns) >= period else turns
        if turns == 0:
            return []
        want, other = (home.plus, home.minus) if turns > 0 else (home.minus, home.plus)
        if want is not None:
            home.k = (home.k + turns) % period
            return [want] * abs(turns)
        if other is None:
            return []
        rest = period - abs(turns)
        home.k = (home.k + turns) % period
        return [other] * rest

    def _walk_back(self, home: _Homing, steps: int) -> list[str]:
        """Actions that undo ``steps`` steps of the line and keep the heading."""
        if steps <= 0 or home.line is None:
            return []
        direction = home.line.direction
        if home.back is not None:
            return [self._step(home, -direction)] * steps
        # No step back (MiniGrid): turn around, walk, turn around again.
        half = max(1, round(len(self._panoramas[home.place]) / 2))
        return self._turns(home, half) + [home.ahead] * steps + self._turns(home, half)

    def _reverse(self, home: _Homing, line: _Line) -> None:
        if home.back is not None:
            line.direction = -line.direction
        else:
            # Turned around, the line is measured against the opposite view, from scratch.
            self._queue += self._turns(home, max(1, round(len(self._panoramas[home.place]) / 2)))
            line.best = float("inf")

    def _end_try(self, context: AgentContext) -> str | None:
        home = self._home
        assert home is not None
        home.tries += 1
        if home.tries >= self._homing.tries:
            if self._homing.give_up:
                # A failure of the place; a place failed ``place_patience`` times is given up
                # (the goal has moved). The sweep searches for the rest of the trial.
                self.memory.debit(home.place)
                self._pending = PlaceMiss(moved=self.memory.goal_moved)
            self._home, self._queue, self._given_up = None, [], True
            return None
        self._begin_try(context, home)
        actions = context.actions
        self._queue = [actions[int(self._rng.integers(len(actions)))] for _ in range(SHAKE)]
        return self._queue.pop(0)

    def check(self, context: AgentContext, after: Scene) -> PlaceMiss | None:
        """A homing given up; else, away from homing, ``places``' own check."""
        if self._pending is not None:
            miss, self._pending = self._pending, None
            return miss
        if self._home is not None or self._queue:
            return None
        return super().check(context, after)

    def load_state(self, state: Any, *, where: str, actions: Collection[str] | None = None) -> None:
        """Read the state back; a homing try must be on a place with a panorama."""
        super().load_state(state, where=where, actions=actions)
        if set(self._ways) != set(self._panoramas):
            raise ModelError(f"{where}.ways: expected a way for each panorama's place")
        if self._home is not None and self._home.place not in self._panoramas:
            raise ModelError(f"{where}.home.place: no panorama of that place")


@dataclass(init=False, repr=False, eq=False)
class _ShownPanoramaState(_PanoramaState):
    _goal: Scene | None = None
    """The shown goal of the trial under way."""
    _trial_actions: int = 0
    """Actions of the trial so far."""


class ShownPanorama(_ShownPanoramaState, PanoramaHoming):
    """The shown goal by homing on the panorama taken where it was last reached.

    Until a panorama is known it heads for the shown goal scene (the planner), for
    ``shown_patience`` actions of a trial, then gives no target and the explorer searches. With a
    panorama it homes from the first action, its lines along the shown goal's headings; the goal
    does not move, so it is never given up.
    """

    dwells_on_shown_goal = True
    """The runner lets the robot dwell on a reached shown goal (to take the panorama)."""

    Settings = ShownPanoramaSettings
    EXCLUDED = PanoramaHoming.EXCLUDED | {"_patience": "the shown_patience setting"}

    def __init__(self, settings: ShownPanoramaSettings, rng: np.random.Generator) -> None:
        super().__init__(settings, rng)
        self._patience = settings.shown_patience

    def begin_trial(self, goal: Scene | None) -> None:
        """Keep the shown goal; no homing under way."""
        super().begin_trial(goal)
        self._goal = goal
        self._trial_actions = 0

    def retarget(self, context: AgentContext) -> None:
        """Nothing to choose: the shown goal is the target."""

    def targets(self, context: AgentContext) -> list[Scene] | None:
        """The shown goal, until ``shown_patience`` actions of a trial without a panorama."""
        if self._goal is None:
            return None
        if not self._panoramas and self._trial_actions > self._patience:
            return None
        return [self._goal]

    def steer(self, context: AgentContext, scene: Scene) -> str | None:
        """Homing on the panorama, where there is one."""
        self._trial_actions += 1
        return super().steer(context, scene)

    def check(self, context: AgentContext, after: Scene) -> PlaceMiss | None:
        """Never a miss: the world judges arrival, and a shown goal does not move."""
        return None

    def _may_probe(self, context: AgentContext) -> bool:
        # The roles are learned first, in trial 1, so that later trials home from their start.
        return True

    def _axis(self, context: AgentContext, views: list[Scene]) -> int | None:
        if self._goal is None or not self._homing.goal_axes:
            return None
        goal, x_span = self._goal, context.scales.x_span
        return min(range(len(views)), key=lambda i: (compass_distance(goal, views[i], x_span), i))


def _signed(turns: int, period: int) -> int:
    """``turns`` as the short way round a full turn of ``period``: in (-period/2, period/2]."""
    turns %= period
    return turns - period if turns > period / 2 else turns


def _looks_larger(scene: Scene, view: Scene) -> bool:
    """Whether the blobs seen in both look larger now than in ``view`` (mean log size ratio)."""
    ratios = [
        math.log((have.size + 1.0) / (want.size + 1.0))
        for name, have in scene.items()
        if isinstance(have, Blob) and isinstance(want := view.get(name), Blob)
    ]
    return bool(ratios) and statistics.fmean(ratios) > 0
