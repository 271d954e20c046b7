"""The explorers the agent can use, by name: ``random``, runs and random actions.

Where there is nothing to head for, ``random`` runs and tumbles: it repeats one action for a
random run, cut short when it stops changing what the robot sees (it is blocked), which covers
ground a coin flip per step would not. With something to head for, it interjects a random action
now and then (so that learning goes on), takes a burst of them when asked, and notices being
stuck: no step closer to the goal for a while.
"""

from __future__ import annotations

import itertools
import statistics
from typing import TYPE_CHECKING, Any

import numpy as np

from sbl.agent.motion import below_reach, stalled, view_distance
from sbl.agent.parts import AgentContext
from sbl.agent.state_io import count, scene_from_json, state_object
from sbl.errors import ModelError
from sbl.percepts import Scene, Sensor
from sbl.planner import FeatureScales

if TYPE_CHECKING:
    from sbl.agent.config import AgentConfig

__all__ = ["RandomExplorer", "SweepExplorer"]


class RandomExplorer:
    """Run-and-tumble exploration, random actions and bursts, and a stuck detector."""

    def __init__(self, config: AgentConfig, rng: np.random.Generator) -> None:
        self._settings = config.explorer
        self._rng = rng
        self._burst = 0
        self._best_distance = float("inf")
        self._no_progress = 0
        self._run_action: str | None = None
        self._run_left = 0
        self._last_random: str | None = None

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

    def state(self) -> dict[str, Any]:
        """The burst, the progress measure and the run under way."""
        best = self._best_distance
        return {
            "burst": self._burst,
            "best_distance": None if best == float("inf") else best,
            "no_progress": self._no_progress,
            "run_action": self._run_action,
            "run_left": self._run_left,
            "last_random": self._last_random,
        }

    @classmethod
    def from_state(
        cls, state: Any, config: AgentConfig, rng: np.random.Generator, *, where: str
    ) -> RandomExplorer:
        """Rebuild an explorer saved with :meth:`state`."""
        raw = state_object(state, where)
        explorer = cls(config, rng)
        explorer._burst = count(raw.get("burst", 0), f"{where}.burst")
        best = raw.get("best_distance")
        if best is not None and (isinstance(best, bool) or not isinstance(best, int | float)):
            raise ModelError(f"{where}.best_distance: expected a number or null, got {best!r}")
        explorer._best_distance = float("inf") if best is None else float(best)
        explorer._no_progress = count(raw.get("no_progress", 0), f"{where}.no_progress")
        explorer._run_left = count(raw.get("run_left", 0), f"{where}.run_left")
        for name in ("run_action", "last_random"):
            value = raw.get(name)
            if value is not None and not isinstance(value, str):
                raise ModelError(f"{where}.{name}: expected an action name or null")
            setattr(explorer, f"_{name}", value)
        return explorer


