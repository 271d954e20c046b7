"""The ``panorama`` goal source: remember the hidden goal by a panorama, home on it by lines.

The Morris water maze of §IV.F, done by snapshot homing on the real views:

1. **Dwell as a panorama.** On the platform the robot turns the same way at every dwell action
   (the finest turning action it has learned, :mod:`sbl.agent.motion`); the arrival view and the
   views after it, in order, are the place's panorama. Its period (how many turns make a full
   turn) is the panorama's first clear return to its first view; a panorama without one is not
   used. The views are also the place's goal views, as for ``places``.
2. **Homing by line searches.** Facing panorama view k (the most alike of k-1, k, k+1), step
   while the uncapped view distance to view k shrinks; after ``homing_patience`` steps that come
   no closer, walk back to the best point; if the very first step is worse, go back and search
   the other way (a step back, or, with no such action, a turn-around). Then turn a quarter of
   the period (every second line one turn more, so the lattice of steps shifts), k follows the
   turn, next line. ``homing_lines`` lines are a try, ``homing_tries`` tries at most, two random
   actions between tries. The goal signal ends the trial wherever it comes.
3. **A moved platform noticed fast.** A try also ends when the view has matched the panorama as
   well as at past arrivals ``homing_hits`` times without the signal. After the last try the
   place has failed once, and the planner heads for its goal views for the rest of the trial;
   a place failed ``place_patience`` times is given up: when it was the only one, the goal has
   moved and the explorer searches.

Places without a panorama are left to the planner over their goal views (``places``' way).
"""

from __future__ import annotations

import statistics
from dataclasses import asdict, dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from sbl.agent.goal_sources import PlaceMiss, RememberedPlaces
from sbl.agent.motion import full_turn, view_distance
from sbl.agent.parts import AgentContext
from sbl.agent.state_io import scene_from_json, state_object
from sbl.errors import ModelError
from sbl.percepts import Scene

if TYPE_CHECKING:
    from sbl.agent.config import AgentConfig

__all__ = ["PanoramaHoming"]

#: A line step must come this much closer to the view to count as better.
BETTER = 1e-6
#: Arrival distances kept to judge what "as well as at past arrivals" means.
ARRIVALS_KEPT = 20
#: Random actions between two homing tries (a fresh lattice of lines).
SHAKE = 2


@dataclass
class _Line:
    direction: int = 1  # +1: the step ahead; -1: the step back
    best: float = 0.0
    moved_since_best: int = 0
    fails: int = 0
    improved: bool = False
    reversed: bool = False
    waiting: bool = True  # the first step of the line (or of its other half) is not taken yet


@dataclass
class _Homing:
    place: int
    k: int
    lines: int = 0
    tries: int = 0
    hits: int = 0
    ahead: str = ""
    back: str | None = None
    line: _Line | None = None


