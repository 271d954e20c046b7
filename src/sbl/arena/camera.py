"""The onboard camera: a pinhole that ray-casts one ray per image column against the four walls.

Each column sees the wall its ray hits first; the wall band's top and bottom rows follow from the
perpendicular distance (no fish-eye), the wall height and the lens height, with the horizon at the
image's middle row. Below the band is floor, above it the dark background. Closer walls therefore
look taller and leave less floor; turning slides everything sideways; at a corner two walls share
the image.

The camera renders class labels (``0`` background, ``1``–``4`` the walls N, E, S, W, ``5`` the
floor) and an RGB image from them by the palette; perception reads the RGB image back.

Every step renders a frame, so the rendering is a handful of numpy calls on 2×W arrays (both
axes at once) and one ``np.repeat`` of each column's three runs of rows, with no per-pixel float
work; it is the plain per-pixel ray caster's output exactly (a test keeps them equal).

>>> from sbl.arena.config import ArenaConfig
>>> from sbl.arena.motion import Pose
>>> camera = Camera(ArenaConfig())
>>> image = camera.render(Pose(1.0, 1.0, 0.0))
>>> image.shape, image.dtype.name
((48, 64, 3), 'uint8')
"""

from __future__ import annotations

import itertools
import math

import numpy as np
from numpy.typing import NDArray

from sbl.arena.config import BACKGROUND_RGB, NAMED_COLOURS, ArenaConfig
from sbl.arena.motion import Pose

__all__ = ["BACKGROUND_CLASS", "FLOOR_CLASS", "Camera"]

BACKGROUND_CLASS = 0
FLOOR_CLASS = 5
# Class of the wall a ray hits, by which of the square's sides it is: N, E, S, W.
_NORTH, _EAST, _SOUTH, _WEST = 1, 2, 3, 4


