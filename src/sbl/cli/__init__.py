"""The ``sbl`` command line: one subcommand a module, loaded only when it is used.

Every :class:`~sbl.errors.SblError`, every usage error (an unknown option, a value of the wrong
type), every operating-system error on a file (a full disk, a folder that cannot be written), a
full standard output, a missing optional module (with the extra that installs it) and running
out of memory become one line on standard error and exit status 2, never a traceback; what
cannot be printed in a message (a newline or an escape sequence in a path) is written as an
escape, so the line stays one line. A warning (:class:`~sbl.errors.SblWarning`) is one line too,
``sbl: warning: ...``. A closed pipe (``sbl learn LOG | head -1``: the reader is gone) ends the
command quietly, as it ends a Unix tool, with exit status 141 (:data:`CLOSED_PIPE_STATUS`, 128 +
SIGPIPE, what a shell reports for a tool that SIGPIPE ended); its clean-up runs and nothing more
is written to standard output. With ``--json`` (``run``, ``learn``, ``arena``, ``experiment``)
standard output holds exactly one JSON document, the last line as before, and every line for a
person goes to standard error. SIGTERM ends a command as Ctrl-C does, through its clean-up: no
temporary file stays behind, and an output folder it did not finish stays marked
``INCOMPLETE``; the exit status is 143. SIGHUP (the terminal closed) does the same, exit status
129, unless it was ignored when the command started (``nohup``).
"""

from __future__ import annotations

import codecs
import errno
import importlib
import io
import os
import signal
import sys
import warnings
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from typing import Any, TextIO

import click

from sbl.cli.signals import Terminated, sigterm_unwinds
from sbl.errors import SblError, SblWarning
from sbl.io import shown

__all__ = ["CLOSED_PIPE_STATUS", "main"]

# name -> (module, attribute, one-line help); the module owns the command's options.
_COMMANDS: dict[str, tuple[str, str, str]] = {
    "arena": ("sbl.cli.arena_cmd", "arena", "Random walk in the arena; write blobs and pictures."),
    "learn": ("sbl.cli.learn_cmd", "learn", "Replay a recorded run and print the learned rules."),
    "rules": ("sbl.cli.rules_cmd", "rules", "List a model's rules, filtered and sorted."),
    "run": ("sbl.cli.run_cmd", "run", "Learn from scratch and reach a goal (the main job)."),
    "experiment": (
        "sbl.cli.experiment_cmd",
        "experiment",
        "Reproduce one of the paper's experiments with baselines.",
    ),
}


class _LazyGroup(click.Group):
    def list_commands(self, ctx: click.Context) -> list[str]:
        return sorted(_COMMANDS)

    def get_command(self, ctx: click.Context, cmd_name: str) -> click.Command | None:
        spec = _COMMANDS.get(cmd_name)
        if spec is None:
            return None
        module_name, attr, _ = spec
        command = getattr(importlib.import_module(module_name), attr)
        assert isinstance(command, click.Command)
        return command

    def format_commands(self, ctx: click.Context, formatter: click.HelpFormatter) -> None:
        rows = [(name, spec[2]) for name, spec in sorted(_COMMANDS.items())]
        with formatter.section("Commands"):
            formatter.write_dl(rows)


@click.group(cls=_LazyGroup, context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="sbl")
def cli() -> None:
    """Surprise-Based Learning: learn a world model from surprises, then use it."""


#: The extra that installs each optional module an option may import (pyproject.toml).
_EXTRAS: dict[str, str] = {
    "minigrid": "minigrid",
    "pygame": "minigrid",
    "ray": "ray",
    "rosbags": "ros",
    "PIL": "ros",
    "stable_baselines3": "rl",
    "torch": "rl",
}


def _import_line(exc: ImportError) -> str:
    # A module that an option needs and no check of the command's named: still one line.
    extra = _EXTRAS.get((exc.name or "").split(".")[0])
    return f"{exc}" + ("" if extra is None else f': pip install "sbl[{extra}]"')


def _os_error_line(exc: OSError) -> str:
    where = f"{shown(exc.filename)}: " if exc.filename is not None else ""
    return f"{where}{exc.strerror or exc}"


class _StdoutError(Exception):
    """Writing to standard output failed (closed, full): not a file error of the command's."""

    def __init__(self, cause: OSError) -> None:
        super().__init__(cause.strerror or str(cause))
        self.cause = cause


class _NamedStdout:
    # Standard output whose write errors say they are standard output's (click would turn a
    # broken pipe into a silent exit 1, and a full disk would not name the file).
    def __init__(self, stream: TextIO) -> None:
        self._stream = stream

    def __getattr__(self, name: str) -> Any:
        return getattr(self._stream, name)

    def write(self, text: str) -> int:
        try:
            return self._stream.write(text)
        except OSError as exc:
            raise _StdoutError(exc) from None

    def flush(self) -> None:
        try:
            self._stream.flush()
        except OSError as exc:
            raise _StdoutError(exc) from None


