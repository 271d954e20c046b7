"""One writer per output folder: an exclusive lock that ``sbl run`` and ``sbl experiment`` hold.

The lock is the file :data:`LOCK_NAME` in the folder, locked with ``flock(LOCK_EX)`` and holding
the holder's process id. A second command into the folder finds it locked and ends at once with
one :class:`~sbl.errors.ConfigError` line naming the holder. The kernel drops the lock of a
process that dies however it dies (SIGKILL, a crash), so a stale lock file, left with a dead
process's id in it, is simply taken over. Within one process the lock is re-entrant: ``sbl
experiment all`` holds its ``--out`` folder while each experiment's run takes it again.

The lock file is opened without following a symbolic link, and removed when the lock is let go
(an acquirer that finds the file it locked already removed tries again, so two never both win).
Where the file system has no locks (``ENOLCK``, ``EOPNOTSUPP``: some network file systems), or
``fcntl`` does not exist, the folder goes unlocked, as before.
"""

from __future__ import annotations

import contextlib
import errno
import os
import threading
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from sbl.errors import ConfigError
from sbl.io import shown

try:
    import fcntl
except ImportError:  # pragma: no cover - not on Linux or macOS
    fcntl = None  # type: ignore[assignment]

__all__ = ["LOCK_NAME", "FolderLock", "hold_folder", "lock_folder"]

LOCK_NAME = ".sbl-lock"
"""The lock file of an output folder being written."""

_FLAGS = os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
_UNSUPPORTED = {errno.ENOLCK, errno.EOPNOTSUPP, errno.ENOSYS, errno.EINVAL}


@dataclass
class _Held:
    fd: int | None
    path: Path
    count: int


_HELD: dict[tuple[int, int], _Held] = {}
_GUARD = threading.Lock()


class FolderLock:
    """A held lock on one folder; :meth:`release` lets it go (a second call does nothing)."""

    def __init__(self, key: tuple[int, int]) -> None:
        self.key = key
        self._released = False

    def release(self) -> None:
        """Let the lock go (the last release of this process removes the lock file)."""
        with _GUARD:
            if self._released:
                return
            self._released = True
            held = _HELD.get(self.key)
            if held is None:
                return
            held.count -= 1
            if held.count > 0:
                return
            del _HELD[self.key]
            if held.fd is not None:
                with contextlib.suppress(OSError):
                    held.path.unlink()  # still locked: nobody else can be holding this file
                os.close(held.fd)


def _holder(path: Path) -> str:
    try:
        with path.open("rb") as handle:
            text = handle.read(32).decode("ascii", "replace").strip()
    except OSError:
        return "another sbl command"
    return f"sbl process {text}" if text.isdigit() else "another sbl command"


def _try_lock(path: Path) -> int | None:
    # The descriptor of the locked file at ``path``, or None where locks do not work here.
    assert fcntl is not None
    while True:
        fd = os.open(path, _FLAGS, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            raise
        except OSError as exc:
            os.close(fd)
            if exc.errno in _UNSUPPORTED:
                return None
            raise
        try:
            same = os.path.samestat(os.fstat(fd), os.stat(path, follow_symlinks=False))
        except FileNotFoundError:
            same = False
        if same:
            return fd
        os.close(fd)  # its holder removed the file as we locked it: lock the new one


def lock_folder(folder: str | os.PathLike[str], *, option: str = "--out") -> FolderLock:
    """Take the exclusive lock of the existing ``folder``, or end with the holder named.

    Raises:
        ConfigError: another process holds the lock (naming its pid), or the lock file cannot
            be made (naming it and why).
    """
    path = Path(folder)
    info = os.stat(path)
    key = (info.st_dev, info.st_ino)
    with _GUARD:
        held = _HELD.get(key)
        if held is not None:
            held.count += 1
            return FolderLock(key)
        lock_path = path / LOCK_NAME
        fd: int | None = None
        if fcntl is not None:
            try:
                fd = _try_lock(lock_path)
            except BlockingIOError:
                raise ConfigError(
                    f"{option} {shown(os.fspath(path))}: {_holder(lock_path)} is writing this "
                    f"folder (it holds {LOCK_NAME}); wait for it to end or choose another folder"
                ) from None
            except OSError as exc:
                raise ConfigError(
                    f"{option} {shown(os.fspath(path))}: cannot lock the folder "
                    f"({shown(os.fspath(lock_path))}: {exc.strerror or exc})"
                ) from None
        if fd is not None:
            with contextlib.suppress(OSError):  # a full disk: locked all the same, pid unsaid
                os.ftruncate(fd, 0)
                os.write(fd, f"{os.getpid()}\n".encode("ascii"))
        _HELD[key] = _Held(fd, lock_path, 1)
        return FolderLock(key)


@contextlib.contextmanager
def hold_folder(folder: str | os.PathLike[str], *, option: str = "--out") -> Iterator[FolderLock]:
    """:func:`lock_folder` for the duration of a ``with`` block."""
    lock = lock_folder(folder, option=option)
    try:
        yield lock
    finally:
        lock.release()
