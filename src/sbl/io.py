"""Files written so that a crash never leaves a half-written one behind.

A file is written under a temporary name in its own folder, flushed to disk and renamed over the
target in one step. Files are read through :func:`read_text` and :func:`loads_json`, which turn
every way a file can fail to be what it claims (not UTF-8, nested thousands deep, integers of
thousands of digits, NaN, numbers beyond :data:`MAX_MAGNITUDE`) into one :class:`SblError` that
names the file. A new file is created with mode ``0o666`` for the kernel to narrow by the process
umask, exactly as ``open(path, "w")`` would (under the common umask ``022`` it comes out ``0644``);
rewriting an existing file keeps that file's mode, as ``open(path, "w")`` does. Temporaries are
created exclusively and never through a symbolic link (``O_CREAT | O_EXCL | O_NOFOLLOW``), under a
name of 48 random bits, so a link planted in the folder cannot redirect a write.

Reading is bounded: :func:`read_bytes` reads only regular files (a FIFO, a device or a folder is
one error line), at most a stated number of bytes; a leading UTF-8 byte order mark is dropped;
JSON objects with a key twice are refused naming the key. :func:`shown` escapes what cannot be
printed in a path, so that every message stays one line.
"""

from __future__ import annotations

import contextlib
import gc
import json
import math
import os
import re
import secrets
import stat
from collections.abc import Iterable, Iterator
from pathlib import Path
from typing import IO, Any

from sbl.errors import SblError

