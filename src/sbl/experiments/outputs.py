"""An experiment's output folder: checked before any work, visibly incomplete until it is whole.

:func:`prepare` refuses an output folder that cannot be written (an empty name, a path under a
file, ``/dev/null``, a dangling symbolic link, a folder without write permission, a full file
system or a file-size limit) with one :class:`~sbl.errors.ConfigError` line, before any run
starts, and removes the temporaries (``.NAME.XXXXXXXXXXXX.tmp``, of :mod:`sbl.io`'s atomic
writes) that a killed run left behind.

While an experiment runs, and whenever its run did not finish (killed, an error, a full disk),
its folder holds a file named :data:`INCOMPLETE` (as ``sbl run``'s folders do): it is written
before anything else and removed last, after the CSV, the plots and the summary. Running the
command again resumes the run from its stored runs. ``sbl experiment`` holds the ``--out``
folder's lock (:func:`holding`, :mod:`sbl.folderlock`) while it works: a second command into it
ends at once, naming the first.
"""

from __future__ import annotations

import os
import secrets
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from sbl.errors import ConfigError
from sbl.folderlock import lock_folder
from sbl.io import INCOMPLETE, atomic_write_text, create_exclusive, remove_stale_temporaries, shown

__all__ = [
    "INCOMPLETE",
    "holding",
    "is_complete",
    "mark_complete",
    "mark_incomplete",
    "prepare",
    "reason",
    "shown",
    "sweep_temporaries",
    "writing",
]


def reason(exc: OSError) -> str:
    """What went wrong in ``exc``, in the operating system's words (``No space left on device``).

    >>> reason(OSError(28, "No space left on device", "/x"))
    'No space left on device'
    """
    return exc.strerror or str(exc) or type(exc).__name__


@contextmanager
def writing(what: str, path: str | os.PathLike[str]) -> Iterator[None]:
    """Turn an :class:`OSError` of writing ``what`` to ``path`` into one :class:`ConfigError`.

    Raises:
        ConfigError: ``path: cannot write WHAT (reason)``.
    """
    try:
        yield
    except OSError as exc:
        raise ConfigError(f"{shown(path)}: cannot write {what} ({reason(exc)})") from None


def _made(out: str | os.PathLike[str], name: str) -> tuple[str, Path, bool]:
    # The folder out/name made (after the checks prepare documents); whether it was made now.
    text = os.fspath(out)
    if not text.strip():
        raise ConfigError("--out: the path is empty; give a folder (. for the current one)")
    if "\0" in text:
        raise ConfigError(f"--out {shown(text)}: a path cannot hold a NUL byte")
    root = Path(text)
    folder = root / name if name else root
    try:
        probe = root
        while not probe.exists() and probe.parent != probe:
            if probe.is_symlink():
                target = shown(os.readlink(probe))
                raise ConfigError(
                    f"--out {shown(text)}: {shown(probe)} is a dangling symbolic link (to {target})"
                )
            probe = probe.parent
        if probe.exists() and not probe.is_dir():
            where = "" if probe == root else f" ({shown(probe)} is a file)"
            raise ConfigError(f"--out {shown(text)}: not a folder{where}")
        if folder != root and folder.exists() and not folder.is_dir():
            raise ConfigError(f"--out {shown(text)}: {shown(folder)} is a file, not a folder")
        created = not folder.exists()
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        where = shown(exc.filename if exc.filename is not None else folder)
        raise ConfigError(
            f"--out {shown(text)}: cannot write into {where} ({reason(exc)})"
        ) from None
    return text, folder, created


@contextmanager
def holding(out: str | os.PathLike[str]) -> Iterator[Path]:
    """Hold the lock of the output folder ``out`` (made if need be) for the ``with`` block.

    Raises:
        ConfigError: ``out`` cannot be made or written (as :func:`prepare` says), or another
            command holds its lock (naming its pid).
    """
    _, folder, created = _made(out, "")
    try:
        lock = lock_folder(folder, option="--out")
    except ConfigError:
        if created:  # leave no empty folder behind
            with suppress(OSError):
                folder.rmdir()
        raise
    try:
        yield folder
    finally:
        lock.release()
        if created:  # a command that ended before writing anything leaves no empty folder
            with suppress(OSError):
                folder.rmdir()


def prepare(out: str | os.PathLike[str], name: str, *, files: tuple[str, ...] = ()) -> Path:
    """The folder ``out/name``, made, checked writable, cleared of stale temporaries.

    Args:
        out: the output folder (``--out``).
        name: the folder to write in it (an experiment's name; ``""``: ``out`` itself).
        files: the names of files the run will replace there; each must not be a folder.

    Returns:
        ``out/name``.

    Raises:
        ConfigError: ``out`` is empty or has a NUL byte, or ``out/name`` cannot be made or
            written (the message names ``--out``, the path and the system's reason).
    """
    text, folder, created = _made(out, name)
    try:
        for child in files:
            if (folder / child).is_dir():
                raise ConfigError(
                    f"--out {shown(text)}: {shown(folder / child)} is a folder, not a file"
                )
        _probe(folder)
        sweep_temporaries(folder, recursive=bool(name))
    except OSError as exc:
        if created:  # leave no empty folder behind
            with suppress(OSError):
                folder.rmdir()
        raise ConfigError(
            f"--out {shown(text)}: cannot write into {shown(folder)} ({reason(exc)})"
        ) from None
    return folder


def _probe(folder: Path) -> None:
    # One byte written and removed: fails as the run's first file would (permissions, a
    # read-only or full file system, a file-size limit of 0).
    probe = folder / f".write-check.{secrets.token_hex(6)}.tmp"
    fd = create_exclusive(probe)
    try:
        os.write(fd, b"\n")
    finally:
        os.close(fd)
        probe.unlink(missing_ok=True)


def sweep_temporaries(folder: Path, *, recursive: bool = True) -> int:
    """Remove the temporaries of interrupted atomic writes in ``folder``; return how many."""
    return len(remove_stale_temporaries(folder, recursive=recursive))


def mark_incomplete(folder: Path, why: str) -> None:
    """Put the :data:`INCOMPLETE` marker in ``folder``, saying ``why``.

    Raises:
        ConfigError: it cannot be written.
    """
    with writing("the INCOMPLETE marker", folder / INCOMPLETE):
        atomic_write_text(folder / INCOMPLETE, why.rstrip("\n") + "\n")


def mark_complete(folder: Path) -> None:
    """Remove ``folder``'s :data:`INCOMPLETE` marker: everything in it is written.

    Raises:
        ConfigError: it cannot be removed.
    """
    with writing("the INCOMPLETE marker (removing it)", folder / INCOMPLETE):
        (folder / INCOMPLETE).unlink(missing_ok=True)


def is_complete(folder: Path) -> bool:
    """Whether ``folder`` exists without an :data:`INCOMPLETE` marker."""
    return folder.is_dir() and not (folder / INCOMPLETE).exists()
