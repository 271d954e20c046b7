"""The explorers the agent can use, by name: ``random``, runs and random actions.

Where there is nothing to head for, ``random`` runs and tumbles: it repeats one action for a
random run, cut short when it stops changing what the robot sees (it is blocked), which covers
ground a coin flip per step would not. With something to head for, it interjects a random action
now and then (so that learning goes on), takes a burst of them when asked, and notices being
stuck: no step closer to the goal for a while.
"""

from __future__ import annotations

import math
import statistics
from dataclasses import dataclass, field

import numpy as np

from sbl.agent.motion import below_reach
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


class SweepExplorer(_SweepState, RandomExplorer):
    """A boustrophedon sweep: lanes wall to wall, one step apart, found by learned actions.

    It first learns what its actions do (each taken three times in a row, in random order, until
    a turn and a step are known: :class:`sbl.agent.motion.ActionRoles`), then scans a full turn to
    learn its period; a quarter turn is a quarter of it. It squares its lanes to the walls: after
    the scan it faces the view of the scan with the least clear reading of the sensor a step
    changes (the range: the nearest wall, faced squarely). Then it drives a lane until the step
    changes nothing (a wall) or ``lane`` steps, backs off one step (where there is a step back),
    turns a quarter, steps aside, turns a quarter the same way, and drives back; the side
    alternates. A blocked step aside (a corner) reverses the sweep. The sweep goes on where it was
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

    def explore(self, context: AgentContext) -> str:
        """The sweep's next action."""
        if self._queue:
            return self._queue.pop(0)
        roles = context.roles
        translations = roles.translations()
        turns = roles.turns()
        unknown = not all(roles.known(action) for action in context.actions)
        # Turns one way only, and more than a step and its inverse: a turn made facing a wall
        # passed for a step. Another round, before the sweep keeps its turns.
        doubtful = self._frozen_period is None and len(set(turns.values())) < 2 < len(translations)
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
                    if (turn := context.roles.finest_turn(way)) is not None
                }
        if period is None:
            if self._scanned >= self.SCAN:
                return super().explore(context)
            self._scanned += 1
            if self._scan_turn not in turns:
                self._scan_turn = roles.finest_turn()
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
                # A blocked step aside: a wall that way. Step aside the other way, face back
                # along the lane, and keep sweeping that way (the side no longer alternates once).
                self._queue = [*self._turn(context, -side, 2 * quarter, period), ahead]
                self._queue += self._turn(context, -side, quarter, period)
                self._side = side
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
        sensor = _repeating_sensor(views, period, context.scales)
        if sensor is None:
            return []
        # Readings at the sensor's reach say nothing; the least one seen is the nearest wall.
        readings = {}
        for i in range(now - period + 1, now + 1):
            reading = views[i].get(sensor)
            if isinstance(reading, Sensor) and below_reach(sensor, reading.value, context.scales):
                readings[i] = reading.value
        if not readings:
            return []
        nearest = min(readings, key=lambda i: (readings[i], i))
        turns = (nearest - now) % period  # the scan's way
        way = roles.turns().get(turn)
        if way is None:
            return []
        if turns > period / 2:
            return self._turn(context, -way, period - turns, period)
        return self._turn(context, way, turns, period)

    def _period(self, context: AgentContext) -> int | None:
        # Learned from at least three pairs of views a full turn apart (a scan of period + 3).
        for way in (1, -1):
            known = context.roles.full_turn_of(way)
            if known is not None and context.roles.evidence.get(known[0], 0) >= 3:
                return known[1]
        return None

    def _turn(self, context: AgentContext, way: int, turns: int, period: int) -> list[str]:
        turn = self._frozen_turns.get(str(way))
        if turn is not None:
            return [turn] * turns
        other = self._frozen_turns.get(str(-way))
        return [] if other is None else [other] * ((period - turns) % period)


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
