"""Files written so that a crash never leaves a half-written one behind.

A file is written under a temporary name in its own folder, flushed to disk and renamed over the
target in one step. Files are read through :func:`read_text` and :func:`loads_json`, which turn
every way a file can fail to be what it claims (not UTF-8, nested thousands deep, integers of
thousands of digits, NaN, numbers beyond :data:`MAX_MAGNITUDE`) into one :class:`SblError` that
names the file. The temporary file is created with mode ``0o666`` for the kernel to narrow by
the process umask, exactly as ``open(path, "w")`` would: under the common umask ``022`` every file
comes out ``0644``, readable by the user's group.
"""

from __future__ import annotations

import json
import math
import os
import re
import secrets
from pathlib import Path
from typing import Any

from sbl.errors import SblError

__all__ = [
    "INCOMPLETE",
    "MAX_DEPTH",
    "MAX_INT_DIGITS",
    "MAX_MAGNITUDE",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_text",
    "check_depth",
    "loads_json",
    "named_os_error",
    "read_text",
    "remove_stale_temporaries",
]

INCOMPLETE = "INCOMPLETE"
"""The marker file of an output folder being written, or whose command did not finish."""

_TEMPORARY = re.compile(r"\..+\.[0-9a-f]{12}\.tmp")

MAX_DEPTH = 64
"""Deepest nesting of lists and objects that a file read by ``sbl`` may have."""

MAX_INT_DIGITS = 40
"""Most digits of an integer in a file read by ``sbl`` (a saved 128-bit generator state has 39)."""

MAX_MAGNITUDE = 1e12
"""Largest magnitude of a number in a file read by ``sbl``; beyond it, statistics overflow."""

_FLAGS = os.O_WRONLY | os.O_CREAT | os.O_EXCL | getattr(os, "O_BINARY", 0)


def _create_temporary(folder: Path, name: str) -> tuple[int, Path]:
    # tempfile.mkstemp would make the file 0600 whatever the umask; O_EXCL keeps it race-free.
    while True:
        tmp = folder / f".{name}.{secrets.token_hex(6)}.tmp"
        try:
            return os.open(tmp, _FLAGS, 0o666), tmp
        except FileExistsError:
            continue