class SweepExplorer(RandomExplorer):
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

    def __init__(self, config: AgentConfig, rng: np.random.Generator) -> None:
        super().__init__(config, rng)
        self._queue: list[str] = []
        self._rounds = 0
        self._scanned = 0
        self._side = 1
        self._aside: int | None = None
        self._lane_steps = 0
        self._ahead: str | None = None
        self._back: str | None = None
        self._scan_turn: str | None = None
        self._short_lanes = 0
        self._squared = False
        self._frozen_period: int | None = None
        self._frozen_turns: dict[str, str] = {}
        self._stalled: list[str] = []  # "turns" whose scan stalled: steps, not turns
        # Probes of the other turns against the scan's views (see _begin_probes).
        self._probe_views: list[Scene] = []
        self._probe_at = 0
        self._probe_way: int | None = None
        self._probes: list[str] = []
        self._probing: str | None = None
        self._units: dict[str, int] = {}
        self._square_to: int | None = None
        self._rescanned = False
        self._anchoring = 0  # scan turns taken to find the heading again after a probe lost it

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
        turns = (nearest - now) % period  # the scan's way
        way = roles.turns().get(turn)
        if way is None:
            return []
        if turns > period / 2:
            return self._turn(context, -way, period - turns, period)
        return self._turn(context, way, turns, period)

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
        self._probe_way = turns[turn]
        # The other way's first: it is what a U-turn needs; then the finest first.
        way = turns[turn]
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
        """Keep the turns the probes found (or scan again with a finer one); queue the squaring."""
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
        for want, key in ((1, str(way)), (-1, str(-way))):
            exact = [a for a, u in self._units.items() if u == want]
            if exact:
                self._frozen_turns[key] = exact[0]
            else:
                self._frozen_turns.pop(key, None)  # turned the other way round
        if self._square_to is not None:
            turns = (self._square_to - self._probe_at) % period
            self._queue = (
                self._turn(context, -way, period - turns, period)
                if turns > period / 2
                else self._turn(context, way, turns, period)
            )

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

    def _turn(self, context: AgentContext, way: int, turns: int, period: int) -> list[str]:
        if self._probe_way is not None and len(self._units) > 1 and not self._probes:
            # Probed turns: the fewest that add up to this many scan turns, whichever they are.
            return _fewest_turns(self._units, turns * way * self._probe_way, period)
        turn = self._frozen_turns.get(str(way))
        if turn is not None:
            return [turn] * turns
        other = self._frozen_turns.get(str(-way))
        return [] if other is None else [other] * ((period - turns) % period)

    def state(self) -> dict[str, Any]:
        """The random explorer's state and the sweep under way."""
        return super().state() | {
            "queue": list(self._queue),
            "rounds": self._rounds,
            "scanned": self._scanned,
            "side": self._side,
            "aside": self._aside,
            "lane_steps": self._lane_steps,
            "ahead": self._ahead,
            "back": self._back,
            "scan_turn": self._scan_turn,
            "short_lanes": self._short_lanes,
            "squared": self._squared,
            "frozen_period": self._frozen_period,
            "frozen_turns": dict(sorted(self._frozen_turns.items())),
            "stalled": list(self._stalled),
            "probe_views": [view.to_json() for view in self._probe_views],
            "probe_at": self._probe_at,
            "probe_way": self._probe_way,
            "probes": list(self._probes),
            "probing": self._probing,
            "units": dict(sorted(self._units.items())),
            "square_to": self._square_to,
            "rescanned": self._rescanned,
            "anchoring": self._anchoring,
        }

    @classmethod
    def from_state(
        cls, state: Any, config: AgentConfig, rng: np.random.Generator, *, where: str
    ) -> SweepExplorer:
        """Rebuild an explorer saved with :meth:`state`."""
        raw = state_object(state, where)
        base = RandomExplorer.from_state(raw, config, rng, where=where)
        explorer = cls(config, rng)
        for name in (
            "burst",
            "best_distance",
            "no_progress",
            "run_action",
            "run_left",
            "last_random",
        ):
            setattr(explorer, f"_{name}", getattr(base, f"_{name}"))
        queue = raw.get("queue", [])
        if not isinstance(queue, list) or not all(isinstance(a, str) for a in queue):
            raise ModelError(f"{where}.queue: expected a list of action names")
        explorer._queue = list(queue)
        stalls = raw.get("stalled", [])
        if not isinstance(stalls, list) or not all(isinstance(a, str) for a in stalls):
            raise ModelError(f"{where}.stalled: expected a list of action names")
        explorer._stalled = list(stalls)
        _probes_from_state(explorer, raw, where)
        explorer._rounds = count(raw.get("rounds", 0), f"{where}.rounds")
        explorer._scanned = count(raw.get("scanned", 0), f"{where}.scanned")
        explorer._lane_steps = count(raw.get("lane_steps", 0), f"{where}.lane_steps")
        side, aside = raw.get("side", 1), raw.get("aside")
        if side not in (1, -1) or aside not in (None, 1, -1):
            raise ModelError(f"{where}: side and aside: expected 1 or -1 (aside: or null)")
        explorer._side, explorer._aside = side, aside
        explorer._short_lanes = count(raw.get("short_lanes", 0), f"{where}.short_lanes")
        squared = raw.get("squared")
        if not isinstance(squared, bool):
            raise ModelError(f"{where}.squared: expected true or false")
        explorer._squared = squared
        period = raw.get("frozen_period")
        explorer._frozen_period = (
            None if period is None else count(period, f"{where}.frozen_period", least=1)
        )
        frozen = state_object(raw.get("frozen_turns"), f"{where}.frozen_turns")
        if not set(frozen) <= {"1", "-1"} or not all(isinstance(a, str) for a in frozen.values()):
            raise ModelError(f"{where}.frozen_turns: expected action names by way (1, -1)")
        explorer._frozen_turns = dict(frozen)
        for name in ("ahead", "back", "scan_turn"):
            value = raw.get(name)
            if value is not None and not isinstance(value, str):
                raise ModelError(f"{where}.{name}: expected an action name or null")
            setattr(explorer, f"_{name}", value)
        return explorer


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


def _probes_from_state(explorer: SweepExplorer, raw: dict[str, Any], where: str) -> None:
    views = raw.get("probe_views", [])
    if not isinstance(views, list):
        raise ModelError(f"{where}.probe_views: expected a list of scenes")
    explorer._probe_views = [
        scene_from_json(view, f"{where}.probe_views[{i}]") for i, view in enumerate(views)
    ]
    explorer._probe_at = count(raw.get("probe_at", 0), f"{where}.probe_at")
    way = raw.get("probe_way")
    if way not in (None, 1, -1):
        raise ModelError(f"{where}.probe_way: expected 1, -1 or null")
    explorer._probe_way = way
    probes, probing = raw.get("probes", []), raw.get("probing")
    if not isinstance(probes, list) or not all(isinstance(a, str) for a in probes):
        raise ModelError(f"{where}.probes: expected a list of action names")
    if probing is not None and not isinstance(probing, str):
        raise ModelError(f"{where}.probing: expected an action name or null")
    explorer._probes, explorer._probing = list(probes), probing
    units = state_object(raw.get("units", {}), f"{where}.units")
    if not all(isinstance(u, int) and not isinstance(u, bool) for u in units.values()):
        raise ModelError(f"{where}.units: expected whole numbers of turns by action")
    explorer._units = dict(units)
    square = raw.get("square_to")
    explorer._square_to = None if square is None else count(square, f"{where}.square_to")
    rescanned = raw.get("rescanned", False)
    if not isinstance(rescanned, bool):
        raise ModelError(f"{where}.rescanned: expected true or false")
    explorer._rescanned = rescanned
    explorer._anchoring = count(raw.get("anchoring", 0), f"{where}.anchoring")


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