#: The exit status when the reader of standard output has gone: 128 + SIGPIPE (13).
CLOSED_PIPE_STATUS = 141


def _stdout_line(exc: _StdoutError) -> str:
    return f"standard output: cannot write ({exc})"


def _silence_stdout() -> None:
    # Nothing more reaches the closed or full output, not even the flush at exit.
    with suppress(OSError, ValueError, AttributeError):
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, sys.__stdout__.fileno() if sys.__stdout__ else 1)


@contextmanager
def _one_line_warnings() -> Iterator[None]:
    # sbl's warnings as one line each on standard error; others as Python shows them.
    with warnings.catch_warnings():
        shown_before = warnings.showwarning

        def show(message: Any, category: type[Warning], *args: Any, **kwargs: Any) -> None:
            if issubclass(category, SblWarning):
                click.echo(f"sbl: warning: {shown(str(message))}", err=True)
            else:
                shown_before(message, category, *args, **kwargs)

        warnings.showwarning = show
        warnings.simplefilter("always", SblWarning)
        yield


def _error(line: str, status: int = 2) -> None:
    click.echo(f"sbl: error: {shown(line)}", err=True)
    sys.exit(status)


def _escapes(exc: UnicodeError) -> tuple[str, int]:
    # What standard output's encoding cannot write, as \uXXXX escapes (a character beyond the
    # BMP as its UTF-16 pair): a path stays readable, and a --json line stays the same JSON.
    if not isinstance(exc, UnicodeEncodeError):
        raise exc
    parts = []
    for char in exc.object[exc.start : exc.end]:
        code = ord(char)
        if code > 0xFFFF:
            code -= 0x10000
            parts.append(f"\\u{0xD800 + (code >> 10):04x}\\u{0xDC00 + (code & 0x3FF):04x}")
        else:
            parts.append(f"\\u{code:04x}")
    return "".join(parts), exc.end


@contextmanager
def _any_encoding(stream: Any) -> Iterator[None]:
    # Standard output in an encoding without the arrow or an accent (cp1252, ASCII) writes what
    # it cannot as escapes instead of failing; as it was, after the command.
    errors = getattr(stream, "errors", None)
    if errors != "strict" or not isinstance(stream, io.TextIOWrapper):
        yield
        return
    try:
        "\u2192\U0001f600".encode(stream.encoding)
        yield  # a Unicode encoding: nothing to escape
        return
    except (UnicodeEncodeError, LookupError):
        pass
    codecs.register_error("sbl-escape", _escapes)  # (again: the same handler)
    stream.reconfigure(errors="sbl-escape")
    try:
        yield
    finally:
        with suppress(ValueError, OSError):  # closed, or its last flush failed
            stream.reconfigure(errors=errors)


def main(argv: list[str] | None = None) -> Any:
    """Entry point of the ``sbl`` console script."""
    stdout = sys.stdout
    sys.stdout = _NamedStdout(stdout)
    try:
        with sigterm_unwinds(), _one_line_warnings(), _any_encoding(stdout):
            result = cli.main(args=argv, prog_name="sbl", standalone_mode=False)
            sys.stdout.flush()
            return result
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.UsageError as exc:
        # One line, as every bad input ends; the usage is one --help away.
        command = exc.ctx.command_path if exc.ctx is not None else "sbl"
        message = " ".join(exc.format_message().split())
        _error(f"{message} (see '{command} --help')")
    except click.ClickException as exc:
        exc.show()
        sys.exit(exc.exit_code)
    except click.exceptions.Abort:
        click.echo("sbl: aborted", err=True)
        sys.exit(130)
    except SblError as exc:
        _error(str(exc))
    except _StdoutError as exc:
        sys.stdout = stdout
        _silence_stdout()
        if exc.cause.errno == errno.EPIPE:
            # The reader is gone (`sbl learn LOG | head -1`): the end it asked for, said nothing
            # of, with the status a shell gives a Unix tool that SIGPIPE ended.
            sys.exit(CLOSED_PIPE_STATUS)
        _error(_stdout_line(exc))
    except OSError as exc:
        _error(_os_error_line(exc))
    except ImportError as exc:
        _error(_import_line(exc))
    except MemoryError:
        _error("out of memory (an input too large for this machine, or a run too long)")
    except Terminated as exc:
        named = "" if exc.signum == signal.SIGTERM else f" ({exc.name})"
        click.echo(f"sbl: terminated{named}", err=True)
        sys.exit(exc.status)
    finally:
        if isinstance(sys.stdout, _NamedStdout):
            sys.stdout = stdout
