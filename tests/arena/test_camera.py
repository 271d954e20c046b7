"""The camera is real: distance, turning and corners change the blobs as they would; its fast
rendering is the plain ray caster's, bit for bit."""

import hashlib
import math

import numpy as np
import pytest

from sbl.arena.camera import BACKGROUND_CLASS, FLOOR_CLASS, Camera
from sbl.arena.config import ArenaConfig
from sbl.arena.motion import Pose
from sbl.arena.perception import Perceiver, misclassify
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


# -- the fast rendering agrees with the plain one, bit for bit ---------------------------------


def reference_labels(camera: Camera, config: ArenaConfig, pose: Pose) -> np.ndarray:
    """One ray per column, the plain way: the nearest wall, its band, floor below, dark above."""
    width, height = config.camera.width, config.camera.height
    size = config.arena.size
    focal = (width / 2.0) / math.tan(math.radians(config.camera.fov_deg) / 2.0)
    above = config.arena.wall_height - config.camera.mount_height
    below = config.camera.mount_height
    offsets = np.arctan((width / 2.0 - (np.arange(width) + 0.5)) / focal)
    angles = pose.heading + offsets
    dx = np.where(np.abs(np.cos(angles)) < 1e-12, 1e-12, np.cos(angles))
    dy = np.where(np.abs(np.sin(angles)) < 1e-12, 1e-12, np.sin(angles))
    to_x = np.where(dx > 0, size - pose.x, -pose.x) / dx
    to_y = np.where(dy > 0, size - pose.y, -pose.y) / dy
    side = to_x < to_y
    wall = np.where(side, np.where(dx > 0, 2, 4), np.where(dy > 0, 1, 3))
    depth = np.maximum(np.minimum(to_x, to_y) * np.cos(offsets), 1e-3)
    top = height / 2.0 - focal * above / depth
    bottom = height / 2.0 + focal * below / depth
    rows = (np.arange(height) + 0.5)[:, None]
    labels = np.where(rows < bottom, wall[None, :], FLOOR_CLASS)
    labels[rows < top] = BACKGROUND_CLASS
    return labels.astype(np.uint8)


@pytest.mark.parametrize(
    "config",
    [
        CONFIG,
        ArenaConfig.from_mapping(
            {"camera": {"width": 37, "height": 29, "fov_deg": 100.0}, "arena": {"size": 3.0}}
        ),
    ],
)
def test_rendering_matches_the_plain_ray_caster(config: ArenaConfig) -> None:
    camera = Camera(config)
    rng = np.random.default_rng(5)
    size = config.arena.size
    poses = []
    for _ in range(300):
        x, y = (float(v) for v in rng.uniform(0.05, size - 0.05, 2))
        poses.append(Pose(x, y, float(rng.uniform(-1.0, 7.0))))
    # Headings along the axes and the diagonals, at the centre, in corners, against walls.
    poses += [Pose(x, y, k * math.pi / 4) for k in range(8) for x, y in [(1.0, 1.0), (0.1, 0.1)]]
    poses += [Pose(size - 1e-4, 1.0, 0.0), Pose(1e-4, 1e-4, math.pi * 1.25), Pose(0.0, 0.5, 2.0)]
    for pose in poses:
        labels = camera.render_labels(pose)
        assert labels.dtype == np.uint8
        assert labels.tobytes() == reference_labels(camera, config, pose).tobytes(), pose
        image = camera.render(pose)
        assert (image == camera.palette[labels]).all()
        assert np.ascontiguousarray(image).tobytes() == camera.palette[labels].tobytes()


def test_camera_and_perception_outputs_are_pinned() -> None:
    # A digest of images and blobs (exact floats) from the implementation before the speed-up
    # (issue 14): any change to what the camera shows or perception reports shows up here.
    camera = CAMERA
    rng = np.random.default_rng(2024)
    digest = hashlib.sha256()
    for i in range(500):
        x, y = (float(v) for v in rng.uniform(0.1, 1.9, 2))
        pose = Pose(x, y, float(rng.uniform(0, 2 * math.pi)))
        image = camera.render(pose)
        digest.update(np.ascontiguousarray(image).tobytes())
        labels = PERCEIVER.classify(image)
        if i % 2:
            labels = misclassify(labels, 0.05, len(camera.palette), rng)
        for name, blob in PERCEIVER.blobs_from_labels(labels).items():
            digest.update(f"{name}:{blob.size.hex()}:{blob.x.hex()}:{blob.y.hex()};".encode())
    assert digest.hexdigest() == "eb3792f3aab70028c731cd0a590bc375ae66b557af2ba618c2fc7316f5eca704"
