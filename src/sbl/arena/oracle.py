"""The oracle: fewest actions from a pose to the platform in the noise-free arena.

A breadth-first search over the poses the actions reach without slip, all poses of one depth at a
time as numpy arrays. Poses are deduplicated on a fine grid (``grid_m`` metres, ``grid_deg``
degrees): two poses in one cell count as one, the first one found stays. The goal region is every
centre within ``radius`` of ``goal_xy``, the same test the environment's platform uses.

Memory is bounded for every arena a config allows. The cells seen are one bit each,
``(⌈size / grid_m⌉ + 2)² × 360 / grid_deg`` bits: 3.7 MB for the default 2 m arena, 90 MB for
the largest (:data:`~sbl.arena.config.MAX_ARENA_SIZE`, 10 m); a finer grid of more than
:data:`MAX_GRID_CELLS` cells is refused. A search that would hold more than
:data:`MAX_SEARCH_POSES` poses gives up: a search stays under 1 GB (0.72 GB measured at the
cap, all eight actions in a 10 m arena; the default task's longest takes 50 MB).

>>> from sbl.arena.config import ArenaConfig
>>> config = ArenaConfig()
>>> shortest_actions(config, (0.5, 1.0, 0.0), (1.1, 1.0), 0.05)
['forward', 'forward', 'forward']
>>> shortest_actions(config, (1.0, 1.0, 0.0), (1.0, 1.0), 0.1)
[]
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from typing import Final

import numpy as np
from numpy.typing import NDArray

from sbl.arena.config import ArenaConfig
from sbl.arena.motion import action_motion, apply_motion_many
from sbl.errors import ConfigError

__all__ = [
    "MAX_GRID_CELLS",
    "MAX_SEARCH_POSES",
    "arena_oracle",
    "next_action",
    "shortest_actions",
    "shortest_length",
]

DEFAULT_MAX_DEPTH = 60
MAX_GRID_CELLS: Final = 1_000_000_000
"""Most cells of the search's deduplication grid: its bit set is at most 125 MB."""
MAX_SEARCH_POSES: Final = 8_000_000
"""Most poses a search holds: the ones kept so far plus the next depth's candidates.

A search that would hold more gives up (``None``), as one beyond ``max_depth`` does. The
default task's longest search (2 m arena, 30° turns, 60 actions deep) holds 0.4 million.
"""


