"""Messages as images, range readings and actions (``sbl.bags.decode``), and topic choice."""

from __future__ import annotations

import io
import math
from types import SimpleNamespace

import numpy as np
import pytest

from sbl.bags import BagError
from sbl.bags.decode import check_image, decode_image, message_time, range_reading
from sbl.bags.topics import COMMAND, IMAGE, RANGE, choose_topic


def scan(ranges: list[float], start_deg: float = -90.0, step_deg: float = 10.0) -> SimpleNamespace:
    return SimpleNamespace(
        range_min=0.1,
        range_max=5.0,
        angle_min=math.radians(start_deg),
        angle_increment=math.radians(step_deg),
        ranges=np.array(ranges, dtype=np.float32),
    )


def test_a_scan_reads_its_nearest_valid_return_ahead() -> None:
    # Beams at -90° to 90°, 10° apart; ahead (±15°) are the beams at -10°, 0° and 10°.
    ranges = [0.25] * 19
    ranges[8], ranges[9], ranges[10] = 2.0, 1.5, 3.0
    assert range_reading(scan(ranges), "sensor_msgs/msg/LaserScan", 30.0, "w") == 1.5
    # Not numbers, too near or beyond reach: no return.
    ranges[9] = math.nan
    ranges[10] = 0.05
    ranges[8] = math.inf
    assert range_reading(scan(ranges), "sensor_msgs/msg/LaserScan", 30.0, "w") == 5.0
    # Wider, the side beams are ahead too.
    assert range_reading(scan(ranges), "sensor_msgs/msg/LaserScan", 360.0, "w") == 0.25


def test_a_scan_may_start_anywhere_on_the_circle() -> None:
    # From 180° round to 530°: the beam at 360° is straight ahead.
    ranges = [4.0] * 36
    ranges[18] = 0.7
    message = scan(ranges, start_deg=180.0, step_deg=10.0)
    assert range_reading(message, "sensor_msgs/msg/LaserScan", 5.0, "w") == pytest.approx(0.7)


def test_a_range_message_reads_beyond_reach_as_its_limits() -> None:
    def reading(value: float) -> float | None:
        message = SimpleNamespace(range=value, min_range=0.02, max_range=4.0)
        return range_reading(message, "sensor_msgs/msg/Range", 10.0, "w")

    assert reading(1.25) == 1.25
    assert reading(math.inf) == 4.0 and reading(-math.inf) == 0.02
    assert reading(math.nan) is None


@pytest.mark.parametrize(
    ("message", "msgtype", "shown"),
    [
        (SimpleNamespace(range=-0.5, min_range=0.0, max_range=4.0), "Range", "-0.5"),
        (SimpleNamespace(range=math.inf, min_range=0.0, max_range=math.inf), "Range", "inf"),
        (SimpleNamespace(range=2e12, min_range=0.0, max_range=4.0), "Range", "2000000000000.0"),
        # Nothing ahead within reach reads the maximum, and this one is no distance.
        (SimpleNamespace(**{**vars(scan([0.05] * 19)), "range_max": 1e300}), "LaserScan", "1e+300"),
    ],
)
def test_a_reading_that_is_no_distance_is_refused_where_it_is(
    message: SimpleNamespace, msgtype: str, shown: str
) -> None:
    with pytest.raises(BagError) as caught:
        range_reading(message, f"sensor_msgs/msg/{msgtype}", 30.0, "b.bag: /scan: message 4")
    assert str(caught.value) == (
        f"b.bag: /scan: message 4: a range reading of {shown} m (a distance from 0 to 1e+12 m is "
        "read)"
    )


def compressed(picture: np.ndarray) -> SimpleNamespace:
    from PIL import Image

    buffer = io.BytesIO()
    Image.fromarray(picture).save(buffer, format="PNG")
    data = np.frombuffer(buffer.getvalue(), dtype=np.uint8)
    return SimpleNamespace(format="png", data=data)