__all__ = [
    "INCOMPLETE",
    "MAX_DEPTH",
    "MAX_INT_DIGITS",
    "MAX_MAGNITUDE",
    "MAX_TEXT_BYTES",
    "Staging",
    "atomic_write_bytes",
    "atomic_write_json",
    "atomic_write_text",
    "check_depth",
    "create_exclusive",
    "create_temporary",
    "decode_utf8",
    "gc_paused",
    "iter_lines",
    "loads_json",
    "named_os_error",
    "open_regular",
    "read_bytes",
    "read_text",
    "remove_stale_temporaries",
    "shown",
    "unique_keys",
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

MAX_TEXT_BYTES = 1 << 20
"""Largest config file (and line of a log) ``sbl`` reads: 1 MiB."""

_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
_FLAGS = os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW | getattr(os, "O_BINARY", 0)
_BOM = b"\xef\xbb\xbf"


@contextlib.contextmanager
def gc_paused() -> Iterator[None]:
    """No cyclic garbage collection inside the block (as it was before, after it).

    Building millions of small objects that all stay alive (a model being read) sets the
    collector off again and again, each pass over everything built so far: paused, a model's
    load time grows with its size instead of faster (half the time for 31 MB).
    """
    was_enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if was_enabled:
            gc.enable()


def shown(path: str | bytes | os.PathLike[str]) -> str:
    r"""``path`` for a one-line message: characters that are not printable written as escapes.

    Newlines, carriage returns, escape sequences, other control characters, line and paragraph
    separators and lone surrogates all become Python escapes; printable text stays as it is.

    >>> shown("runs/a" + chr(13) + "b"), shown("été"), shown("x" + chr(27) + "[2J")
    ('runs/a\\rb', 'été', 'x\\x1b[2J')
    """
    text = os.fsdecode(path) if isinstance(path, bytes | os.PathLike) else path
    if text.isprintable():
        return text
    return "".join(c if c.isprintable() else repr(c)[1:-1] for c in text)


def create_exclusive(path: Path) -> int:
    """Create ``path`` for writing and return its descriptor; never through a symbolic link.

    The file must not exist (``O_EXCL``; a symbolic link at ``path``, dangling or not, counts as
    existing), and its mode follows the umask (``0o666`` narrowed), as ``open(path, "w")``'s would.

    Raises:
        FileExistsError: something is at ``path`` already.
    """
    return os.open(path, _FLAGS, 0o666)


def create_temporary(folder: Path, name: str, suffix: str = ".tmp") -> tuple[int, Path]:
    """A new file ``.NAME.<12 hex digits>SUFFIX`` in ``folder`` (:func:`create_exclusive`)."""
    # tempfile.mkstemp would make the file 0600 whatever the umask; O_EXCL keeps it race-free.
    while True:
        tmp = folder / f".{name}.{secrets.token_hex(6)}{suffix}"
        try:
            return create_exclusive(tmp), tmp
        except FileExistsError:
            continue


def _keep_mode(fd: int, target: Path) -> None:
    # Rewriting a file keeps its mode (as open(path, "w") does); a new one keeps the umask's.
    try:
        info = os.stat(target)
    except (FileNotFoundError, NotADirectoryError):
        return
    if stat.S_ISREG(info.st_mode):
        os.fchmod(fd, stat.S_IMODE(info.st_mode))


def named_os_error(exc: OSError, filename: str) -> OSError:
    """``exc`` naming ``filename`` where it names no file (a full disk says nothing of where)."""
    if exc.filename is not None or exc.errno is None:
        return exc
    return OSError(exc.errno, exc.strerror, filename)


def atomic_write_bytes(path: str | os.PathLike[str], data: bytes) -> Path:
    """Write ``data`` to ``path`` via a temporary file in the same folder and an atomic rename.

    A new file's mode follows the umask, as a plain ``open`` would make it; a rewritten file
    keeps its mode.
    """
    target = Path(path)
    tmp = _write_temporary(target, data)
    with _removed_on_error(tmp, target):
        os.replace(tmp, target)
    return target


@contextlib.contextmanager
def _removed_on_error(tmp: Path, target: Path) -> Iterator[None]:
    # Whatever stops the block removes the temporary file ``tmp`` and goes on; an OSError names
    # ``target``, the file the caller asked for (a full disk says nothing of where).
    try:
        yield
    except OSError as exc:
        tmp.unlink(missing_ok=True)
        raise named_os_error(exc, os.fspath(target)) from None
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise


def _write_temporary(target: Path, data: bytes | Iterable[bytes]) -> Path:
    # ``data`` (or its chunks, in order) written and flushed to disk under a temporary name next
    # to ``target``.
    try:
        target.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = create_temporary(target.parent, target.name)
    except OSError as exc:
        raise named_os_error(exc, os.fspath(target)) from None
    with _removed_on_error(tmp, target):
        _keep_mode(fd, target)
        with os.fdopen(fd, "wb") as handle:
            for chunk in (data,) if isinstance(data, bytes) else data:
                handle.write(chunk)
            handle.flush()
            os.fsync(handle.fileno())
    return tmp


class Staging:
    """Files written under temporary names, all renamed into place at once by :meth:`commit`.

    A run's outputs are staged one by one; only when the last one is written does
    :meth:`commit` rename them over the previous ones (renames take no space, so a full disk
    stops the staging, never the commit). :meth:`discard` (or leaving the ``with`` block on an
    error) removes every staged file, so a failure leaves the files already there untouched.
    Files written elsewhere (a log streamed as a run goes) join with :meth:`adopt`.
    """

    def __init__(self) -> None:
        self._moves: list[tuple[Path, Path]] = []
        self._kept: set[Path] = set()

    def write_bytes(self, path: str | os.PathLike[str], data: bytes) -> Path:
        """Stage ``data`` for ``path``; return ``path``."""
        target = Path(path)
        self._moves.append((_write_temporary(target, data), target))
        return target

    def write_text(self, path: str | os.PathLike[str], text: str) -> Path:
        """Stage ``text`` (UTF-8) for ``path``; return ``path``."""
        return self.write_bytes(path, text.encode("utf-8"))

    def write_lines(self, path: str | os.PathLike[str], lines: Iterable[str]) -> Path:
        """Stage ``lines`` (UTF-8, each ended with a newline here) for ``path``; return ``path``.

        The lines are written as they come, a few thousand at a time: a file of a line a step
        takes no memory that grows with the run.
        """

        def chunks() -> Iterator[bytes]:
            batch: list[str] = []
            for line in lines:
                batch.append(line)
                if len(batch) == 4096:
                    yield ("\n".join(batch) + "\n").encode("utf-8")
                    batch.clear()
            if batch:
                yield ("\n".join(batch) + "\n").encode("utf-8")

        target = Path(path)
        self._moves.append((_write_temporary(target, chunks()), target))
        return target

    def write_json(self, path: str | os.PathLike[str], obj: Any, *, indent: int | None = 2) -> Path:
        """Stage ``obj`` as JSON for ``path`` (NaN and infinities are refused); return ``path``."""
        text = json.dumps(obj, indent=indent, ensure_ascii=False, allow_nan=False) + "\n"
        return self.write_text(path, text)

    def adopt(self, written: Path, path: Path, *, keep: bool = False) -> Path:
        """Rename ``written`` (a file already whole) to ``path`` on commit; return ``path``.

        ``keep``: :meth:`discard` leaves ``written`` where it is (a log kept for inspection).
        """
        self._moves.append((written, path))
        if keep:
            self._kept.add(written)
        return path

    def commit(self) -> None:
        """Rename every staged file into place, in the order they were staged."""
        while self._moves:
            tmp, target = self._moves[0]
            try:
                os.replace(tmp, target)
            except OSError as exc:
                raise named_os_error(exc, os.fspath(target)) from None
            self._moves.pop(0)

    def discard(self) -> None:
        """Remove every staged file not yet renamed (those adopted with ``keep`` stay)."""
        for tmp, _ in self._moves:
            if tmp not in self._kept:
                tmp.unlink(missing_ok=True)
        self._moves.clear()

    def __enter__(self) -> Staging:
        return self

    def __exit__(self, exc_type: object, exc: object, tb: object) -> None:
        self.discard()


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


def open_regular(path: str | os.PathLike[str], *, what: str, error: type[SblError]) -> IO[bytes]:
    """Open ``path`` for reading, binary, if it is a regular file; ``error`` naming it if not.

    A FIFO, a device, a socket or a folder is refused before a byte is read (the open does not
    wait for a FIFO's writer); a symbolic link to a regular file is read as that file.

    Raises:
        error: ``PATH: cannot read the WHAT (why)`` or ``PATH: the WHAT is not a regular file``.
    """
    name = shown(os.fspath(path))
    try:
        fd = os.open(path, os.O_RDONLY | os.O_NONBLOCK | getattr(os, "O_BINARY", 0))
    except OSError as exc:
        raise error(f"{name}: cannot read the {what} ({exc.strerror or exc})") from None
    try:
        info = os.fstat(fd)
        if not stat.S_ISREG(info.st_mode):
            kind = "a folder" if stat.S_ISDIR(info.st_mode) else "not a regular file"
            raise error(f"{name}: the {what} is {kind}; give a regular file")
        os.set_blocking(fd, True)
        return os.fdopen(fd, "rb")
    except BaseException:
        os.close(fd)
        raise


def _size(size: int) -> str:
    return f"{size / (1 << 20):g} MiB" if size >= 1 << 20 else f"{size:,} bytes"


def read_bytes(
    path: str | os.PathLike[str],
    *,
    what: str,
    error: type[SblError],
    limit: int = MAX_TEXT_BYTES,
) -> bytes:
    """The bytes of the regular file ``path``, at most ``limit`` of them; ``error`` if not.

    Raises:
        error: ``path`` is not a regular file, cannot be read, or holds more than ``limit``
            bytes (the message names the file, what it is and the limit).
    """
    with open_regular(path, what=what, error=error) as handle:
        try:
            data = handle.read(limit + 1)
        except OSError as exc:
            raise error(
                f"{shown(os.fspath(path))}: cannot read the {what} ({exc.strerror})"
            ) from None
    if len(data) > limit:
        raise error(
            f"{shown(os.fspath(path))}: the {what} is larger than {_size(limit)} "
            f"(the most sbl reads)"
        )
    return data


def read_text(
    path: str | os.PathLike[str],
    *,
    what: str,
    error: type[SblError],
    limit: int = MAX_TEXT_BYTES,
) -> str:
    """The UTF-8 text of ``path``; ``error`` naming the file (and ``what`` it is) if it has none.

    Only a regular file of at most ``limit`` bytes is read (:func:`read_bytes`); a leading UTF-8
    byte order mark is dropped.

    >>> import tempfile, pathlib
    >>> bad = pathlib.Path(tempfile.mkdtemp()) / "c.toml"
    >>> _ = bad.write_bytes(b"size = 1" + bytes([255]))
    >>> read_text(bad, what="config", error=SblError)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    sbl.errors.SblError: ...c.toml: the config is not UTF-8 text (bad byte at offset 8)
    """
    data = read_bytes(path, what=what, error=error, limit=limit)
    return decode_utf8(data, where=shown(os.fspath(path)), what=what, error=error)


def decode_utf8(data: bytes, *, where: str, what: str, error: type[SblError]) -> str:
    """``data`` as UTF-8 text without a leading byte order mark; ``error`` naming ``where``."""
    start = len(_BOM) if data.startswith(_BOM) else 0
    try:
        return data[start:].decode("utf-8")
    except UnicodeDecodeError as exc:
        raise error(
            f"{where}: the {what} is not UTF-8 text (bad byte at offset {exc.start + start})"
        ) from None


def iter_lines(
    path: str | os.PathLike[str],
    *,
    what: str,
    error: type[SblError],
    limit: int = MAX_TEXT_BYTES,
) -> Iterator[tuple[int, str]]:
    """``(number, text)`` of each line of the regular file ``path``, read one line at a time.

    Lines end at a newline only (a U+2028 inside a JSON string is no line break), each holds at most
    ``limit`` bytes and is UTF-8 (a byte order mark before the first is dropped); memory does not
    grow with the file.

    Raises:
        error: naming ``path`` and the line: not a regular file, a line too long, not UTF-8.
    """
    name = shown(os.fspath(path))
    with open_regular(path, what=what, error=error) as handle:
        number = 0
        while True:
            try:
                raw = handle.readline(limit + 2)
            except OSError as exc:
                raise error(f"{name}: cannot read the {what} ({exc.strerror})") from None
            if not raw:
                return
            number += 1
            body = raw[:-1] if raw.endswith(b"\n") else raw
            if body.endswith(b"\r"):
                body = body[:-1]
            if len(body) > limit:
                raise error(
                    f"{name}:{number}: a line longer than {_size(limit)} (the most sbl reads)"
                )
            if number == 1 and body.startswith(_BOM):
                body = body[len(_BOM) :]
            yield number, decode_utf8(body, where=f"{name}:{number}", what="line", error=error)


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


def unique_keys(where: str, error: type[SblError]) -> Any:
    """An ``object_pairs_hook`` for :func:`json.loads` that refuses a key given twice."""

    def build(pairs: list[tuple[str, Any]]) -> dict[str, Any]:
        obj = dict(pairs)
        if len(obj) < len(pairs):
            seen: set[str] = set()
            for key, _ in pairs:
                if key in seen:
                    raise error(f"{shown(where)}: the key {shown(repr(key))} is given twice")
                seen.add(key)
        return obj

    return build


def loads_json(
    text: str, *, where: str, error: type[SblError], magnitude: float = MAX_MAGNITUDE
) -> Any:
    """Parse JSON ``text``; every malformation is ``error`` with ``where`` (a file, ``file:line``).

    Refused besides invalid JSON: a key given twice in one object, NaN and infinities, floats
    beyond ``magnitude`` (by default
    :data:`MAX_MAGNITUDE`; a saved model's second moments may pass it, so its reader checks each
    part itself), integers of more than :data:`MAX_INT_DIGITS` digits, nesting deeper than
    :data:`MAX_DEPTH`.

    >>> loads_json('{"a": [1, 2.5]}', where="x.json", error=SblError)
    {'a': [1, 2.5]}
    >>> loads_json('[NaN]', where="x.json", error=SblError)
    Traceback (most recent call last):
    sbl.errors.SblError: x.json: NaN is not a number sbl accepts
    """
    where = shown(where)
    if text.startswith("\ufeff"):  # a byte order mark is no part of the JSON
        text = text[1:]
    try:
        obj = json.loads(
            text,
            object_pairs_hook=unique_keys(where, error),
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
