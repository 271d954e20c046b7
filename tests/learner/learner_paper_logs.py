"""Hand-built logs of the paper's worked examples (Figs. 3 and 4), shared by the tests.

A log is a list of :class:`~sbl.runlog.LogEntry`, replayed by :func:`sbl.learner.replay`.
"""

from __future__ import annotations

from sbl.percepts import Scene
from sbl.runlog import LogEntry


def scene(**percepts: tuple[float, float, float] | float) -> Scene:
    """``scene(Red=(size, x, y), range=0.8)``."""
    raw: dict[str, dict[str, float]] = {}
    for name, value in percepts.items():
        if isinstance(value, tuple):
            raw[name] = {"size": value[0], "x": value[1], "y": value[2]}
        else:
            raw[name] = {"value": value}
    return Scene.from_json(raw)


# Fig. 3: forward towards the red wall. (a) -> forward -> (b): Red grows and moves down, White
# shrinks and moves up, the range reading stays. A turn then loses the floor from view, and the
# second forward (Red not growing, White still absent) surprises F1.
FIG3 = [
    LogEntry(scene(Red=(1000, 32, 10), White=(1500, 32, 40), range=0.8), "forward"),
    LogEntry(scene(Red=(1300, 32, 14), White=(1200, 32, 36), range=0.8), "left"),
    LogEntry(scene(Red=(1300, 40, 14), range=0.8), "forward"),
    LogEntry(scene(Red=(1300, 40, 18), range=0.8)),
]

# Fig. 4: turning right. Step 1 makes F5 (White moves up); step 2 surprises it (White's y stays)
# and makes F5.1 / F5.2; step 3 (White moves up again) contradicts F5.2 on its first use.
FIG4 = [
    LogEntry(scene(White=(1500, 32, 40), Red=(800, 20, 12), range=0.8), "right"),
    LogEntry(scene(White=(1500, 32, 36), Red=(900, 20, 12), range=0.8), "right"),
    LogEntry(scene(White=(1500, 32, 36), Red=(1000, 20, 12), range=0.8), "right"),
    LogEntry(scene(White=(1500, 32, 32), Red=(1100, 20, 12), range=0.8)),
]


def log_lines(steps: list[LogEntry]) -> list[dict[str, object]]:
    """The steps as JSON-lines log objects."""
    return [entry.to_json() for entry in steps]


def synthetic_walk(seed: int, steps: int, sensors: int = 0) -> list[LogEntry]:
    """An arena-like random walk: four walls seen by heading, a floor, a range reading.

    Turning slides the visible walls sideways; going forward makes the wall ahead grow and the
    floor shrink. ``sensors`` extra random sensors read uniform [0, 1].
    """
    import numpy as np

    rng = np.random.default_rng(seed)
    heading, distance = 0.0, 1.0
    walls = ("Red", "Green", "Blue", "Yellow")
    actions = ("forward", "backward", "left", "right")
    out: list[LogEntry] = []
    for step in range(steps + 1):
        raw: dict[str, dict[str, float]] = {}
        for i, wall in enumerate(walls):
            offset = (heading - 90.0 * i + 180.0) % 360.0 - 180.0
            if abs(offset) < 40.0:
                size = round(600.0 / max(distance, 0.2) * (1 + 0.02 * rng.standard_normal()))
                x = round(32.0 + offset / 40.0 * 32.0 + rng.normal(0, 0.3), 1)
                raw[wall] = {"size": size, "x": x, "y": round(24.0 - size / 200.0, 1)}
        raw["White"] = {"size": round(800.0 * distance), "x": 32.0, "y": round(30 + distance * 4)}
        raw["range"] = {"value": round(min(distance, 0.8), 3)}
        for k in range(sensors):
            raw[f"rand{k + 1}"] = {"value": float(rng.random())}
        action = None if step == steps else actions[int(rng.integers(4))]
        out.append(LogEntry(Scene.from_json(raw), action))
        if action == "forward":
            distance = max(0.2, distance - 0.15 * (1 + 0.05 * rng.standard_normal()))
        elif action == "backward":
            distance = min(1.8, distance + 0.15)
        elif action == "left":
            heading = (heading - 30.0) % 360.0
        elif action == "right":
            heading = (heading + 30.0) % 360.0
    return out
