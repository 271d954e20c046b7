"""Messages as what the learner's perception needs: RGB images, range readings, named actions.

* ``sensor_msgs/Image`` in ``rgb8``, ``bgr8``, ``rgba8``, ``bgra8`` or ``mono8`` becomes an
  ``H×W×3`` ``uint8`` RGB array (a view of the message's bytes where the layout allows);
  ``sensor_msgs/CompressedImage`` in JPEG or PNG is decoded by Pillow. Only 8-bit pictures are
  read: a 16-bit PNG (a depth camera's) or one of Pillow's integer or float modes is refused,
  never clipped into white; so is a frame whose size is not that of the topic's first frame.
* ``sensor_msgs/LaserScan`` gives the nearest valid return (finite, within ``range_min`` to
  ``range_max``) among the beams within half the sector either side of straight ahead; with no
  return there, ``range_max`` (nothing within reach, as a clipped range sensor reads).
  ``sensor_msgs/Range`` gives its ``range``, ``+inf``/``-inf`` read as its maximum/minimum.
* ``geometry_msgs/Twist`` (or ``TwistStamped``'s ``twist``) becomes an action by thresholds: the
  larger of ``|linear.x| / linear_threshold`` and ``|angular.z| / angular_threshold`` picks the
  motion when it is at least 1: ``forward`` (``linear.x > 0``), ``backward``, ``left``
  (``angular.z > 0``, counter-clockwise as ROS's REP 103 has it) or ``right``; below both
  thresholds, ``idle_action`` (``stop``, or ``None``: no action).

A message's time is its header stamp when it has one that is set (not zero), else the time the
bag recorded it.

>>> thresholds = CommandThresholds(linear=0.05, angular=0.1, idle_action=None)
>>> thresholds.action(0.2, 0.0), thresholds.action(0.01, -0.5), thresholds.action(0.0, 0.05)
('forward', 'right', None)
"""

from __future__ import annotations

import io
import math
from collections.abc import Iterator
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Final

import numpy as np
from numpy.typing import NDArray

from sbl.bags.errors import BagError
from sbl.io import MAX_MAGNITUDE

__all__ = [
    "IMAGE_ENCODINGS",
    "CommandThresholds",
    "check_image",
    "command_velocities",
    "decode_image",
    "message_time",
    "range_reading",
]

#: Raw image encodings read, and where each keeps red, green and blue (or its one grey value).
IMAGE_ENCODINGS: Final[dict[str, tuple[int, ...]]] = {
    "rgb8": (0, 1, 2),
    "rgba8": (0, 1, 2),
    "bgr8": (2, 1, 0),
    "bgra8": (2, 1, 0),
    "mono8": (0,),
}
_CHANNELS: Final = {"rgb8": 3, "bgr8": 3, "rgba8": 4, "bgra8": 4, "mono8": 1}
_COMPRESSED: Final = frozenset({"JPEG", "PNG"})
#: Pillow's modes of 8 bits a channel (or fewer: bilevel, palette), which RGB keeps exactly.
_EIGHT_BIT_MODES: Final = frozenset(
    {"1", "L", "LA", "La", "P", "PA", "RGB", "RGBA", "RGBa", "RGBX", "CMYK", "YCbCr"}
)
#: Largest image side and pixel count decoded (the project's camera bound).
MAX_SIDE: Final = 4096
MAX_PIXELS: Final = 4096 * 4096


def message_time(message: Any, received: int) -> int:
    """The message's time in nanoseconds: its header stamp if set, else ``received``."""
    header = getattr(message, "header", None)
    if header is None:
        return received
    stamp = header.stamp
    stamped = int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)
    return stamped if stamped != 0 else received


