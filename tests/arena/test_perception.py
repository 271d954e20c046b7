"""Perception on hand-made images: largest component, specks, nearest colour, coordinates."""

import numpy as np
import pytest

from sbl.arena.perception import Perceiver, misclassify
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
    with pytest.raises(ValueError, match="H×W×3"):
        Perceiver(PALETTE, NAMES, min_pixels=1).perceive(np.zeros((5, 5), dtype=np.uint8))


def test_misclassification_flips_about_the_fraction_to_other_classes() -> None:
    labels = np.ones((100, 100), dtype=np.intp)
    noisy = misclassify(labels, 0.1, 4, np.random.default_rng(0))
    flipped = noisy != labels
    assert 0.08 < flipped.mean() < 0.12
    assert set(np.unique(noisy[flipped])) <= {0, 2, 3}
    assert misclassify(labels, 0.0, 4, np.random.default_rng(0)) is labels
