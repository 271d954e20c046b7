"""Opening a bag and choosing its topics: the camera, the commands and the range sensor.

A topic is chosen by its message type. Given by name, it must exist and carry a type of its kind;
not given, it is the bag's only topic of that kind, and a bag with none or several says which it
has, so the user can pick one with the option the error names.

>>> kinds = {"/cam": "sensor_msgs/msg/Image", "/cmd_vel": "geometry_msgs/msg/Twist"}
>>> choose_topic("run.bag", kinds, IMAGE, None)
'/cam'
>>> choose_topic("run.bag", kinds, RANGE, None) is None
True
"""

from __future__ import annotations

import os
import stat
import struct
from collections.abc import Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path, PurePath
from typing import Any, Final

from sbl.bags.errors import BagError
from sbl.io import read_bytes, shown

__all__ = [
    "BAG_SUFFIXES",
    "COMMAND",
    "IMAGE",
    "RANGE",
    "TopicKind",
    "bag_files",
    "bag_source",
    "choose_topic",
    "is_bag_path",
    "open_bag",
    "read_errors",
    "reason",
]

#: Files read as bags: ROS 1 bags, and ROS 2 storage files given without their folder.
BAG_SUFFIXES: Final = frozenset({".bag", ".mcap", ".db3"})


@dataclass(frozen=True, slots=True)
class TopicKind:
    """What a topic is for, and the message types that can serve.

    Attributes:
        what: the topic's job, as an error names it (``"image"``).
        option: the option that names the topic.
        types: the message types accepted, as rosbags spells them (``sensor_msgs/msg/Image``).
        required: whether a bag without such a topic is refused.
    """

    what: str
    option: str
    types: frozenset[str]
    required: bool


IMAGE: Final = TopicKind(
    "image",
    "--image-topic",
    frozenset({"sensor_msgs/msg/Image", "sensor_msgs/msg/CompressedImage"}),
    required=True,
)
COMMAND: Final = TopicKind(
    "command",
    "--cmd-topic",
    frozenset({"geometry_msgs/msg/Twist", "geometry_msgs/msg/TwistStamped"}),
    required=True,
)
RANGE: Final = TopicKind(
    "range",
    "--range-topic",
    frozenset({"sensor_msgs/msg/LaserScan", "sensor_msgs/msg/Range"}),
    required=False,
)


def _short_type(msgtype: str) -> str:
    # sensor_msgs/msg/Image is spelled sensor_msgs/Image in ROS 1 and in most documentation.
    return msgtype.replace("/msg/", "/")


def is_bag_path(path: str | os.PathLike[str]) -> bool:
    """Whether ``sbl learn`` reads ``path`` as a bag: a folder, or a ``.bag``/``.mcap``/``.db3``."""
    found = Path(path)
    return found.is_dir() or found.suffix in BAG_SUFFIXES


_STORAGE: Final = frozenset({".mcap", ".db3"})


def _regular(path: Path, what: str) -> bool:
    # Whether ``path`` (a symbolic link followed) is a regular file: False if nothing is there;
    # BagError if something else is (a FIFO would hang the reader, a device never end).
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        return False
    except OSError as exc:
        raise BagError(f"{shown(str(path))}: cannot read the {what} ({exc.strerror})") from None
    if not stat.S_ISREG(mode):
        kind = "a folder" if stat.S_ISDIR(mode) else "not a regular file"
        raise BagError(f"{shown(str(path))}: the {what} is {kind}; give a regular file")
    return True


def _named_storage(metadata: Path) -> list[Path]:
    # The storage files a metadata.yaml names, where rosbags looks for them (by name, in the
    # folder); none if it cannot be read (opening the bag then says why).
    try:
        from ruamel.yaml import YAML

        text = read_bytes(metadata, what="bag metadata", error=BagError).decode("utf-8")
        info = YAML(typ="safe").load(text)["rosbag2_bagfile_information"]
        names = [PurePath(str(name)).name for name in info["relative_file_paths"]]
    except BagError:
        raise
    except Exception:  # not ours to judge here: opening the bag reports a bad metadata
        return []
    return [metadata.parent / name for name in names if name not in ("", ".", "..")]


def bag_files(path: Path) -> list[Path]:
    """Every file of the bag at ``path``, each checked to be a regular file before it is read.

    A bag file is itself; a bag folder is its ``metadata.yaml``, the storage files that names (as
    rosbags finds them: by name, in the folder), and every other file in the folder. A FIFO, a
    device or a folder where one of them belongs is refused before anything opens it (a FIFO
    would wait for a writer forever).

    Raises:
        BagError: the bag, its ``metadata.yaml`` or one of its storage files is not a regular
            file (naming it).
    """
    if not path.is_dir():
        _regular(path, "bag")
        return [path]
    metadata = path / "metadata.yaml"
    files = [metadata] if _regular(metadata, "bag metadata") else []
    named = _named_storage(metadata) if files else []
    for storage in named:
        _regular(storage, "bag storage file")
    try:
        inside = sorted(path.iterdir())
    except OSError as exc:
        raise BagError(f"{shown(str(path))}: cannot read the bag folder ({exc.strerror})") from None
    for entry in inside:
        if entry.suffix in _STORAGE and entry != metadata:
            _regular(entry, "bag storage file")
    listed = {*files, *named}
    return [*files, *named, *(p for p in inside if p not in listed and not p.is_dir())]


