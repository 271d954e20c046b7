"""Perception: an RGB image becomes colour-blob percepts.

Each pixel is classified to the nearest palette colour (exact matches take a fast path); each
colour class is split into 4-connected components by one :func:`scipy.ndimage.label` call over a
stack of per-class masks (a structuring element that never links two planes keeps classes apart);
the percept of a colour is its largest component, if it has at least ``min_pixels`` pixels.
``size`` is the pixel area, ``x`` and ``y`` the centroid in pixel indices (column, row; y down).

>>> import numpy as np
>>> palette = np.array([[0, 0, 0], [255, 0, 0]], dtype=np.uint8)
>>> image = np.zeros((4, 6, 3), dtype=np.uint8)
>>> image[1:3, 2:5] = (255, 0, 0)
>>> Perceiver(palette, ("", "Red"), min_pixels=1).perceive(image)["Red"]
Blob(size=6.0, x=3.0, y=1.5)
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray
from scipy import ndimage

from sbl.percepts import Blob

__all__ = ["Perceiver", "misclassify"]


class Perceiver:
    """Turns images of one palette into blobs; class 0 is the background and has no percept.

    Args:
        palette: K×3 uint8 colours, one per class label.
        class_names: the percept name of each class; the empty name marks a class with no percept.
        min_pixels: smaller components are specks and are ignored.
    """

    def __init__(
        self, palette: NDArray[np.uint8], class_names: tuple[str, ...], min_pixels: int
    ) -> None:
        if len(class_names) != len(palette):
            raise ValueError("one class name per palette colour is needed")
        self.palette = np.asarray(palette, dtype=np.uint8)
        self.class_names = class_names
        self.min_pixels = min_pixels
        self._codes = self._encode(self.palette)
        self._code_order = np.argsort(self._codes, kind="stable")
        self._sorted_codes = self._codes[self._code_order]
        self._percept_classes = np.array(
            [k for k, name in enumerate(class_names) if name], dtype=np.intp
        )
        self._structure = np.zeros((3, 3, 3), dtype=bool)
        self._structure[1] = ndimage.generate_binary_structure(2, 1)
        self._grid_shape: tuple[int, int] | None = None
        self._xs = np.zeros(0)
        self._ys = np.zeros(0)

    @staticmethod
    def _encode(rgb: NDArray[np.uint8]) -> NDArray[np.int64]:
        wide = rgb.astype(np.int64)
        code: NDArray[np.int64] = (wide[..., 0] << 16) | (wide[..., 1] << 8) | wide[..., 2]
        return code

    def classify(self, image: NDArray[np.uint8]) -> NDArray[np.intp]:
        """The class label of every pixel: its palette colour, or the nearest one."""
        if image.ndim != 3 or image.shape[2] != 3:
            raise ValueError(f"expected an H×W×3 image, got shape {image.shape}")
        codes = self._encode(image)
        where = np.searchsorted(self._sorted_codes, codes)
        where = np.minimum(where, len(self._sorted_codes) - 1)
        exact = self._sorted_codes[where] == codes
        labels: NDArray[np.intp] = self._code_order[where].astype(np.intp)
        if not exact.all():
            # Colours off the palette (a hand-made or noisy image): nearest palette colour.
            odd = image[~exact].astype(np.int32)
            distances = ((odd[:, None, :] - self.palette[None, :, :].astype(np.int32)) ** 2).sum(2)
            labels[~exact] = np.argmin(distances, axis=1)
        return labels

    def _coordinate_grids(self, shape: tuple[int, int]) -> None:
        if self._grid_shape == shape:
            return
        rows, cols = np.indices(shape, dtype=np.float64)
        self._xs = cols.ravel()
        self._ys = rows.ravel()
        self._grid_shape = shape

    def blobs_from_labels(self, labels: NDArray[np.integer]) -> dict[str, Blob]:
        """The largest component of each percept class in a label image, by percept name."""
        shape = (int(labels.shape[0]), int(labels.shape[1]))
        self._coordinate_grids(shape)
        masks = labels[None, :, :] == self._percept_classes[:, None, None]
        components, count = ndimage.label(masks, structure=self._structure)
        if count == 0:
            return {}
        # A pixel is in one class's plane at most, so summing the planes keeps every component
        # label and leaves a flat image of them: the counts below run over H×W, not K×H×W.
        flat = components.sum(axis=0).ravel()
        sizes = np.bincount(flat, minlength=count + 1)
        sum_x = np.bincount(flat, weights=self._xs, minlength=count + 1)
        sum_y = np.bincount(flat, weights=self._ys, minlength=count + 1)
        sum_class = np.bincount(
            flat, weights=labels.ravel().astype(np.float64), minlength=count + 1
        )
        class_of = np.full(count + 1, -1, dtype=np.int64)
        # All pixels of a component share one class, so its mean class is that class, exactly.
        class_of[1:] = np.rint(sum_class[1:] / sizes[1:]).astype(np.int64)
        blobs: dict[str, Blob] = {}
        for cls in self._percept_classes:
            members = np.flatnonzero(class_of == cls)
            if members.size == 0:
                continue
            # argmax takes the first of equal sizes: label order, so deterministic.
            best = int(members[np.argmax(sizes[members])])
            size = int(sizes[best])
            if size < self.min_pixels:
                continue
            blobs[self.class_names[cls]] = Blob(
                float(size), float(sum_x[best] / size), float(sum_y[best] / size)
            )
        return blobs

    def perceive(self, image: NDArray[np.uint8]) -> dict[str, Blob]:
        """Classify ``image`` and return its blobs by percept name."""
        return self.blobs_from_labels(self.classify(image))


def misclassify(
    labels: NDArray[np.intp], fraction: float, classes: int, rng: np.random.Generator
) -> NDArray[np.intp]:
    """A copy of ``labels`` with about ``fraction`` of its pixels moved to another class."""
    if fraction <= 0:
        return labels
    flipped = rng.random(labels.shape) < fraction
    noisy = labels.copy()
    noisy[flipped] = (labels[flipped] + rng.integers(1, classes, int(flipped.sum()))) % classes
    return noisy