def check_image(message: Any, msgtype: str, where: str) -> tuple[int, int]:
    """Check a frame's encoding, depth, size and byte count without decoding its pixels.

    Returns:
        The frame's ``(width, height)`` in pixels.

    Raises:
        BagError: an unsupported encoding or format, more than 8 bits a channel, a size out of
            bounds, too few bytes.
    """
    if msgtype.endswith("CompressedImage"):
        with _opened(message, where) as picture:
            _check_compressed(picture, where)
            return int(picture.width), int(picture.height)
    _, height, width, _, _ = _raw_layout(message, where)
    return width, height


def decode_image(message: Any, msgtype: str, where: str) -> NDArray[np.uint8]:
    """The message's picture as an ``H×W×3`` RGB ``uint8`` array.

    Raises:
        BagError: as :func:`check_image`, or compressed data that cannot be decoded.
    """
    if msgtype.endswith("CompressedImage"):
        with _opened(message, where) as picture:
            _check_compressed(picture, where)
            try:
                return np.asarray(picture.convert("RGB"), dtype=np.uint8)
            except (OSError, ValueError, SyntaxError) as exc:
                # A truncated or damaged JPEG or PNG.
                raise BagError(f"{where}: cannot decode the compressed image ({exc})") from None
    encoding, height, width, step, channels = _raw_layout(message, where)
    data = np.asarray(message.data, dtype=np.uint8)
    rows = data[: height * step].reshape(height, step)[:, : width * channels]
    pixels = rows.reshape(height, width, channels)
    if encoding == "mono8":
        return np.repeat(pixels, 3, axis=2)
    if encoding == "rgb8":
        return pixels
    # A contiguous copy: perception reads red and green as one 16-bit word.
    return np.ascontiguousarray(pixels[:, :, list(IMAGE_ENCODINGS[encoding])])


def _raw_layout(message: Any, where: str) -> tuple[str, int, int, int, int]:
    # (encoding, height, width, step, channels) of a raw image, checked.
    encoding = str(message.encoding).lower()
    if encoding not in IMAGE_ENCODINGS:
        known = ", ".join(IMAGE_ENCODINGS)
        raise BagError(f"{where}: unsupported image encoding {message.encoding!r} (known: {known})")
    height, width, step = int(message.height), int(message.width), int(message.step)
    channels = _CHANNELS[encoding]
    _check_size(height, width, where)
    size = len(message.data)
    if step < width * channels or size < height * step:
        raise BagError(
            f"{where}: image data too short ({size} bytes for {height} rows of {step}, "
            f"{width} pixels of {channels} bytes a row)"
        )
    return encoding, height, width, step, channels


def _check_size(height: int, width: int, where: str) -> None:
    if not (0 < height <= MAX_SIDE and 0 < width <= MAX_SIDE and height * width <= MAX_PIXELS):
        raise BagError(
            f"{where}: image of {width}×{height} pixels (1 to {MAX_SIDE} a side are read)"
        )


@contextmanager
def _opened(message: Any, where: str) -> Iterator[Any]:
    # The compressed image opened by Pillow, which reads only its header until asked for pixels.
    try:
        from PIL import Image, UnidentifiedImageError
    except ImportError:
        raise BagError(
            f"{where}: decoding compressed images needs Pillow: pip install 'sbl[ros]'"
        ) from None

    data = np.asarray(message.data, dtype=np.uint8).tobytes()
    try:
        picture = Image.open(io.BytesIO(data))
    except UnidentifiedImageError:
        shown = str(message.format)[:40]
        raise BagError(
            f"{where}: cannot decode the compressed image (format {shown!r}; read: JPEG, PNG)"
        ) from None
    except (OSError, ValueError, SyntaxError, Image.DecompressionBombError) as exc:
        raise BagError(f"{where}: cannot decode the compressed image ({exc})") from None
    with picture:
        # Pillow opens a 16-bit PNG of colour as RGB (its low bytes dropped): the header says.
        if picture.format == "PNG" and data[12:16] == b"IHDR" and len(data) > 24 and data[24] > 8:
            raise BagError(
                f"{where}: a {data[24]}-bit PNG (a depth camera's?): only 8-bit images are read"
            )
        yield picture