class PanoramaHoming(RememberedPlaces):
    """Hidden-goal memory by place, with a panorama per place and homing by line searches."""

    def __init__(self, config: AgentConfig, rng: np.random.Generator) -> None:
        super().__init__(config, rng)
        self._panoramas: dict[int, list[Scene]] = {}
        self._ways: dict[int, int] = {}
        self._recording: list[Scene] = []
        self._recording_turn: str | None = None
        self._dwell_step: str | None = None
        self._arrivals: list[float] = []
        self._home: _Homing | None = None
        self._queue: list[str] = []
        self._given_up = False
        self._pending: PlaceMiss | None = None

    def begin_trial(self, goal: Scene | None) -> None:
        """No homing under way; the last dwell's recording is over."""
        super().begin_trial(goal)
        self._recording, self._recording_turn, self._dwell_step = [], None, None
        self._home, self._queue, self._given_up, self._pending = None, [], False, None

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
        turn = self._recording_turn
        if period is None or place is None or turn is None:
            return
        way = context.roles.turns().get(turn)
        if way is None:
            return
        # The newest panorama of a place replaces the older: it was taken where the goal is now.
        self._panoramas[place] = list(self._recording[:period])
        self._ways[place] = way

    # -- homing ----------------------------------------------------------------------------

    def steer(self, context: AgentContext, scene: Scene) -> str | None:
        """The next action of a homing try, or None (no panorama to home on, or given up)."""
        if self._queue:
            return self._queue.pop(0)
        home = self._home
        if home is None:
            home = self._start(context, scene)
            if home is None:
                return None
        views = self._panoramas.get(home.place)
        if views is None:
            self._home = None
            return None
        if self._matched_without_signal(context, scene, views):
            home.hits += 1
            if home.hits >= self._settings.homing_hits:
                return self._end_try(context, scene)
        line = home.line
        if line is None:
            home.k = self._facing(context, scene, views, home.k)
            line = home.line = _Line(best=self._distance(context, scene, views, home.k))
        if line.waiting:
            line.waiting = False
            return self._step(home, line.direction)
        distance = self._distance(context, scene, views, home.k)
        moved = not any(a in context.idle for a in (home.ahead, home.back) if a is not None)
        if moved and distance < line.best - BETTER:
            line.best, line.moved_since_best, line.fails, line.improved = distance, 0, 0, True
            return self._step(home, line.direction)
        line.fails += 1
        line.moved_since_best += int(moved)
        if not line.improved and not line.reversed:
            # The very first step is worse: go back and search the other way.
            self._queue = self._walk_back(context, home, line.moved_since_best)
            self._reverse(context, home, line)
            line.moved_since_best, line.fails, line.reversed, line.waiting = 0, 0, True, True
            return self._next(context, scene)
        if line.fails < self._settings.homing_patience:
            return self._step(home, line.direction)
        self._queue = self._walk_back(context, home, line.moved_since_best)
        home.line = None
        home.lines += 1
        if home.lines >= self._settings.homing_lines:
            self._queue = []
            return self._end_try(context, scene)
        self._queue += self._quarter_turn(context, home, extra=home.lines % 2 == 1)
        return self._next(context, scene)

    def _next(self, context: AgentContext, scene: Scene) -> str | None:
        return self._queue.pop(0) if self._queue else self.steer(context, scene)

    def _start(self, context: AgentContext, scene: Scene) -> _Homing | None:
        if self._given_up:
            return None
        live = [place for place in self.memory.live_places() if place in self._panoramas]
        translations = context.roles.translations()
        if not live or not translations or not context.roles.turns():
            return None
        views = self._panoramas[live[0]]
        k = min(range(len(views)), key=lambda i: view_distance(scene, views[i], context.scales))
        back = translations[-1] if len(translations) > 1 else None
        self._home = _Homing(place=live[0], k=k, ahead=translations[0], back=back)
        return self._home

    def _facing(self, context: AgentContext, scene: Scene, views: list[Scene], k: int) -> int:
        # After a turn the heading is known within one view; after random actions (k < 0), not.
        around = (
            range(len(views)) if k < 0 else [(k + offset) % len(views) for offset in (0, -1, 1)]
        )
        return min(around, key=lambda i: view_distance(scene, views[i], context.scales))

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

    def _turns(self, context: AgentContext, home: _Homing, turns: int) -> list[str]:
        """``turns`` turns the panorama's way (k follows), or the other way's equivalent."""
        period = len(self._panoramas[home.place])
        way = self._ways[home.place]
        turn = context.roles.finest_turn(way)
        if turn is not None:
            home.k = (home.k + turns) % period
            return [turn] * turns
        other = context.roles.finest_turn(-way)
        if other is None:
            return []
        home.k = (home.k - turns) % period
        return [other] * turns

    def _half_turn(self, context: AgentContext, home: _Homing) -> list[str]:
        return self._turns(context, home, max(1, round(len(self._panoramas[home.place]) / 2)))

    def _quarter_turn(self, context: AgentContext, home: _Homing, *, extra: bool) -> list[str]:
        quarter = max(1, round(len(self._panoramas[home.place]) / 4))
        return self._turns(context, home, quarter + int(extra))

    def _walk_back(self, context: AgentContext, home: _Homing, steps: int) -> list[str]:
        """Actions that undo ``steps`` steps of the line and keep the heading."""
        if steps <= 0 or home.line is None:
            return []
        direction = home.line.direction
        if home.back is not None:
            return [self._step(home, -direction)] * steps
        # No step back (MiniGrid): turn around, walk, turn around again.
        return (
            self._half_turn(context, home) + [home.ahead] * steps + self._half_turn(context, home)
        )

    def _reverse(self, context: AgentContext, home: _Homing, line: _Line) -> None:
        if home.back is not None:
            line.direction = -line.direction
        else:
            # Turned around, the line is measured against the opposite view, from scratch.
            self._queue += self._half_turn(context, home)
            line.best = float("inf")

    def _end_try(self, context: AgentContext, scene: Scene) -> str | None:
        home = self._home
        assert home is not None
        home.tries += 1
        home.lines, home.hits, home.line, home.k = 0, 0, None, -1
        if home.tries >= self._settings.homing_tries:
            # A failure of the place; the planner heads for its views for the rest of the trial,
            # and a place failed ``place_patience`` times is given up (the goal has moved).
            self.memory.debit(home.place)
            self._pending = PlaceMiss(moved=self.memory.goal_moved)
            self._home, self._queue, self._given_up = None, [], True
            return None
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

    # -- state -----------------------------------------------------------------------------

    def state(self) -> dict[str, Any]:
        """The memory, the panoramas, the arrivals and the homing under way."""
        home = self._home
        return super().state() | {
            "panoramas": {
                str(place): {"way": self._ways[place], "views": [v.to_json() for v in views]}
                for place, views in sorted(self._panoramas.items())
            },
            "recording": [view.to_json() for view in self._recording],
            "recording_turn": self._recording_turn,
            "dwell_step": self._dwell_step,
            "arrivals": list(self._arrivals),
            "home": None
            if home is None
            else asdict(home) | {"line": None if home.line is None else _line_json(home.line)},
            "queue": list(self._queue),
            "given_up": self._given_up,
            "pending": None if self._pending is None else self._pending.moved,
        }

    @classmethod
    def from_state(
        cls, state: Any, config: AgentConfig, rng: np.random.Generator, *, where: str
    ) -> PanoramaHoming:
        """Rebuild a source saved with :meth:`state`."""
        raw = state_object(state, where)
        # The memory, dwell counts and target, read by the parent into a source of this class.
        source = super().from_state(raw, config, rng, where=where)
        assert isinstance(source, PanoramaHoming)
        try:
            for place, entry in state_object(raw.get("panoramas", {}), where).items():
                at = f"{where}.panoramas.{place}"
                views = entry["views"]
                source._panoramas[int(place)] = [
                    scene_from_json(v, f"{at}.views[{i}]") for i, v in enumerate(views)
                ]
                way = entry["way"]
                if way not in (1, -1):
                    raise ModelError(f"{at}.way: expected 1 or -1")
                source._ways[int(place)] = way
            source._recording = [
                scene_from_json(v, f"{where}.recording[{i}]")
                for i, v in enumerate(raw.get("recording", []))
            ]
            source._recording_turn = _name(raw.get("recording_turn"), f"{where}.recording_turn")
            source._dwell_step = _name(raw.get("dwell_step"), f"{where}.dwell_step")
            source._arrivals = [float(d) for d in raw.get("arrivals", [])]
            home = raw.get("home")
            if home is not None:
                line = home.get("line")
                if line is not None:
                    line = _Line(**(line | {"best": _finite(line["best"])}))
                source._home = _Homing(**(home | {"line": line}))
            queue = raw.get("queue", [])
            if not isinstance(queue, list) or not all(isinstance(a, str) for a in queue):
                raise ModelError(f"{where}.queue: expected a list of action names")
            source._queue = list(queue)
            source._given_up = bool(raw.get("given_up", False))
            pending = raw.get("pending")
            source._pending = None if pending is None else PlaceMiss(moved=bool(pending))
        except (KeyError, TypeError, ValueError, AttributeError) as exc:
            raise ModelError(f"{where}: malformed panorama state ({exc!r})") from None
        return source


def _line_json(line: _Line) -> dict[str, Any]:
    raw = asdict(line)
    raw["best"] = None if line.best == float("inf") else line.best  # JSON has no infinity
    return raw


def _finite(raw: Any) -> float:
    return float("inf") if raw is None else float(raw)


def _name(raw: Any, where: str) -> str | None:
    if raw is not None and not isinstance(raw, str):
        raise ModelError(f"{where}: expected an action name or null")
    return raw
