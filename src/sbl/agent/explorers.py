"""The explorers the agent can use, by name: ``random``, runs and random actions.

Where there is nothing to head for, ``random`` runs and tumbles: it repeats one action for a
random run, cut short when it stops changing what the robot sees (it is blocked), which covers
ground a coin flip per step would not. With something to head for, it interjects a random action
now and then (so that learning goes on), takes a burst of them when asked, and notices being
stuck: no step closer to the goal for a while.
"""

from __future__ import annotations

import itertools
import math
import statistics
from dataclasses import dataclass, field

import numpy as np

from sbl.agent.motion import below_reach, stalled, view_distance
from sbl.agent.parts import AgentContext, Explorer
from sbl.agent.settings import check_fields, count_field, rate_field
from sbl.agent.state_io import INFINITE, Action
from sbl.percepts import Scene, Sensor
from sbl.planner import FeatureScales

__all__ = ["RandomExplorer", "RandomSettings", "SweepExplorer", "SweepSettings"]


@dataclass(frozen=True, slots=True)
class RandomSettings:
    """The ``random`` explorer's settings: random actions, runs, and being stuck.

    Attributes:
        rate: Chance of a random action even when a plan exists, so that learning goes on.
        persistence: Chance that a random action repeats the previous random action.
        run: The longest run of one action while exploring with nothing to head for (each
            run's length is drawn from 1 to this; a run ends early when blocked). 1 is a coin
            flip per step.
        stuck_patience: Actions without getting closer to the goal before a random burst.
        stuck_burst: How many random actions that burst takes.
    """

    rate: float = rate_field(0.05)
    persistence: float = rate_field(0.0)
    run: int = count_field(1, 1)
    stuck_patience: int = count_field(8, 1)
    stuck_burst: int = count_field(2, 0)

    def __post_init__(self) -> None:
        check_fields(self, "explorer.random")


@dataclass(frozen=True, slots=True)
class SweepSettings(RandomSettings):
    """The ``sweep`` explorer's settings: the random explorer's, and its lanes.

    Attributes:
        lane: The longest lane, in steps (a lane ends at a wall).
    """

    lane: int = count_field(30, 1)

    def __post_init__(self) -> None:
        check_fields(self, "explorer.sweep")


@dataclass(init=False, repr=False, eq=False)
class _RandomState:
    _burst: int = 0
    """Random actions still to take."""
    _best_distance: float = field(default=math.inf, metadata=INFINITE)
    """The least distance to the targets since progress was last judged."""
    _no_progress: int = 0
    """Steps since it last came closer."""
    _run_action: Action | None = None
    """The action of the run under way."""
    _run_left: int = 0
    """Actions of the run still to take."""
    _last_random: Action | None = None
    """The last random action (``persistence`` repeats it)."""


class RandomExplorer(_RandomState, Explorer):
    """Run-and-tumble exploration, random actions and bursts, and a stuck detector."""

    Settings = RandomSettings

    def __init__(self, settings: RandomSettings, rng: np.random.Generator) -> None:
        super().__init__(settings, rng)
        self._settings = settings

    def begin_trial(self) -> None:
        """No burst, no progress measured yet; a run under way goes on."""
        self._burst = 0
        self._best_distance = float("inf")
        self._no_progress = 0

    def explore(self, context: AgentContext) -> str:
        """The run's action; a new run of random length when it is over."""
        actions = context.actions
        if self._run_left <= 0 or self._run_action is None:
            self._run_action = actions[int(self._rng.integers(len(actions)))]
            self._run_left = int(self._rng.integers(1, self._settings.run + 1))
        self._run_left -= 1
        return self._run_action

    def interject(self, context: AgentContext) -> str | None:
        """A random action during a burst, or with chance ``rate``; else None."""
        if self._burst > 0 or self._rng.random() < self._settings.rate:
            self._burst = max(0, self._burst - 1)
            return self._random_action(context)
        return None

    def fallback(self, context: AgentContext) -> str:
        """A random action."""
        return self._random_action(context)

    def _random_action(self, context: AgentContext) -> str:
        # Keeping a random action for a while covers ground a coin flip per step would not.
        persistence = self._settings.persistence
        if self._last_random is not None and persistence > 0 and self._rng.random() < persistence:
            return self._last_random
        actions = context.actions
        self._last_random = actions[int(self._rng.integers(len(actions)))]
        return self._last_random

    def burst(self, actions: int) -> None:
        """Take ``actions`` random actions next."""
        self._burst = actions

    def observe(self, action: str, changed: bool) -> None:
        """A run that stops changing anything is over."""
        if not changed and action == self._run_action:
            self._run_left = 0

    def progress(self, distance: float) -> bool:
        """True (and a burst next) after ``stuck_patience`` steps that came no closer."""
        if distance < self._best_distance - 1e-9:
            self._best_distance = distance
            self._no_progress = 0
            return False
        self._no_progress += 1
        if self._no_progress < self._settings.stuck_patience:
            return False
        self._no_progress = 0
        self._best_distance = float("inf")
        self._burst = self._settings.stuck_burst
        return True