def bag_source(path: Path) -> Path:
    """The path rosbags opens for ``path``: the folder with ``metadata.yaml``, or the one file.

    A ROS 2 bag folder without ``metadata.yaml`` (copied without it) is read through its one
    ``.mcap`` or ``.db3`` file.

    Raises:
        BagError: a folder that is no bag, or a file of it that is not a regular file
            (:func:`bag_files`).
    """
    bag_files(path)  # each a regular file, before rosbags opens one
    if not path.is_dir() or (path / "metadata.yaml").is_file():
        return path
    storage = sorted(p for p in path.iterdir() if p.suffix in _STORAGE and p.is_file())
    if len(storage) == 1:
        return storage[0]
    if not storage:
        raise BagError(f"{path}: not a ROS bag (a folder with metadata.yaml, .mcap or .db3)")
    names = ", ".join(p.name for p in storage)
    raise BagError(f"{path}: no metadata.yaml and several storage files ({names})")


@contextmanager
def open_bag(path: Path) -> Iterator[Any]:
    """An open :class:`rosbags.highlevel.AnyReader` of the bag at ``path``.

    Raises:
        BagError: rosbags is not installed, or the bag cannot be opened (not a bag, truncated,
            unknown message definitions).
    """
    try:
        from rosbags.highlevel import AnyReader
        from rosbags.typesys import Stores, get_typestore
    except ImportError:
        raise BagError(f"{path}: reading ROS bags needs rosbags: pip install 'sbl[ros]'") from None
    source = bag_source(path)
    # ROS 2 sqlite3 bags before Iron store no message definitions: the standard ones serve.
    try:
        reader = AnyReader([source], default_typestore=get_typestore(Stores.LATEST))
        reader.open()
    except read_errors() as exc:
        raise BagError(f"{path}: not a readable ROS bag ({reason(exc)})") from None
    try:
        yield reader
    finally:
        reader.close()


def read_errors() -> tuple[type[BaseException], ...]:
    """What reading a damaged or truncated bag raises, through rosbags or beneath it."""
    from rosbags.highlevel import AnyReaderError
    from rosbags.rosbag1 import ReaderError as Reader1Error
    from rosbags.rosbag2 import ReaderError as Reader2Error
    from rosbags.serde import SerdeError

    return (
        AnyReaderError,
        Reader1Error,
        Reader2Error,
        SerdeError,
        struct.error,
        OSError,
        EOFError,
        ValueError,
        KeyError,
        IndexError,
        # rosbags checks some of a file's structure with assert statements.
        AssertionError,
    )


def reason(exc: BaseException) -> str:
    """An exception's message on one short line."""
    text = " ".join(str(exc).split()) or type(exc).__name__
    return text if len(text) <= 160 else text[:157] + "..."


def choose_topic(
    bag: str | os.PathLike[str],
    topics: Mapping[str, str | None],
    kind: TopicKind,
    given: str | None,
) -> str | None:
    """The topic of ``kind``: ``given``, checked, or the bag's only one; ``None`` if optional.

    Args:
        bag: the bag, for the error messages.
        topics: every topic of the bag and its message type.
        kind: what the topic is for.
        given: the topic the user named, if any.

    Raises:
        BagError: ``given`` is not in the bag or has a type of another kind; no topic is given
            and the bag has none of the kind (when it is required) or several.
    """
    if given is not None:
        if given not in topics:
            listed = ", ".join(sorted(topics)) or "none"
            raise BagError(f"{bag}: {kind.option} {given}: no such topic (topics: {listed})")
        msgtype = topics[given] or "mixed types"
        if msgtype not in kind.types:
            raise BagError(
                f"{bag}: {given}: unsupported message type {_short_type(msgtype)} for the "
                f"{kind.what} topic (expected {_expected(kind)})"
            )
        return given
    candidates = sorted(name for name, msgtype in topics.items() if msgtype in kind.types)
    if len(candidates) == 1:
        return candidates[0]
    if len(candidates) > 1:
        listed = ", ".join(f"{name} ({_short_type(str(topics[name]))})" for name in candidates)
        raise BagError(
            f"{bag}: {len(candidates)} {kind.what} topics, pick one with {kind.option}: {listed}"
        )
    if not kind.required:
        return None
    present = ", ".join(
        f"{name} ({_short_type(msgtype or 'mixed types')})"
        for name, msgtype in sorted(topics.items())
    )
    raise BagError(f"{bag}: no {kind.what} topic ({_expected(kind)}); topics: {present or 'none'}")


def _expected(kind: TopicKind) -> str:
    return " or ".join(sorted(_short_type(t) for t in kind.types))
