"""Perception on hand-made images: largest component, specks, nearest colour, coordinates; and
the fast paths (bit tables, boxed canvas) against the plain definition on random images."""

import numpy as np
import pytest
from scipy import ndimage

from sbl.arena.perception import Perceiver, misclassify
from sbl.errors import ConfigError, SceneError
from sbl.percepts import Blob

PALETTE = np.array([[0, 0, 0], [255, 0, 0], [0, 0, 255], [255, 255, 255]], dtype=np.uint8)
NAMES = ("", "Red", "Blue", "White")


def test_largest_component_wins_and_specks_are_dropped() -> None:
    image = np.zeros((10, 12, 3), dtype=np.uint8)
    image[0:2, 0:2] = (255, 0, 0)  # 4 red pixels, top left
    image[5:8, 6:11] = (255, 0, 0)  # 15 red pixels: the red percept
    image[9, 0:3] = (0, 0, 255)  # a blue speck of 3 pixels
    seen = Perceiver(PALETTE, NAMES, min_pixels=4).perceive(image)
    assert seen == {"Red": Blob(15.0, 8.0, 6.0)}


def test_y_grows_downward_and_x_rightward() -> None:
    image = np.zeros((10, 10, 3), dtype=np.uint8)
    image[8:10, 0:2] = (255, 255, 255)
    seen = Perceiver(PALETTE, NAMES, min_pixels=1).perceive(image)
    assert seen["White"] == Blob(4.0, 0.5, 8.5)


def test_diagonal_touch_is_not_connected() -> None:
    image = np.zeros((4, 4, 3), dtype=np.uint8)
    image[0, 0] = image[1, 1] = (255, 0, 0)
    image[2:4, 2:4] = (255, 0, 0)
    seen = Perceiver(PALETTE, NAMES, min_pixels=1).perceive(image)
    assert seen["Red"] == Blob(4.0, 2.5, 2.5)


def test_classes_stay_apart_when_they_touch() -> None:
    image = np.zeros((4, 6, 3), dtype=np.uint8)
    image[:, 0:3] = (255, 0, 0)
    image[:, 3:6] = (0, 0, 255)
    seen = Perceiver(PALETTE, NAMES, min_pixels=1).perceive(image)
    assert seen == {"Red": Blob(12.0, 1.0, 1.5), "Blue": Blob(12.0, 4.0, 1.5)}


def test_off_palette_colours_go_to_the_nearest_class() -> None:
    image = np.zeros((3, 3, 3), dtype=np.uint8)
    image[:, :] = (230, 20, 10)
    labels = Perceiver(PALETTE, NAMES, min_pixels=1).classify(image)
    assert (labels == 1).all()


def test_an_empty_image_has_no_blobs() -> None:
    image = np.zeros((5, 5, 3), dtype=np.uint8)
    assert Perceiver(PALETTE, NAMES, min_pixels=1).perceive(image) == {}
    with pytest.raises(SceneError, match="H×W×3"):
        Perceiver(PALETTE, NAMES, min_pixels=1).perceive(np.zeros((5, 5), dtype=np.uint8))
    with pytest.raises(SceneError, match="H×W×3 image, got list"):
        Perceiver(PALETTE, NAMES, min_pixels=1).perceive([[1, 2, 3]])  # type: ignore[arg-type]


def test_misclassification_flips_about_the_fraction_to_other_classes() -> None:
    labels = np.ones((100, 100), dtype=np.intp)
    noisy = misclassify(labels, 0.1, 4, np.random.default_rng(0))
    flipped = noisy != labels
    assert 0.08 < flipped.mean() < 0.12
    assert set(np.unique(noisy[flipped])) <= {0, 2, 3}
    assert misclassify(labels, 0.0, 4, np.random.default_rng(0)) is labels


# -- the fast paths agree with the plain definition ---------------------------------------------


def reference_blobs(
    palette: np.ndarray, names: tuple[str, ...], min_pixels: int, labels: np.ndarray
) -> dict[str, Blob]:
    """The definition: each named class's 4-connected components, the largest (first on ties)."""
    blobs = {}
    for cls, name in enumerate(names):
        if not name:
            continue
        components, count = ndimage.label(labels == cls)
        if count == 0:
            continue
        sizes = np.bincount(components.ravel())[1:]
        best = int(np.argmax(sizes)) + 1  # labels are in raster order: the first on ties
        rows, cols = np.nonzero(components == best)
        if rows.size >= min_pixels:
            blobs[name] = Blob(float(rows.size), cols.sum() / rows.size, rows.sum() / rows.size)
    return blobs