@dataclass(init=False, repr=False, eq=False)
class _SweepState(_RandomState):
    _queue: list[Action] = field(default_factory=list)
    """Actions decided on and still to take."""
    _rounds: int = 0
    """Rounds of trying every action so far."""
    _scanned: int = 0
    """Turns spent scanning for the period."""
    _side: int = field(default=1, metadata={"choices": (1, -1)})
    """The way of the next step aside."""
    _aside: int | None = field(default=None, metadata={"choices": (1, -1)})
    """The way of the step aside under way, or None."""
    _lane_steps: int = 0
    """Steps of the lane under way."""
    _ahead: Action | None = None
    """The step along a lane."""
    _back: Action | None = None
    """Its inverse, if there is one."""
    _scan_turn: Action | None = None
    """The turn the scan takes."""
    _short_lanes: int = 0
    """Lanes in a row of at most one step."""
    _squared: bool = False
    """Whether the lanes were squared to the walls."""
    _frozen_period: int | None = field(default=None, metadata={"least": 1})
    """The full turn, in turns, kept for good once learned."""
    _frozen_turns: dict[str, Action] = field(default_factory=dict, metadata={"keys": ("1", "-1")})
    """The finest turn each way (``"1"``, ``"-1"``), kept with the period."""
    _stalled: list[Action] = field(default_factory=list)
    """"Turns" whose scan stalled: steps pressed against a wall, not turns."""
    _probe_views: list[Scene] = field(default_factory=list)
    """The scan's views of a full turn, the other turns are probed against."""
    _probe_at: int = 0
    """Which of them the robot faces."""
    _probe_way: int | None = field(default=None, metadata={"choices": (1, -1)})
    """The way the scan's turn turns, while or once the others are probed."""
    _probes: list[Action] = field(default_factory=list)
    """Turns still to probe."""
    _probing: Action | None = None
    """The turn just taken as a probe."""
    _units: dict[Action, int] = field(default_factory=dict, metadata={"values": {"least": None}})
    """Each probed turn in scan turns (signed: the scan's way is positive; 0: none matched)."""
    _square_to: int | None = None
    """The probe view to square the lanes to once the probes are over."""
    _rescanned: bool = False
    """Whether the scan was taken again with a finer turn than the first one's."""
    _anchoring: int = 0
    """Scan turns taken to find the heading again after a probe lost it."""