class Camera:
    """Renders the view from a pose; everything that depends only on the config is precomputed.

    A camera reuses its scratch buffers from one rendering to the next: one camera per thread.
    """

    def __init__(self, config: ArenaConfig) -> None:
        camera = config.camera
        self.width, self.height = camera.width, camera.height
        self._size = config.arena.size
        self._focal = (camera.width / 2.0) / math.tan(math.radians(camera.fov_deg) / 2.0)
        columns = np.arange(camera.width, dtype=np.float64) + 0.5
        # Column 0 is the image's left edge, which looks to the robot's left (counter-clockwise).
        self._offsets = np.arctan((camera.width / 2.0 - columns) / self._focal)
        self._cos_offsets = np.cos(self._offsets)
        self._row_centres = np.arange(camera.height, dtype=np.float64) + 0.5
        self._horizon = camera.height / 2.0
        self._above_lens = config.arena.wall_height - camera.mount_height
        self._below_lens = camera.mount_height
        # What a band's top and bottom edges divide by the depth, negated for the top (the
        # product first, as in horizon - focal * above / depth), as a 2×1 column.
        self._edge_scales = np.array(
            [[-(self._focal * self._above_lens)], [self._focal * self._below_lens]]
        )
        # The wall a ray meets by its flags (runs towards +x, towards +y, meets a side wall)
        # read as the bits 4, 2 and 1 of an index.
        self._flag_weights = np.array([4, 2, 1], dtype=np.uint8)
        self._wall_of_flags = np.zeros(8, dtype=np.uint8)
        for towards_x, towards_y, side in itertools.product((0, 1), repeat=3):
            wall = (_EAST if towards_x else _WEST) if side else (_NORTH if towards_y else _SOUTH)
            self._wall_of_flags[4 * towards_x + 2 * towards_y + side] = wall
        # Buffers of one rendering: rays' directions, flags, the robot's position, band edges.
        self._direction = np.empty((2, camera.width))
        self._flags = np.empty((3, camera.width), dtype=bool)
        self._position = np.empty((2, 1))
        self._edges = np.empty((2, camera.width))
        # Each column's three runs of rows (background, wall, floor): their ends and labels.
        self._run_ends = np.zeros((camera.width, 4), dtype=np.intp)
        self._run_ends[:, 3] = camera.height
        self._run_lengths = np.empty((camera.width, 3), dtype=np.intp)
        self._run_labels = np.full((camera.width, 3), FLOOR_CLASS, dtype=np.uint8)
        self._run_labels[:, 0] = BACKGROUND_CLASS
        palette = [BACKGROUND_RGB, *(NAMED_COLOURS[c] for c in config.arena.walls)]
        palette.append(NAMED_COLOURS[config.arena.floor])
        self.palette: NDArray[np.uint8] = np.array(palette, dtype=np.uint8)
        # Each colour padded to 4 bytes, read as one uint32; viewed back as bytes it is the same
        # bytes again, whatever the machine's byte order.
        padded = np.zeros((len(palette), 4), dtype=np.uint8)
        padded[:, :3] = self.palette
        self._palette_words = padded.view(np.uint32).ravel()
        self.class_names: tuple[str, ...] = ("", *config.colour_names)
        """Percept name of each class label; the background (label 0) has none."""

    def render_labels(self, pose: Pose) -> NDArray[np.uint8]:
        """The class label of every pixel seen from ``pose`` (H×W, uint8, column-major)."""
        # Row 0 of each 2×W array is about x, row 1 about y; the rays' directions first.
        angles = pose.heading + self._offsets
        direction = self._direction
        np.cos(angles, out=direction[0])
        np.sin(angles, out=direction[1])
        # Rays never run exactly along an axis in practice; a tiny stand-in avoids dividing by 0.
        if np.abs(direction).min() < 1e-12:
            direction[np.abs(direction) < 1e-12] = 1e-12
        flags = self._flags
        ahead = np.greater(direction, 0.0, out=flags[:2])
        # Distance along each ray to the wall it runs towards, in x and in y: size - position
        # ahead, 0 - position behind (exactly -position), over the direction.
        self._position[0, 0], self._position[1, 0] = pose.x, pose.y
        to_wall = ahead * self._size
        to_wall -= self._position
        to_wall /= direction
        np.less(to_wall[0], to_wall[1], out=flags[2])
        flag_index = self._flag_weights @ flags.view(np.uint8)
        # (Array methods, not np.take and the like: those add a Python call each.)
        wall = self._wall_of_flags.take(flag_index, mode="wrap")  # indices 0-7: never wrap
        depth = np.minimum(to_wall[0], to_wall[1])
        depth *= self._cos_offsets
        np.maximum(depth, 1e-3, out=depth)
        # The band's top and bottom edges, in rows: horizon + (-top scale or bottom scale) / depth,
        # which is exactly horizon - top scale / depth and horizon + bottom scale / depth.
        edges = np.divide(self._edge_scales, depth, out=self._edges)
        edges += self._horizon
        # A row is background above the top edge, wall above the bottom edge, floor below it
        # (by its centre): each column is three runs, the first two as long as the number of
        # row centres above each edge.
        ends = self._run_ends
        ends[:, 1:3] = self._row_centres.searchsorted(edges).T
        np.subtract(ends[:, 1:], ends[:, :-1], out=self._run_lengths)
        self._run_labels[:, 1] = wall
        columns = self._run_labels.ravel().repeat(self._run_lengths.ravel())
        labels: NDArray[np.uint8] = columns.reshape(self.width, self.height).T
        return labels

    def colourise(self, labels: NDArray[np.uint8]) -> NDArray[np.uint8]:
        """The RGB image (H×W×3, uint8) of a label image.

        The image is a view of the first three bytes of each pixel of an H×W×4 array (one
        4-byte palette entry copied per pixel is faster than three bytes), so it is not
        C-contiguous; ``np.ascontiguousarray`` makes a compact copy.
        """
        pixels = self._palette_words.take(labels)
        image: NDArray[np.uint8] = pixels.view(np.uint8).reshape(*pixels.shape, 4)[..., :3]
        return image

    def render(self, pose: Pose) -> NDArray[np.uint8]:
        """The RGB image (H×W×3, uint8) seen from ``pose``."""
        return self.colourise(self.render_labels(pose))
