"""Perception: an RGB image becomes colour-blob percepts.

Each pixel is classified to the nearest palette colour, as a uint8 label (exact matches take a
fast path for palettes of up to 8 colours: tables say which palette colours have a pixel's red
and green values, one look-up of both bytes at once, and its blue value, and a pixel whose tables
agree on one colour is that colour). Each colour class is split into 4-connected components by
:func:`scipy.ndimage.label`; the percept of a colour is its largest component (the first in
raster order of equals), if it has at least ``min_pixels`` pixels. ``size`` is the pixel area,
``x`` and ``y`` the centroid in pixel indices (column, row; y down).

A component never leaves its class's bounding box, so only the boxes are labelled
(:func:`scipy.ndimage.find_objects` finds them in one pass): each class's mask within its box is
copied into one canvas, one above the other with an empty row between (the empty rows keep the
classes apart), and the canvas is labelled in one call. In the arena's images the walls are
bands about the horizon and the floor is the lower part, so the canvas is a fraction of the
per-class masks of the whole image.

>>> import numpy as np
>>> palette = np.array([[0, 0, 0], [255, 0, 0]], dtype=np.uint8)
>>> image = np.zeros((4, 6, 3), dtype=np.uint8)
>>> image[1:3, 2:5] = (255, 0, 0)
>>> Perceiver(palette, ("", "Red"), min_pixels=1).perceive(image)["Red"]
Blob(size=6.0, x=3.0, y=1.5)
"""

from __future__ import annotations

from typing import Any, TypeVar

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from sbl.errors import ConfigError, SceneError
from sbl.percepts import Blob

__all__ = ["Perceiver", "misclassify"]

Label = TypeVar("Label", bound=np.integer[Any])

# Palettes up to this size classify through per-channel bit tables (one bit per colour, uint8).
_TABLE_CLASSES = 8