class SweepExplorer(_SweepState, RandomExplorer):
    """A boustrophedon sweep: lanes wall to wall, one step apart, found by learned actions.

    It first learns what its actions do (each taken three times in a row, in random order, until
    a turn and a step are known: :class:`sbl.agent.motion.ActionRoles`), then scans a full turn to
    learn its period; a quarter turn is a quarter of it. It squares its lanes to the walls: after
    the scan it faces the view of the scan with the least clear reading of the sensor a step
    changes (the range: the nearest wall, faced squarely). Then it drives a lane until the step
    changes nothing (a wall) or ``lane`` steps, backs off one step (where there is a step back),
    turns a quarter, steps aside, turns a quarter the same way, and drives back; the side
    alternates. A blocked step aside (the last lane, in a corner) turns it about to sweep again
    with lanes across the first ones. The sweep goes on where it was
    after the goal moved, so lanes already covered are not swept first again. With something to
    head for it is :class:`RandomExplorer`; where its actions cannot be learned it explores as
    that does.
    """

    Settings = SweepSettings
    _settings: SweepSettings

    #: Rounds of trying every action before the sweep gives up learning them.
    ROUNDS = 3
    #: Each action is tried this many times in a row in a round.
    RUN_OF_EACH = 3
    #: Most turns spent scanning for the period.
    SCAN = 40
    #: Lanes in a row of at most one step before the sweep shakes itself loose.
    SHORT_LANES = 3
    #: Random actions that shake it loose.
    SHAKE = 4
    #: Scan turns taken at most to find the heading again after a probe lost it.
    ANCHORING = 4

    def explore(self, context: AgentContext) -> str:
        """The sweep's next action."""
        if self._queue:
            return self._queue.pop(0)
        roles = context.roles
        translations = roles.translations()
        turns = roles.turns()
        unknown = not all(roles.known(action) for action in context.actions)
        # Turns one way only: a turn made facing a wall passed for a step, or a step toward a
        # wall at an angle for a turn. Or an action that changed nothing in some of its uses: a
        # step blocked by a wall, whose other uses slid the blobs sideways like a turn. Another
        # round, before the sweep keeps its turns.
        doubtful = self._frozen_period is None and (
            len(set(turns.values())) < 2
            or any(0 < effect.samples < self.RUN_OF_EACH for effect in roles.effects.values())
        )
        if not translations or not turns or ((unknown or doubtful) and self._rounds < self.ROUNDS):
            if self._rounds >= self.ROUNDS:
                return super().explore(context)
            self._rounds += 1
            order = self._rng.permutation(len(context.actions))
            # Runs of a few: a turn made facing a wall shifts nothing, the next ones do.
            self._queue = [context.actions[int(i)] for i in order for _ in range(self.RUN_OF_EACH)]
            return self._queue.pop(0)
        period = self._frozen_period
        if period is None:
            period = self._period(context)
            if period is not None:
                # Kept for good: a turn used facing walls (every U-turn) shifts little, and its
                # role and full turn, judged again, would come and go and the scan start over.
                self._frozen_period = period
                self._frozen_turns = {
                    str(way): turn
                    for way in (1, -1)
                    if (turn := context.roles.finest_turn(way, self._stalled)) is not None
                }
                self._begin_probes(context, period)
        if period is not None and (self._probes or self._probing is not None):
            probe = self._probe(context, period)
            if probe is not None:
                return probe
            if self._frozen_period is None:
                return self.explore(context)  # a finer turn found: scan with it
            if self._queue:
                return self._queue.pop(0)
        if period is None:
            if self._scanned >= self.SCAN:
                return super().explore(context)
            if (
                self._scanned
                and self._scan_turn is not None
                and self._scan_turn not in self._stalled
                and (
                    roles.run_action is None
                    or (
                        roles.run_action == self._scan_turn
                        and stalled(roles.run_views, context.scales)
                    )
                )
            ):
                # The scan's views stopped changing: its "turn" is a step pressed against a
                # wall (a step toward a wall at an angle slides the blobs like a turn).
                self._stalled.append(self._scan_turn)
            self._scanned += 1
            if self._scan_turn not in turns or self._scan_turn in self._stalled:
                self._scan_turn = roles.finest_turn(exclude=self._stalled)
            assert self._scan_turn is not None
            return self._scan_turn
        if not self._squared:
            self._squared = True
            self._queue = self._squaring(context, period)
            if self._queue:
                return self._queue.pop(0)
        # The step and its inverse are chosen once: their running averages wobble.
        if (
            self._ahead not in translations
            or (self._back is not None and self._back not in translations)
            or (self._back is None and len(translations) > 1)
        ):
            self._ahead = translations[0]
            self._back = translations[-1] if len(translations) > 1 else None
        ahead, back = self._ahead, self._back
        assert ahead is not None
        if self._short_lanes >= self.SHORT_LANES:
            # Lanes that end at once: caught in a corner. A random run gets out of it.
            self._short_lanes = 0
            self._queue = [
                context.actions[int(self._rng.integers(len(context.actions)))]
                for _ in range(self.SHAKE)
            ]
            return self._queue.pop(0)
        quarter = max(1, round(period / 4))
        if self._aside is not None:
            side = self._aside
            self._aside = None
            self._lane_steps = 0
            if ahead in context.idle:
                # A blocked step aside: the lanes have reached a wall, in a corner. Turn about
                # and sweep again across the lanes swept: the first lane along the wall, crossing
                # the arena, the next ones away from the corner. Lanes across the first ones
                # cover what their drift left out, and a sweep begun mid-arena reaches the other
                # half at once.
                self._queue = self._turn(context, -side, 2 * quarter, period)
                self._side = -side
            else:
                self._queue = self._turn(context, side, quarter, period)
                self._side = -side
            return self._queue.pop(0) if self._queue else ahead
        if ahead in context.idle or self._lane_steps >= self._settings.lane:
            self._short_lanes = self._short_lanes + 1 if self._lane_steps <= 1 else 0
            side = self._side
            self._queue = ([back] if back is not None else []) + self._turn(
                context, side, quarter, period
            )
            self._queue.append(ahead)
            self._aside = side
            return self._queue.pop(0)
        self._lane_steps += 1
        return ahead

    def _squaring(self, context: AgentContext, period: int) -> list[str]:
        """The turns from where the scan ended to its view nearest a wall, or none."""
        roles = context.roles
        views = roles.run_views
        turn = self._scan_turn
        if roles.run_action != turn or turn is None or len(views) <= period:
            return []
        now = len(views) - 1
        nearest = self._nearest_wall(context, views, period)
        if nearest is None:
            return []
        way = roles.turns().get(turn)
        if way is None:
            return []
        return self._turn_by(context, way, (nearest - now) % period, period)

    def _begin_probes(self, context: AgentContext, period: int) -> None:
        """Where turns of two sizes are known, try each other turn once against the scan.

        Sizes judged from blob shifts are not to be trusted (a turn of the field of view's
        width keeps no blob in sight to shift): each other turn's view is matched against the
        scan's views of a full turn, which says how many scan turns it makes, and which way.
        """
        roles = context.roles
        turn, turns = self._scan_turn, roles.turns()
        others = [a for a in turns if a != turn and a not in self._stalled]
        if (
            turn is None
            or turn not in turns
            or roles.run_action != turn
            or len(roles.run_views) < period
            or len(others) < 2
        ):
            return
        self._probe_views = list(roles.run_views[-period:])
        self._probe_at = period - 1
        self._probe_way = way = turns[turn]
        # The other way's first: it is what a U-turn needs; then the finest first.
        self._probes = sorted(others, key=lambda a: (turns[a] == way, roles.effects[a].size, a))
        self._units = {turn: 1}
        # The squaring is taken from the scan's views, and done once the probes are over.
        nearest = self._nearest_wall(context, roles.run_views, period)
        self._square_to = None if nearest is None else nearest - (len(roles.run_views) - period)
        self._squared = True

    def _probe(self, context: AgentContext, period: int) -> str | None:
        """The next probe, or None once they are over (the turns kept, the squaring queued).

        A probe whose view matches none of the scan's (a wall seen close up looks alike from
        many headings, or the turn changed nothing) loses the heading: scan turns are taken
        until a view matches again, a few at most.
        """
        tried, self._probing = self._probing, None
        if tried is not None:
            at = self._match(context, tried, period)
            if self._anchoring:
                if at is not None:
                    self._probe_at, self._anchoring = at, 0
                elif self._anchoring >= self.ANCHORING:
                    self._probes, self._anchoring = [], 0  # lost for good: keep what is known
                else:
                    self._anchoring += 1
            elif at is not None:
                units = (at - self._probe_at) % period
                self._units[tried] = units - period if units > period / 2 else units
                self._probe_at = at
            else:
                self._units[tried] = 0  # not a whole number of scan turns, or not seen
                self._anchoring = 1
        if self._anchoring and self._probes:
            self._probing = self._scan_turn
            return self._probing
        if self._probes:
            self._probing = self._probes.pop(0)
            return self._probing
        self._end_probes(context, period)
        return None

    def _match(self, context: AgentContext, tried: str, period: int) -> int | None:
        """Which of the scan's views the view after ``tried`` is, or None."""
        roles, views = context.roles, self._probe_views
        if roles.run_action != tried or len(roles.run_views) < 2:
            return None  # it changed nothing (facing a wall), or something came between
        after = roles.run_views[-1]
        distances = [view_distance(after, view, context.scales) for view in views]
        best = min(range(period), key=lambda i: (distances[i], i))
        typical = statistics.median(
            view_distance(b, a, context.scales) for a, b in itertools.pairwise(views)
        )
        return best if distances[best] < MATCH_SHARE * typical else None

    def _end_probes(self, context: AgentContext, period: int) -> None:
        """Queue the squaring (or scan again with a finer turn); the probed turns make U-turns.

        From here on :meth:`_turn` takes the fewest probed turns, never the frozen ones.
        """
        way = self._probe_way
        assert way is not None
        finer = [
            a for a, u in self._units.items() if u == 0 and context.roles.turns().get(a) == way
        ]
        if finer and period % 4 and not self._rescanned:
            # The scan turn is not the finest of its way, and a quarter of it is no whole
            # number of turns: scan again with the finer one.
            self._rescanned = True
            self._frozen_period, self._frozen_turns, self._squared = None, {}, False
            self._scan_turn, self._scanned = finer[0], 0
            return
        if self._square_to is not None:
            turns = (self._square_to - self._probe_at) % period
            self._queue = self._turn_by(context, way, turns, period)

    @staticmethod
    def _nearest_wall(context: AgentContext, views: list[Scene], period: int) -> int | None:
        """The index of the last full turn's view with the least clear range reading, or None."""
        sensor = _repeating_sensor(views, period, context.scales)
        if sensor is None:
            return None
        # Readings at the sensor's reach say nothing; the least one seen is the nearest wall.
        readings = {}
        for i in range(len(views) - period, len(views)):
            reading = views[i].get(sensor)
            if isinstance(reading, Sensor) and below_reach(sensor, reading.value, context.scales):
                readings[i] = reading.value
        if not readings:
            return None
        return min(readings, key=lambda i: (readings[i], i))

    def _period(self, context: AgentContext) -> int | None:
        # Learned from at least three pairs of views a full turn apart (a scan of period + 3).
        if self._rescanned:
            turn = self._scan_turn  # a finer turn than the first scan's: its own period only
            if turn is not None and context.roles.evidence.get(turn, 0) >= 3:
                return context.roles.period(turn)
            return None
        for way in (1, -1):
            known = context.roles.full_turn_of(way)
            if known is not None and context.roles.evidence.get(known[0], 0) >= 3:
                return known[1]
        return None

    def _turn_by(self, context: AgentContext, way: int, turns: int, period: int) -> list[str]:
        """``turns`` turns ``way``, or the rest of a full turn the other way where that is less."""
        if turns > period / 2:
            return self._turn(context, -way, period - turns, period)
        return self._turn(context, way, turns, period)

    def _turn(self, context: AgentContext, way: int, turns: int, period: int) -> list[str]:
        if self._probe_way is not None and len(self._units) > 1 and not self._probes:
            # Probed turns: the fewest that add up to this many scan turns, whichever they are.
            return _fewest_turns(self._units, turns * way * self._probe_way, period)
        turn = self._frozen_turns.get(str(way))
        if turn is not None:
            return [turn] * turns
        other = self._frozen_turns.get(str(-way))
        return [] if other is None else [other] * ((period - turns) % period)