def test_only_8_bit_compressed_images_are_read() -> None:
    pytest.importorskip("PIL")
    grey = np.array([[0, 128, 255]], dtype=np.uint8)
    where, msgtype = "b.bag: /cam: message 2", "sensor_msgs/msg/CompressedImage"
    assert check_image(compressed(grey), msgtype, where) == (3, 1)
    assert np.array_equal(decode_image(compressed(grey), msgtype, where)[0, :, 0], grey[0])
    # A depth camera's millimetres: read as 8 bits, every pixel would be white.
    depth = np.array([[500, 1200, 40000]], dtype=np.uint16)
    for read in (check_image, decode_image):
        with pytest.raises(BagError) as caught:
            read(compressed(depth), msgtype, where)
        assert str(caught.value) == (
            f"{where}: a 16-bit PNG (a depth camera's?): only 8-bit images are read"
        )


def image(encoding: str, data: np.ndarray, width: int, height: int, step: int) -> SimpleNamespace:
    return SimpleNamespace(encoding=encoding, width=width, height=height, step=step, data=data)


def test_raw_images_with_row_padding_and_each_encoding() -> None:
    rgb = np.arange(2 * 3 * 3, dtype=np.uint8).reshape(2, 3, 3)
    padded = np.zeros((2, 12), dtype=np.uint8)  # rows of 9 bytes padded to 12
    padded[:, :9] = rgb.reshape(2, 9)
    got = decode_image(image("rgb8", padded.ravel(), 3, 2, 12), "sensor_msgs/msg/Image", "w")
    assert np.array_equal(got, rgb)
    bgr = rgb[:, :, ::-1].reshape(-1)
    got = decode_image(image("bgr8", bgr, 3, 2, 9), "sensor_msgs/msg/Image", "w")
    assert np.array_equal(got, rgb)
    grey = np.array([[1, 2, 3], [4, 5, 6]], dtype=np.uint8)
    got = decode_image(image("mono8", grey.ravel(), 3, 2, 3), "sensor_msgs/msg/Image", "w")
    assert np.array_equal(got, np.stack([grey] * 3, axis=2))


@pytest.mark.parametrize(
    ("message", "problem"),
    [
        (image("rgb8", np.zeros(17, np.uint8), 3, 2, 9), "image data too short (17 bytes"),
        (image("rgb8", np.zeros(18, np.uint8), 3, 2, 8), "image data too short"),
        (image("16UC1", np.zeros(12, np.uint8), 3, 2, 6), "unsupported image encoding '16UC1'"),
        (image("rgb8", np.zeros(0, np.uint8), 0, 0, 0), "image of 0×0 pixels"),
        (image("mono8", np.zeros(5000, np.uint8), 5000, 1, 5000), "image of 5000×1 pixels"),
    ],
)
def test_raw_images_that_cannot_be_read(message: SimpleNamespace, problem: str) -> None:
    with pytest.raises(BagError, match="^bag: /cam: message 3: " + problem.replace("(", r"\(")):
        check_image(message, "sensor_msgs/msg/Image", "bag: /cam: message 3")


def test_a_message_time_is_its_header_stamp_when_set() -> None:
    stamped = SimpleNamespace(header=SimpleNamespace(stamp=SimpleNamespace(sec=2, nanosec=5)))
    unset = SimpleNamespace(header=SimpleNamespace(stamp=SimpleNamespace(sec=0, nanosec=0)))
    assert message_time(stamped, 99) == 2_000_000_005
    assert message_time(unset, 99) == 99 and message_time(SimpleNamespace(), 99) == 99


def test_topics_are_chosen_by_type() -> None:
    topics = {
        "/cam": "sensor_msgs/msg/CompressedImage",
        "/cmd": "geometry_msgs/msg/TwistStamped",
        "/sonar": "sensor_msgs/msg/Range",
        "/scan": "sensor_msgs/msg/LaserScan",
        "/odom": "nav_msgs/msg/Odometry",
    }
    assert choose_topic("b", topics, IMAGE, None) == "/cam"
    assert choose_topic("b", topics, COMMAND, None) == "/cmd"
    assert choose_topic("b", topics, RANGE, "/sonar") == "/sonar"
    with pytest.raises(BagError, match=r"^b: 2 range topics, pick one with --range-topic: /scan"):
        choose_topic("b", topics, RANGE, None)
    with pytest.raises(BagError, match=r"^b: /odom: unsupported message type nav_msgs/Odometry"):
        choose_topic("b", topics, COMMAND, "/odom")
