"""The explorers the agent can use, by name: ``random``, runs and random actions.

Where there is nothing to head for, ``random`` runs and tumbles: it repeats one action for a
random run, cut short when it stops changing what the robot sees (it is blocked), which covers
ground a coin flip per step would not. With something to head for, it interjects a random action
now and then (so that learning goes on), takes a burst of them when asked, and notices being
stuck: no step closer to the goal for a while.
"""

from __future__ import annotations

import statistics
from typing import TYPE_CHECKING, Any

import numpy as np

from sbl.agent.motion import below_reach, stalled
from sbl.agent.parts import AgentContext
from sbl.agent.state_io import count, state_object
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
    alternates. A blocked step aside (the last lane, at a wall) turns it about to cross the swept
    lanes to the far wall and sweep from there. The sweep goes on where it was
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
        self._crossing = False  # driving across the swept lanes to the far wall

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
                # A blocked step aside: the lanes have reached a wall. Turn about and cross the
                # lanes swept to the far wall, and sweep from there: a sweep begun mid-arena
                # covers the other half next, not the swept one again.
                self._queue = self._turn(context, -side, 2 * quarter, period)
                self._crossing = True
            else:
                self._queue = self._turn(context, side, quarter, period)
                self._side = -side
            return self._queue.pop(0) if self._queue else ahead
        if self._crossing and (ahead in context.idle or self._lane_steps >= self._settings.lane):
            # Across at the far wall: back off, face along a lane, and sweep with asides away
            # from this wall (two quarters the same way from facing it).
            self._crossing = False
            self._lane_steps = 0
            self._side = -self._side
            self._queue = ([back] if back is not None else []) + self._turn(
                context, self._side, quarter, period
            )
            return self._queue.pop(0) if self._queue else ahead
        if self._crossing:
            self._lane_steps += 1
            return ahead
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
            "crossing": self._crossing,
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
        crossing = raw.get("crossing", False)
        if not isinstance(crossing, bool):
            raise ModelError(f"{where}.crossing: expected true or false")
        explorer._crossing = crossing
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