class Perceiver:
    """Turns images of one palette into blobs; class 0 is the background and has no percept.

    Args:
        palette: K×3 uint8 colours, one per class label.
        class_names: the percept name of each class; the empty name marks a class with no percept.
        min_pixels: smaller components are specks and are ignored.

    Raises:
        ConfigError: not one name per colour, or not 1 to 256 colours.
    """

    def __init__(
        self, palette: NDArray[np.uint8], class_names: tuple[str, ...], min_pixels: int
    ) -> None:
        if len(class_names) != len(palette):
            raise ConfigError(
                f"palette: one class name per colour is needed, got {len(class_names)} names "
                f"for {len(palette)} colours"
            )
        if not 0 < len(palette) <= 256:
            raise ConfigError(
                f"palette: expected 1 to 256 colours (labels are uint8), not {len(palette)}"
            )
        self.palette = np.asarray(palette, dtype=np.uint8)
        self.class_names = class_names
        self.min_pixels = min_pixels
        self._codes = self._encode(self.palette)
        self._code_order = np.argsort(self._codes, kind="stable")
        self._sorted_codes = self._codes[self._code_order]
        self._palette_wide = self.palette.astype(np.int32)
        self._channel_bits: NDArray[np.uint8] | None = None
        self._red_green_bits = np.zeros(0, dtype=np.uint8)
        self._class_of_bits = np.zeros(256, dtype=np.uint8)
        if len(self.palette) <= _TABLE_CLASSES:
            # Bit k of _channel_bits[c, v] is set when colour k has value v in channel c.
            bits = np.zeros((3, 256), dtype=np.uint8)
            for k, colour in enumerate(self.palette):
                for channel in range(3):
                    bits[channel, colour[channel]] |= np.uint8(1 << k)
            self._channel_bits = bits
            # The same for red and green at once, at red + 256 * green.
            self._red_green_bits = (bits[1][:, None] & bits[0][None, :]).ravel()
            # The class of a set of matching colours: the lowest (a palette listing one colour
            # twice means its first entry, as a search of the sorted codes would find).
            for mask in range(1, 256):
                self._class_of_bits[mask] = (mask & -mask).bit_length() - 1
        self._percept_classes = tuple(k for k, name in enumerate(class_names) if name)
        self._structure = ndimage.generate_binary_structure(2, 1)
        self._grid_shape: tuple[int, int] | None = None
        self._column_weights = np.zeros((0, 2))
        self._canvas_rows = np.zeros(0)

    @staticmethod
    def _encode(rgb: NDArray[np.uint8]) -> NDArray[np.int64]:
        wide = rgb.astype(np.int64)
        code: NDArray[np.int64] = (wide[..., 0] << 16) | (wide[..., 1] << 8) | wide[..., 2]
        return code

    def classify(self, image: NDArray[np.uint8]) -> NDArray[np.uint8]:
        """The class label of every pixel (H×W, uint8): its palette colour, or the nearest one.

        Raises:
            SceneError: ``image`` is not an H×W×3 array of ``uint8``.
        """
        if getattr(image, "ndim", None) != 3 or image.shape[2] != 3:
            shape = getattr(image, "shape", type(image).__name__)
            raise SceneError(f"image: expected an H×W×3 image, got {shape}")
        if getattr(image, "dtype", None) != np.uint8:
            # A float image (0..1) cast to bytes would be black, a 16-bit one wrapped.
            raise SceneError(f"image: expected 8-bit pixels (uint8), got {image.dtype}")
        image = np.asarray(image)
        labels: NDArray[np.uint8]
        if self._channel_bits is not None:
            bits = self._channel_bits
            # Every index is in its table (256 or 65,536 entries): "wrap" never wraps, it only
            # skips the bounds checks.
            if image.strides[2] == 1:
                # Red and green side by side read as one little-endian uint16: one look-up.
                red_green = image[..., :2].view("<u2")[..., 0]
                matches = self._red_green_bits.take(red_green, mode="wrap")
            else:
                matches = bits[0].take(image[..., 0], mode="wrap")
                matches &= bits[1].take(image[..., 1], mode="wrap")
            matches &= bits[2].take(image[..., 2], mode="wrap")
            labels = self._class_of_bits.take(matches, mode="wrap")
            if matches.all():
                return labels
            exact = matches != 0
        else:
            codes = self._encode(image)
            where = np.searchsorted(self._sorted_codes, codes)
            where = np.minimum(where, len(self._sorted_codes) - 1)
            exact = self._sorted_codes[where] == codes
            labels = self._code_order[where].astype(np.uint8)
            if exact.all():
                return labels
        # Colours off the palette (a hand-made or noisy image): nearest palette colour.
        odd = image[~exact].astype(np.int32)
        distances = ((odd[:, None, :] - self._palette_wide[None, :, :]) ** 2).sum(2)
        labels[~exact] = np.argmin(distances, axis=1)
        return labels

    def _canvas_weights(self, shape: tuple[int, int]) -> None:
        # For canvases of images of `shape`: (1, column) of each column, and each row's index.
        if self._grid_shape == shape:
            return
        columns = np.arange(shape[1], dtype=np.float64)
        self._column_weights = np.stack([np.ones(shape[1]), columns], axis=1)
        self._canvas_rows = np.arange(len(self._percept_classes) * (shape[0] + 1), dtype=np.float64)
        self._grid_shape = shape

    def blobs_from_labels(self, labels: NDArray[np.integer]) -> dict[str, Blob]:
        """The largest component of each percept class in a label image, by percept name."""
        shape = (int(labels.shape[0]), int(labels.shape[1]))
        self._canvas_weights(shape)
        width = shape[1]
        boxes = ndimage.find_objects(labels, max_label=len(self.class_names) - 1)
        # Each class with enough pixels to make a percept: (class, its box's rows and columns,
        # the first of the canvas rows it gets, their number). The canvas has the image's
        # columns, and an empty row below each box keeps its class apart from the next one's.
        regions: list[tuple[int, slice, slice, int, int]] = []
        top = 0
        for cls in self._percept_classes:
            # find_objects leaves out label 0, the background, unless it has a name.
            box = boxes[cls - 1] if cls > 0 else _bounding_box(labels == 0)
            if box is not None:
                rows, cols = box
                height = rows.stop - rows.start
                if height * (cols.stop - cols.start) >= self.min_pixels:
                    regions.append((cls, rows, cols, top, height))
                    top += height + 1
        if not regions:
            return {}
        canvas = np.zeros((top, width), dtype=bool)
        for cls, rows, cols, top, height in regions:
            np.equal(labels[rows, cols], cls, out=canvas[top : top + height, cols])
        tops = [region[3] for region in regions]
        components, count = ndimage.label(canvas, structure=self._structure)
        if count > len(regions):
            # Some class has several components (every class has one at least): keep only the
            # largest of each on the canvas. Labels run in raster order of a component's first
            # pixel, so a class's canvas rows hold a consecutive run of them, first..last.
            lasts = np.maximum.reduceat(components.max(axis=1), tops).tolist()
            first = 1
            for (_, _, _, top, height), last in zip(regions, lasts, strict=True):
                if last > first:
                    region = components[top : top + height]
                    sizes = np.bincount(region.ravel(), minlength=last + 1)
                    # argmax takes the first of equal sizes: the component whose first pixel
                    # comes first in the image, whatever the image's other classes.
                    best = first + int(np.argmax(sizes[first:]))
                    np.equal(region, best, out=canvas[top : top + height])
                first = last + 1
        # Pixel count, column sum and row sum of each class's rows of the canvas: whole numbers,
        # exact in float64 whatever the order of the additions.
        per_row = np.empty((len(canvas), 3))
        np.matmul(canvas.astype(np.float64), self._column_weights, out=per_row[:, :2])
        np.multiply(per_row[:, 0], self._canvas_rows[: len(canvas)], out=per_row[:, 2])
        moments = np.add.reduceat(per_row, tops, axis=0).tolist()
        blobs: dict[str, Blob] = {}
        for (cls, rows, _, top, _), (size, sum_x, sum_y) in zip(regions, moments, strict=True):
            if size >= self.min_pixels:
                # The canvas has the image's columns, and the box's rows moved to start at top.
                y = (sum_y + size * (rows.start - top)) / size
                blobs[self.class_names[cls]] = Blob.trusted(size, sum_x / size, y)
        return blobs

    def perceive(self, image: NDArray[np.uint8]) -> dict[str, Blob]:
        """Classify ``image`` and return its blobs by percept name."""
        return self.blobs_from_labels(self.classify(image))


def _bounding_box(mask: NDArray[np.bool_]) -> tuple[slice, slice] | None:
    """The rows and columns of the box around ``mask``'s pixels, ``None`` if it has none."""
    found = ndimage.find_objects(mask.view(np.uint8))
    return found[0] if found else None


def misclassify(
    labels: NDArray[Label], fraction: float, classes: int, rng: np.random.Generator
) -> NDArray[Label]:
    """A copy of ``labels`` with about ``fraction`` of its pixels moved to another class."""
    if fraction <= 0:
        return labels
    flipped = rng.random(labels.shape) < fraction
    noisy = labels.copy()
    noisy[flipped] = (labels[flipped] + rng.integers(1, classes, int(flipped.sum()))) % classes
    return noisy
