"""The camera is real: distance, turning and corners change the blobs as they would."""

import math

import pytest

from sbl.arena.camera import BACKGROUND_CLASS, FLOOR_CLASS, Camera
from sbl.arena.config import ArenaConfig
from sbl.arena.perception import Perceiver
from sbl.arena.world import Pose
from sbl.percepts import Blob

CONFIG = ArenaConfig()
CAMERA = Camera(CONFIG)
PERCEIVER = Perceiver(CAMERA.palette, CAMERA.class_names, CONFIG.camera.min_blob_pixels)
NORTH, EAST, SOUTH, WEST = math.pi / 2, 0.0, 3 * math.pi / 2, math.pi


def blobs(x: float, y: float, heading: float) -> dict[str, Blob]:
    return PERCEIVER.perceive(CAMERA.render(Pose(x, y, heading)))


def test_image_shape_and_layers() -> None:
    labels = CAMERA.render_labels(Pose(1.0, 1.0, NORTH))
    assert labels.shape == (48, 64)
    assert labels[0, 32] == BACKGROUND_CLASS  # the ceiling above
    assert labels[24, 32] == 1  # the north wall at the horizon
    assert labels[47, 32] == FLOOR_CLASS  # the floor below
    image = CAMERA.render(Pose(1.0, 1.0, NORTH))
    assert image.shape == (48, 64, 3)
    assert image.dtype.name == "uint8"


@pytest.mark.parametrize(
    ("heading", "colour"), [(NORTH, "Red"), (EAST, "Green"), (SOUTH, "Blue"), (WEST, "Yellow")]
)
def test_facing_each_wall_shows_only_its_colour(heading: float, colour: str) -> None:
    seen = blobs(1.0, 1.0, heading)
    assert set(seen) == {colour, "White"}
    assert seen[colour].x == pytest.approx(31.5, abs=0.01)


def test_approaching_a_wall_grows_its_blob_and_shrinks_the_floor() -> None:
    far, near = blobs(1.0, 0.6, NORTH), blobs(1.0, 1.6, NORTH)
    assert near["Red"].size > 2 * far["Red"].size
    assert near["White"].size < far["White"].size
    # The band widens around the horizon, so its top moves up in the image.
    assert near["Red"].y < far["Red"].y


def test_turning_moves_blobs_sideways() -> None:
    # Facing the north-east corner: red on the left, green on the right.
    ahead = blobs(1.0, 1.0, math.radians(60))
    left = blobs(1.0, 1.0, math.radians(75))
    right = blobs(1.0, 1.0, math.radians(45))
    # Turning left (counter-clockwise) slides the scene to the right of the image.
    assert left["Red"].x > ahead["Red"].x
    assert right["Red"].x < ahead["Red"].x
    assert left["Red"].size > ahead["Red"].size > right["Red"].size


def test_a_corner_shows_two_walls() -> None:
    seen = blobs(0.5, 0.5, math.radians(225))
    assert {"Blue", "Yellow"} <= set(seen)
    # Heading south-west, the south wall (blue) is on the robot's left, i.e. the image's left.
    assert seen["Blue"].x < seen["Yellow"].x