def reference_classes(palette: np.ndarray, image: np.ndarray) -> np.ndarray:
    """The definition: the nearest palette colour (the first of equals), by squared distance."""
    wide = image.astype(np.int64)[..., None, :] - palette.astype(np.int64)
    nearest: np.ndarray = np.argmin((wide**2).sum(-1), axis=-1)
    return nearest


def exact(blobs: dict[str, Blob]) -> list[tuple[str, str, str, str]]:
    return [(n, b.size.hex(), b.x.hex(), b.y.hex()) for n, b in blobs.items()]


@pytest.mark.parametrize("classes", [2, 4, 6, 8, 9, 12])
def test_perception_matches_the_definition_on_random_images(classes: int) -> None:
    # Up to 8 colours take the per-channel tables, more the sorted codes; blocky images make
    # several components per class and ties of equal size, noise makes off-palette pixels.
    rng = np.random.default_rng(classes)
    for trial in range(150):
        palette = rng.integers(0, 256, (classes, 3)).astype(np.uint8)
        if trial % 5 == 0:
            palette[-1] = palette[0]  # a colour listed twice is its first entry
        names = tuple("" if rng.random() < 0.25 else f"C{k}" for k in range(classes))
        min_pixels = int(rng.integers(1, 6))
        height, width = int(rng.integers(1, 30)), int(rng.integers(1, 30))
        block = int(rng.integers(1, 5))
        coarse = rng.integers(0, classes, (height // block + 1, width // block + 1))
        labels = np.repeat(np.repeat(coarse, block, 0), block, 1)[:height, :width]
        image = palette[labels]
        if trial % 3 == 0:
            odd = rng.random((height, width)) < 0.1
            image[odd] = rng.integers(0, 256, (int(odd.sum()), 3))
        perceiver = Perceiver(palette, names, min_pixels)
        seen = perceiver.classify(image)
        assert seen.dtype == np.uint8
        assert (seen == reference_classes(palette, image)).all()
        expected = reference_blobs(palette, names, min_pixels, seen)
        assert exact(perceiver.blobs_from_labels(seen)) == exact(expected)


def test_any_image_layout_classifies_alike() -> None:
    rng = np.random.default_rng(3)
    palette = rng.integers(0, 256, (6, 3)).astype(np.uint8)
    perceiver = Perceiver(palette, ("", "A", "B", "C", "D", "E"), min_pixels=1)
    image = palette[rng.integers(0, 6, (12, 17))]
    padded = np.zeros((12, 17, 5), dtype=np.uint8)
    padded[..., 1:4] = image
    expected = perceiver.classify(image)
    for layout in (np.asfortranarray(image), padded[..., 1:4]):
        assert (perceiver.classify(layout) == expected).all()
    assert (perceiver.classify(image[:, ::-1]) == expected[:, ::-1]).all()
    assert (perceiver.classify(image[..., ::-1][..., ::-1]) == expected).all()


def test_scipy_labels_components_in_raster_order() -> None:
    # Perception reads each class's components as one run of labels and breaks ties by label:
    # both hold because scipy numbers components by their first pixel in raster order.
    rng = np.random.default_rng(0)
    for _ in range(200):
        mask = rng.random((int(rng.integers(1, 25)), int(rng.integers(1, 25)))) < 0.5
        components, count = ndimage.label(mask)
        firsts = [int(np.flatnonzero(components.ravel() == k)[0]) for k in range(1, count + 1)]
        assert firsts == sorted(firsts)


def test_misclassification_keeps_the_label_type() -> None:
    labels = np.ones((20, 20), dtype=np.uint8)
    noisy = misclassify(labels, 0.2, 6, np.random.default_rng(1))
    assert noisy.dtype == np.uint8
    assert noisy.max() < 6


def test_a_palette_has_at_most_256_colours() -> None:
    with pytest.raises(ConfigError, match=r"^palette: expected 1 to 256 colours"):
        Perceiver(np.zeros((257, 3), dtype=np.uint8), ("",) * 257, min_pixels=1)
    with pytest.raises(ConfigError, match=r"^palette: one class name per colour"):
        Perceiver(np.zeros((3, 3), dtype=np.uint8), ("", "A"), min_pixels=1)