def _check_compressed(picture: Any, where: str) -> None:
    if picture.format not in _COMPRESSED:
        raise BagError(
            f"{where}: unsupported compressed image format {picture.format or 'unknown'} "
            "(read: JPEG, PNG)"
        )
    if picture.mode not in _EIGHT_BIT_MODES:
        raise BagError(
            f"{where}: a {picture.format} image of mode {picture.mode} (a depth camera's?): "
            "only 8-bit images are read"
        )
    _check_size(picture.height, picture.width, where)


def range_reading(message: Any, msgtype: str, sector_deg: float, where: str) -> float | None:
    """The distance ahead in metres, or ``None`` for a reading that says nothing (NaN).

    Raises:
        BagError: a scan whose limits are not finite numbers, or a reading that is no distance
            (negative, infinite or beyond :data:`sbl.io.MAX_MAGNITUDE`); ``where`` (the bag, the
            topic and the message) first.
    """
    if msgtype.endswith("LaserScan"):
        value = _nearest_ahead(message, sector_deg, where)
    else:
        value = float(message.range)
        if math.isnan(value):
            return None
        if value == math.inf:
            value = float(message.max_range)
        elif value == -math.inf:
            value = float(message.min_range)
    if not 0 <= value <= MAX_MAGNITUDE:  # NaN fails too (a limit that is NaN)
        raise BagError(
            f"{where}: a range reading of {value!r} m (a distance from 0 to {MAX_MAGNITUDE:g} m "
            "is read)"
        )
    return value


def _nearest_ahead(message: Any, sector_deg: float, where: str) -> float:
    low, high = float(message.range_min), float(message.range_max)
    start, step = float(message.angle_min), float(message.angle_increment)
    if not all(math.isfinite(v) for v in (low, high, start, step)):
        raise BagError(f"{where}: a scan with limits that are not finite numbers")
    ranges = np.asarray(message.ranges, dtype=np.float64)
    angles = start + step * np.arange(ranges.size)
    # Angles folded into [-pi, pi): a scan may start anywhere.
    ahead = np.abs(np.remainder(angles + math.pi, 2 * math.pi) - math.pi)
    in_sector = ahead <= math.radians(sector_deg) / 2 + 1e-9
    valid = in_sector & np.isfinite(ranges) & (ranges >= low) & (ranges <= high)
    return float(ranges[valid].min()) if valid.any() else high


def command_velocities(message: Any, msgtype: str, where: str) -> tuple[float, float]:
    """``(linear.x, angular.z)`` of a ``Twist`` or a ``TwistStamped``.

    Raises:
        BagError: a velocity that is NaN or infinite.
    """
    twist = message.twist if msgtype.endswith("TwistStamped") else message
    linear_x, angular_z = float(twist.linear.x), float(twist.angular.z)
    if not (math.isfinite(linear_x) and math.isfinite(angular_z)):
        raise BagError(f"{where}: a command whose velocity is not a finite number")
    return linear_x, angular_z


@dataclass(frozen=True, slots=True)
class CommandThresholds:
    """How a velocity command becomes a named action (see the module docstring).

    Attributes:
        linear: forward speed, m/s, from which ``linear.x`` is a move.
        angular: turn rate, rad/s, from which ``angular.z`` is a turn.
        idle_action: the action of a command below both thresholds; ``None``: no action.
    """

    linear: float = 0.05
    angular: float = 0.1
    idle_action: str | None = None

    def action(self, linear_x: float, angular_z: float) -> str | None:
        """The action a command of these velocities is (``None``: not an action)."""
        move, turn = abs(linear_x) / self.linear, abs(angular_z) / self.angular
        if max(move, turn) < 1:
            return self.idle_action
        if move >= turn:
            return "forward" if linear_x > 0 else "backward"
        return "left" if angular_z > 0 else "right"
