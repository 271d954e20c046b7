"""The overhead view: the arena, the platform, the robot and its trace (the paper's Fig. 7).

:func:`topdown_image` draws an RGB array with numpy alone (the environment's ``render``);
:func:`draw_arena` draws one or more traces and platforms on a matplotlib ``Axes`` (imported by
the caller, so this module never imports matplotlib).

>>> from sbl.arena.config import ArenaConfig
>>> from sbl.arena.motion import Pose
>>> topdown_image(ArenaConfig(), Pose(1.0, 1.0, 0.0), [(0.5, 0.5), (1.0, 1.0)], None).shape
(200, 200, 3)
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from typing import Any

import numpy as np
from numpy.typing import NDArray

from sbl.arena.config import NAMED_COLOURS, ArenaConfig
from sbl.arena.motion import Pose

__all__ = ["draw_arena", "topdown_image"]

_PLATFORM_RGB = (170, 170, 170)
_ROBOT_RGB = (20, 20, 20)
_TRACE_RGB = (90, 90, 230)

LINE_LENGTH = 100.0
"""Longest drawn line, in arena sides: a longer trace is drawn as lines of at most this length,
each starting where the last ended. Agg keeps a cell for every pixel a line's outline crosses
until the whole line is drawn, so a long run's trace as one line (20,000 points, thinned, each
some steps apart) took memory growing with the run: 28 MiB more at 40,000 steps than at 10,000,
137 MiB at 200,000. A trial of a few hundred actions is one line, as before."""


def _pieces(points: NDArray[np.float64], longest: float) -> list[NDArray[np.float64]]:
    # The trace cut where its length passes each multiple of ``longest``; a piece starts at the
    # point the one before ends at, so the line has no gap.
    lengths = np.hypot(*np.diff(points, axis=0).T)
    piece = np.floor(np.concatenate([[0.0], np.cumsum(lengths)]) / longest)
    cuts = (np.flatnonzero(np.diff(piece)) + 1).tolist()
    ends = [*cuts, len(points)]
    return [points[max(0, start - 1) : end] for start, end in zip([0, *cuts], ends, strict=True)]


def topdown_image(
    config: ArenaConfig,
    pose: Pose,
    trace: Sequence[tuple[float, float]],
    platform: tuple[float, float, float] | None,
    *,
    pixels: int = 200,
) -> NDArray[np.uint8]:
    """The arena from above as an RGB array (``pixels`` square; north up), walls in colour."""
    size = config.arena.size
    wall = max(2, pixels // 50)
    scale = (pixels - 2 * wall) / size
    image = np.empty((pixels, pixels, 3), dtype=np.uint8)
    image[:] = NAMED_COLOURS[config.arena.floor]
    north, east, south, west = (NAMED_COLOURS[c] for c in config.arena.walls)
    image[:wall, :] = north
    image[-wall:, :] = south
    image[:, :wall] = west
    image[:, -wall:] = east
    centres = np.arange(pixels, dtype=np.float64) + 0.5
    world_x = ((centres - wall) / scale)[None, :]
    world_y = (size - (centres - wall) / scale)[:, None]
    inside = (world_x >= 0) & (world_x <= size) & (world_y >= 0) & (world_y <= size)

    def disk(cx: float, cy: float, radius: float) -> NDArray[np.bool_]:
        mask: NDArray[np.bool_] = ((world_x - cx) ** 2 + (world_y - cy) ** 2 <= radius**2) & inside
        return mask

    if platform is not None:
        image[disk(*platform)] = _PLATFORM_RGB
    if len(trace) >= 2:
        points = np.asarray(trace, dtype=np.float64)
        # Sample each segment finely enough that the line has no gaps at this resolution.
        samples = []
        for (x0, y0), (x1, y1) in itertools.pairwise(points):
            count = max(2, int(math.hypot(x1 - x0, y1 - y0) * scale * 2) + 1)
            t = np.linspace(0.0, 1.0, count)
            samples.append(np.stack([x0 + t * (x1 - x0), y0 + t * (y1 - y0)], axis=1))
        line = np.concatenate(samples)
        cols = np.clip((line[:, 0] * scale + wall).astype(int), 0, pixels - 1)
        rows = np.clip(((size - line[:, 1]) * scale + wall).astype(int), 0, pixels - 1)
        image[rows, cols] = _TRACE_RGB
    image[disk(pose.x, pose.y, config.robot.radius)] = _ROBOT_RGB
    # A heading tick from the centre to the rim, in the floor colour so it shows on the body.
    t = np.linspace(0.0, config.robot.radius, max(2, int(config.robot.radius * scale) + 1))
    cols = np.clip(
        ((pose.x + t * math.cos(pose.heading)) * scale + wall).astype(int), 0, pixels - 1
    )
    rows = np.clip(
        ((size - (pose.y + t * math.sin(pose.heading))) * scale + wall).astype(int), 0, pixels - 1
    )
    image[rows, cols] = NAMED_COLOURS[config.arena.floor]
    return image


def _to_wall(x: float, y: float, angle: float, size: float) -> tuple[float, float]:
    """Where the ray from ``(x, y)`` along ``angle`` (radians) meets the square's walls.

    >>> _to_wall(1.0, 1.0, 0.0, 2.0)
    (2.0, 1.0)
    """
    dx, dy = math.cos(angle), math.sin(angle)
    reach = [
        (wall - start) / step
        for start, step in ((x, dx), (y, dy))
        if abs(step) > 1e-12
        for wall in (0.0, size)
        if (wall - start) / step > 0
    ]
    t = min(reach, default=0.0)
    return (x + t * dx, y + t * dy)


def draw_arena(
    ax: Any,
    config: ArenaConfig,
    traces: Sequence[Sequence[tuple[float, float]]] = (),
    platforms: Sequence[tuple[float, float, float]] = (),
    *,
    labels: Sequence[str] | None = None,
    homing: Sequence[Sequence[tuple[float, float, float, float]]] = (),
    panoramas: Sequence[tuple[float, float, float]] = (),
    goals: Sequence[tuple[float, float, float]] = (),
) -> None:
    """Draw the arena, its platform(s) and trace(s) on a matplotlib ``Axes``.

    With ``labels`` it is a picture to read on its own (``sbl run``'s ``trace.png``): axes in
    metres, and below the arena, never over it, a legend of the traces and of the marks (start,
    end, platform). Without, a bare panel for a grid of small ones (Fig. 7).

    Args:
        ax: a matplotlib ``Axes``.
        config: the arena (size, wall colours).
        traces: one list of ``(x, y)`` positions per trial; each starts with a circle and ends
            with a cross.
        platforms: ``(x, y, radius)`` disks, drawn dashed.
        labels: one legend label per trace.
        homing: per trace, the steps taken homing on a panorama, ``(x0, y0, x1, y1)``: drawn
            over the trace, dotted black, so that the homing's legs and lines show.
        panoramas: ``(x, y, heading)`` poses where a panorama was taken (a dwell on the goal):
            a star, and an arrow for the heading of its first view.
        goals: ``(x, y, heading)`` poses a visible goal is seen from: a teal diamond, and the
            camera's field of view from there (a wedge of ``camera.fov_deg``, to the walls) with
            an arrow along the heading, so that what the goal view shows can be read off.
    """
    from matplotlib.collections import LineCollection
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle, Patch

    size = config.arena.size
    ax.set_facecolor(np.array(NAMED_COLOURS[config.arena.floor]) / 255.0)
    north, east, south, west = (np.array(NAMED_COLOURS[c]) / 255.0 for c in config.arena.walls)
    for (xs, ys), colour in (
        (([0, size], [size, size]), north),
        (([size, size], [0, size]), east),
        (([0, size], [0, 0]), south),
        (([0, 0], [0, size]), west),
    ):
        ax.plot(xs, ys, color=colour, linewidth=6, solid_capstyle="butt")
    for x, y, radius in platforms:
        ax.add_patch(Circle((x, y), radius, fill=False, linestyle="--", color="0.35"))
    for index, trace in enumerate(traces):
        if not trace:
            continue
        points = np.asarray(trace, dtype=np.float64)
        label = labels[index] if labels is not None else None
        pieces = _pieces(points, LINE_LENGTH * size)
        (line,) = ax.plot(pieces[0][:, 0], pieces[0][:, 1], linewidth=1.2, label=label)
        for piece in pieces[1:]:
            ax.plot(piece[:, 0], piece[:, 1], linewidth=1.2, color=line.get_color())
        ax.plot(points[0, 0], points[0, 1], "o", color=line.get_color(), markersize=5)
        ax.plot(points[-1, 0], points[-1, 1], "x", color=line.get_color(), markersize=6)
    for steps in homing:
        # One collection a trial, not a line a step (each line an artist of a few kilobytes:
        # 20,000 steps took tens of megabytes); drawn the same, pixel for pixel.
        if steps:
            segments = [((x0, y0), (x1, y1)) for x0, y0, x1, y1 in steps]
            ax.add_collection(
                LineCollection(segments, colors="black", linewidths=0.9, linestyles=":")
            )
    arrow = 0.08 * size
    for x, y, heading in panoramas:
        ax.plot(x, y, "*", color="black", markersize=9)
        ax.annotate(
            "",
            xy=(x + arrow * np.cos(heading), y + arrow * np.sin(heading)),
            xytext=(x, y),
            arrowprops={"arrowstyle": "->", "color": "black", "linewidth": 1.0},
        )
    half = math.radians(config.camera.fov_deg) / 2
    for x, y, heading in goals:
        rays = np.linspace(heading - half, heading + half, 41)
        hits = np.array([_to_wall(x, y, float(angle), size) for angle in rays])
        ax.fill(
            [x, *hits[:, 0]], [y, *hits[:, 1]], color="teal", alpha=0.15, linewidth=0, zorder=0.5
        )
        ax.plot(x, y, "D", color="teal", markersize=7, markeredgecolor="black")
        ax.annotate(
            "",
            xy=(x + 1.5 * arrow * np.cos(heading), y + 1.5 * arrow * np.sin(heading)),
            xytext=(x, y),
            arrowprops={"arrowstyle": "-|>", "color": "teal", "linewidth": 1.6},
        )
    margin = 0.05 * size
    ax.set_xlim(-margin, size + margin)
    ax.set_ylim(-margin, size + margin)
    ax.set_aspect("equal")
    if labels is None:
        ax.set_xticks([])
        ax.set_yticks([])
        return
    ax.set_xlabel("x (m, west to east)")
    ax.set_ylabel("y (m, south to north)")
    marks: list[Any] = [
        Line2D([], [], marker="o", color="0.3", linestyle="none", markersize=5, label="start"),
        Line2D([], [], marker="x", color="0.3", linestyle="none", markersize=6, label="end"),
    ]
    if platforms:
        marks.append(
            Patch(fill=False, linestyle="--", edgecolor="0.35", label="platform (goal signal)")
        )
    if any(homing):
        marks.append(Line2D([], [], color="black", linestyle=":", label="homing steps"))
    if panoramas:
        marks.append(
            Line2D([], [], marker="*", color="black", linestyle="none", label="panorama (heading)")
        )
    if goals:
        marks.append(
            Line2D(
                [],
                [],
                marker="D",
                color="teal",
                markeredgecolor="black",
                linestyle="none",
                label="goal view: seen from, facing",
            )
        )
    handles, texts = ax.get_legend_handles_labels()
    ax.legend(
        handles=[*handles, *marks],
        labels=[*texts, *(str(mark.get_label()) for mark in marks)],
        loc="upper center",
        bbox_to_anchor=(0.5, -0.12),
        ncol=2,
        fontsize="small",
        frameon=False,
    )
