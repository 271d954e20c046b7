"""The onboard camera: a pinhole that ray-casts one ray per image column against the four walls.

Each column sees the wall its ray hits first; the wall band's top and bottom rows follow from the
perpendicular distance (no fish-eye), the wall height and the lens height, with the horizon at the
image's middle row. Below the band is floor, above it the dark background. Closer walls therefore
look taller and leave less floor; turning slides everything sideways; at a corner two walls share
the image.

The camera renders class labels (``0`` background, ``1``–``4`` the walls N, E, S, W, ``5`` the
floor) and an RGB image from them by the palette; perception reads the RGB image back.

>>> from sbl.arena.config import ArenaConfig
>>> from sbl.arena.world import Pose
>>> camera = Camera(ArenaConfig())
>>> image = camera.render(Pose(1.0, 1.0, 0.0))
>>> image.shape, image.dtype.name
((48, 64, 3), 'uint8')
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from sbl.arena.config import BACKGROUND_RGB, NAMED_COLOURS, ArenaConfig
from sbl.arena.world import Pose

__all__ = ["BACKGROUND_CLASS", "FLOOR_CLASS", "Camera"]

BACKGROUND_CLASS = 0
FLOOR_CLASS = 5
# Class of the wall a ray hits, by which of the square's sides it is: N, E, S, W.
_NORTH, _EAST, _SOUTH, _WEST = 1, 2, 3, 4


class Camera:
    """Renders the view from a pose; everything that depends only on the config is precomputed."""

    def __init__(self, config: ArenaConfig) -> None:
        camera = config.camera
        self.width, self.height = camera.width, camera.height
        self._size = config.arena.size
        self._focal = (camera.width / 2.0) / math.tan(math.radians(camera.fov_deg) / 2.0)
        columns = np.arange(camera.width, dtype=np.float64) + 0.5
        # Column 0 is the image's left edge, which looks to the robot's left (counter-clockwise).
        self._offsets = np.arctan((camera.width / 2.0 - columns) / self._focal)
        self._cos_offsets = np.cos(self._offsets)
        self._row_centres = (np.arange(camera.height, dtype=np.float64) + 0.5)[:, None]
        self._above_lens = config.arena.wall_height - camera.mount_height
        self._below_lens = camera.mount_height
        palette = [BACKGROUND_RGB, *(NAMED_COLOURS[c] for c in config.arena.walls)]
        palette.append(NAMED_COLOURS[config.arena.floor])
        self.palette: NDArray[np.uint8] = np.array(palette, dtype=np.uint8)
        self.class_names: tuple[str, ...] = ("", *config.colour_names)
        """Percept name of each class label; the background (label 0) has none."""

    def render_labels(self, pose: Pose) -> NDArray[np.uint8]:
        """The class label of every pixel seen from ``pose`` (H×W, uint8)."""
        angles = pose.heading + self._offsets
        dx, dy = np.cos(angles), np.sin(angles)
        # Rays never run exactly along an axis in practice; a tiny stand-in avoids dividing by 0.
        dx = np.where(np.abs(dx) < 1e-12, 1e-12, dx)
        dy = np.where(np.abs(dy) < 1e-12, 1e-12, dy)
        to_x = np.where(dx > 0, self._size - pose.x, -pose.x) / dx
        to_y = np.where(dy > 0, self._size - pose.y, -pose.y) / dy
        hits_side = to_x < to_y
        wall = np.where(
            hits_side, np.where(dx > 0, _EAST, _WEST), np.where(dy > 0, _NORTH, _SOUTH)
        ).astype(np.uint8)
        depth = np.maximum(np.minimum(to_x, to_y) * self._cos_offsets, 1e-3)
        horizon = self.height / 2.0
        top = horizon - self._focal * self._above_lens / depth
        bottom = horizon + self._focal * self._below_lens / depth
        rows = self._row_centres
        labels = np.where(rows < bottom, wall[None, :], np.uint8(FLOOR_CLASS))
        labels[rows < top] = BACKGROUND_CLASS
        return labels.astype(np.uint8, copy=False)

    def colourise(self, labels: NDArray[np.uint8]) -> NDArray[np.uint8]:
        """The RGB image (H×W×3, uint8) of a label image."""
        image: NDArray[np.uint8] = np.take(self.palette, labels, axis=0)
        return image

    def render(self, pose: Pose) -> NDArray[np.uint8]:
        """The RGB image (H×W×3, uint8) seen from ``pose``."""
        return self.colourise(self.render_labels(pose))