def named_os_error(exc: OSError, filename: str) -> OSError:
    """``exc`` naming ``filename`` where it names no file (a full disk says nothing of where)."""
    if exc.filename is not None or exc.errno is None:
        return exc
    return OSError(exc.errno, exc.strerror, filename)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` via a temporary file in the same folder and an atomic rename.

    The file's mode follows the umask, as a plain ``open`` would make it.
    """
    target = Path(path)
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = _create_temporary(target.parent, target.name)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
            handle.flush()
            os.fsync(handle.fileno())
        os.replace(tmp, target)
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        # Name the file the caller asked for (a full disk says nothing of where).
        raise named_os_error(exc, os.fspath(target)) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    return target


def remove_stale_temporaries(
    folder: str | os.PathLike[str], *, recursive: bool = False
) -> list[Path]:
    """Remove the temporary files interrupted atomic writes left in ``folder``; return them.

    Only regular files named as this module names its temporaries (``.NAME.<12 hex>.tmp``) are
    touched; ``recursive`` looks in every folder below too. A missing folder has none.
    """
    root = Path(folder)
    if not root.is_dir():
        return []
    removed = []
    for path in root.rglob(".*.tmp") if recursive else root.glob(".*.tmp"):
        if _TEMPORARY.fullmatch(path.name) and path.is_file() and not path.is_symlink():
            path.unlink(missing_ok=True)
            removed.append(path)
    return removed


def atomic_write_text(path: str | os.PathLike[str], text: str) -> Path:
    """Write ``text`` (UTF-8) to ``path`` atomically."""
    return atomic_write_bytes(path, text.encode("utf-8"))


def atomic_write_json(path: str | os.PathLike[str], obj: Any, *, indent: int | None = 2) -> Path:
    """Write ``obj`` as JSON to ``path`` atomically (NaN and infinities are refused)."""
    return atomic_write_text(
        path, json.dumps(obj, indent=indent, ensure_ascii=False, allow_nan=False) + "\n"
    )


def read_text(path: str | os.PathLike[str], *, what: str, error: type[SblError]) -> str:
    """The UTF-8 text of ``path``; ``error`` naming the file (and ``what`` it is) if it has none.

    >>> import tempfile, pathlib
    >>> bad = pathlib.Path(tempfile.mkdtemp()) / "c.toml"
    >>> _ = bad.write_bytes(b"size = 1" + bytes([255]))
    >>> read_text(bad, what="config", error=SblError)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    sbl.errors.SblError: ...c.toml: the config is not UTF-8 text (bad byte at offset 8)
    """
    name = os.fspath(path)
    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        raise error(f"{name}: cannot read the {what} ({exc.strerror or exc})") from None
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(
            f"{name}: the {what} is not UTF-8 text (bad byte at offset {exc.start})"
        ) from None


def check_depth(obj: Any, *, where: str, error: type[SblError], limit: int = MAX_DEPTH) -> None:
    """Raise ``error`` if lists, tuples and dicts in ``obj`` nest deeper than ``limit``."""
    stack: list[tuple[Any, int]] = [(obj, 1)]
    while stack:
        item, depth = stack.pop()
        if isinstance(item, dict):
            children: Any = item.values()
        elif isinstance(item, list | tuple):
            children = item
        else:
            continue
        if depth > limit:
            raise error(f"{where}: nested more than {limit} levels deep")
        stack.extend((child, depth + 1) for child in children)


def _parse_int(where: str, error: type[SblError]) -> Any:
    def parse(text: str) -> int:
        if len(text.lstrip("-")) > MAX_INT_DIGITS:
            raise error(f"{where}: an integer of {len(text)} digits (at most {MAX_INT_DIGITS})")
        return int(text)

    return parse


def _parse_float(where: str, error: type[SblError], magnitude: float) -> Any:
    def parse(text: str) -> float:
        value = float(text)
        if not (math.isfinite(value) and abs(value) <= magnitude):
            raise error(f"{where}: the number {text} is beyond ±{magnitude:g}")
        return value

    return parse


def _parse_constant(where: str, error: type[SblError]) -> Any:
    def parse(text: str) -> float:
        raise error(f"{where}: {text} is not a number sbl accepts")

    return parse


def loads_json(
    text: str, *, where: str, error: type[SblError], magnitude: float = MAX_MAGNITUDE
) -> Any:
    """Parse JSON ``text``; every malformation is ``error`` with ``where`` (a file, ``file:line``).

    Refused besides invalid JSON: NaN and infinities, floats beyond ``magnitude`` (by default
    :data:`MAX_MAGNITUDE`; a saved model's second moments may pass it, so its reader checks each
    part itself), integers of more than :data:`MAX_INT_DIGITS` digits, nesting deeper than
    :data:`MAX_DEPTH`.

    >>> loads_json('{"a": [1, 2.5]}', where="x.json", error=SblError)
    {'a': [1, 2.5]}
    >>> loads_json('[NaN]', where="x.json", error=SblError)
    Traceback (most recent call last):
    sbl.errors.SblError: x.json: NaN is not a number sbl accepts
    """
    try:
        obj = json.loads(
            text,
            parse_int=_parse_int(where, error),
            parse_float=_parse_float(where, error, magnitude),
            parse_constant=_parse_constant(where, error),
        )
    except json.JSONDecodeError as exc:
        raise error(
            f"{where}: not valid JSON ({exc.msg} at line {exc.lineno} column {exc.colno})"
        ) from None
    except RecursionError:
        raise error(f"{where}: nested more than {MAX_DEPTH} levels deep") from None
    check_depth(obj, where=where, error=error)
    return obj