def _fewest_turns(units: dict[str, int], wanted: int, period: int) -> list[str]:
    """The fewest actions of ``units`` (scan turns each, signed) that turn ``wanted`` of them.

    A breadth-first search over headings, a full turn being ``period`` scan turns; none if no
    sum of them gets there.
    """
    moves = sorted((u, a) for a, u in units.items() if u % period)
    target = wanted % period
    paths: dict[int, list[str]] = {0: []}
    frontier = [0]
    while frontier and target not in paths:
        reached = []
        for heading in frontier:
            for u, action in moves:
                nxt = (heading + u) % period
                if nxt not in paths:
                    paths[nxt] = [*paths[heading], action]
                    reached.append(nxt)
        frontier = reached
    return paths.get(target, [])


#: A probe's view is one of the scan's when it is this close to it, as a share of the scan's
#: median change from one turn to the next.
MATCH_SHARE = 0.5

#: A sensor reads the same a full turn on within this share of its span (a range, not noise).
REPEATS = 0.1


def _repeating_sensor(views: list[Scene], period: int, scales: FeatureScales) -> str | None:
    """The scalar sensor of a scan whose readings come back a full turn on and vary, or None.

    A range sensor reads the same facing the same way; a random sensor does not, and a constant
    one does not vary: only the range tells where the walls are.
    """
    best: tuple[float, str] | None = None
    names = sorted({n for view in views for n, p in view.items() if isinstance(p, Sensor)})
    for name in names:
        values = [p.value if isinstance(p := view.get(name), Sensor) else None for view in views]
        pairs = [
            abs(a - b)
            for a, b in zip(values, values[period:], strict=False)
            if a is not None and b is not None
        ]
        seen = [v for v in values if v is not None]
        if not pairs or len(seen) < 2:
            continue
        span = scales.value_span(name)
        repeat = statistics.fmean(pairs) / span
        varies = (max(seen) - min(seen)) / span > 3 * repeat + 1e-9
        if repeat < REPEATS and varies and (best is None or repeat < best[0]):
            best = (repeat, name)
    return None if best is None else best[1]