def shortest_actions(
    config: ArenaConfig,
    start_pose: Sequence[float],
    goal_xy: Sequence[float],
    radius: float,
    *,
    max_depth: int = DEFAULT_MAX_DEPTH,
    actions: Sequence[str] | None = None,
    grid_m: float = 0.01,
    grid_deg: float = 0.5,
) -> list[str] | None:
    """The action names of a shortest noise-free path into the goal disk, or ``None``.

    Args:
        config: the arena; its ``actions`` are the ones searched unless ``actions`` is given.
        start_pose: ``(x, y, heading_rad)``.
        goal_xy: the goal disk's centre (the platform's).
        radius: the goal disk's radius.
        max_depth: give up (``None``) beyond this many actions.
        actions: the action names to search, in tie-breaking order.
        grid_m: the position cell size for deduplication, metres.
        grid_deg: the heading cell size for deduplication, degrees.

    Returns:
        ``[]`` when the start is in the goal already, ``None`` when no path of at most
        ``max_depth`` actions exists (or none was found among :data:`MAX_SEARCH_POSES` poses).

    Raises:
        ConfigError: the grid is not positive, or has more than :data:`MAX_GRID_CELLS` cells.
    """
    names = tuple(config.actions if actions is None else actions)
    motions = [action_motion(name, config) for name in names]
    x0, y0, heading0 = (float(v) for v in start_pose)
    gx, gy = (float(v) for v in goal_xy)
    r2 = float(radius) ** 2
    if (x0 - gx) ** 2 + (y0 - gy) ** 2 <= r2:
        return []
    low, high = config.robot.radius, config.arena.size - config.robot.radius
    # The body keeps the centre off the walls; a goal beyond that band is never reached.
    if (min(high, max(low, gx)) - gx) ** 2 + (min(high, max(low, gy)) - gy) ** 2 > r2:
        return None
    if not (grid_m > 0 and grid_deg > 0 and math.isfinite(grid_m) and math.isfinite(grid_deg)):
        raise ConfigError(f"oracle: the grid must be positive, got {grid_m} m and {grid_deg}°")
    cells = math.ceil(config.arena.size / grid_m) + 2
    headings = max(1, round(360.0 / grid_deg))
    total = cells * cells * headings
    if total > MAX_GRID_CELLS:
        raise ConfigError(
            f"oracle: a grid of {grid_m} m and {grid_deg}° over a {config.arena.size:g} m arena "
            f"has {total:,} cells (at most {MAX_GRID_CELLS:,})"
        )
    # One bit a cell, bit (key & 7) of byte (key >> 3).
    visited = np.zeros((total + 7) // 8, dtype=np.uint8)

    def seen(k: NDArray[np.int64]) -> NDArray[np.bool_]:
        bits: NDArray[np.bool_] = (visited[k >> 3] >> (k & 7).astype(np.uint8)) & 1 != 0
        return bits

    def mark(k: NDArray[np.int64]) -> None:
        # k is sorted and without repeats: the bits of one byte are next to each other.
        byte = k >> 3
        bit = np.left_shift(np.uint8(1), (k & 7).astype(np.uint8))
        starts = np.flatnonzero(np.concatenate(([True], byte[1:] != byte[:-1])))
        visited[byte[starts]] |= np.bitwise_or.reduceat(bit, starts)

    def keys(
        x: NDArray[np.float64], y: NDArray[np.float64], h: NDArray[np.float64]
    ) -> NDArray[np.int64]:
        ix = np.rint(x / grid_m).astype(np.int64)
        iy = np.rint(y / grid_m).astype(np.int64)
        ih = np.rint(np.degrees(h) / grid_deg).astype(np.int64) % headings
        result: NDArray[np.int64] = (ix * cells + iy) * headings + ih
        return result

    fx = np.array([x0])
    fy = np.array([y0])
    fh = np.array([heading0 % (2 * math.pi)])
    mark(keys(fx, fy, fh))
    layers: list[tuple[NDArray[np.intp], NDArray[np.intp]]] = []
    kept = 1
    for _ in range(max_depth):
        n = fx.size
        if kept + n * len(motions) > MAX_SEARCH_POSES:
            return None
        moved = [apply_motion_many(fx, fy, fh, motion, config) for motion in motions]
        nx = np.concatenate([m[0] for m in moved])
        ny = np.concatenate([m[1] for m in moved])
        nh = np.concatenate([m[2] for m in moved])
        parents = np.tile(np.arange(n), len(motions))
        action_index = np.repeat(np.arange(len(motions)), n)
        new_keys = keys(nx, ny, nh)
        fresh = np.flatnonzero(~seen(new_keys))
        unseen, first = np.unique(new_keys[fresh], return_index=True)
        # Keep generation order (frontier order, then action order): ties break the same way
        # every time, whatever the grid.
        keep = np.sort(fresh[first])
        if keep.size == 0:
            return None
        mark(unseen)
        kept += keep.size
        fx, fy, fh = nx[keep], ny[keep], nh[keep]
        layers.append((parents[keep], action_index[keep]))
        hits = np.flatnonzero((fx - gx) ** 2 + (fy - gy) ** 2 <= r2)
        if hits.size:
            path: list[str] = []
            node = int(hits[0])
            for parent, action in reversed(layers):
                path.append(names[int(action[node])])
                node = int(parent[node])
            return path[::-1]
    return None


def shortest_length(
    config: ArenaConfig,
    start_pose: Sequence[float],
    goal_xy: Sequence[float],
    radius: float,
    *,
    max_depth: int = DEFAULT_MAX_DEPTH,
) -> int | None:
    """The number of actions of :func:`shortest_actions`, or ``None`` when unreachable."""
    path = shortest_actions(config, start_pose, goal_xy, radius, max_depth=max_depth)
    return None if path is None else len(path)


def next_action(
    config: ArenaConfig,
    pose: Sequence[float],
    goal_xy: Sequence[float],
    radius: float,
    *,
    max_depth: int = DEFAULT_MAX_DEPTH,
) -> str | None:
    """The oracle policy: the first action of a shortest path from ``pose`` (replan each step).

    Returns ``None`` when ``pose`` is in the goal already or the goal is unreachable.
    """
    path = shortest_actions(config, pose, goal_xy, radius, max_depth=max_depth)
    return path[0] if path else None


def arena_oracle(
    config: ArenaConfig,
) -> Callable[[tuple[float, float, float], tuple[float, float]], int | None]:
    """The shortest-path length as the runner's ``oracle=`` takes it: ``(start, platform_xy)``.

    The platform's radius is the config's (:attr:`ArenaConfig.platform_radius`).
    """
    radius = config.platform_radius

    def oracle(start: tuple[float, float, float], platform: tuple[float, float]) -> int | None:
        return shortest_length(config, start, platform, radius)

    return oracle
