"""The ``sbl`` command line: one subcommand a module, loaded only when it is used.

Every :class:`~sbl.errors.SblError`, every usage error (an unknown option, a value of the wrong
type) and every operating-system error on a file (a full disk, a folder that cannot be written)
becomes one line on standard error and exit status 2, never a traceback. SIGTERM ends a command
as Ctrl-C does, through its clean-up: no temporary file stays behind, and an output folder it did
not finish stays marked ``INCOMPLETE``; the exit status is 143.
"""

from __future__ import annotations

import importlib
import sys
from typing import Any

import click

from sbl.cli.signals import Terminated, sigterm_unwinds
from sbl.errors import SblError

__all__ = ["main"]

# name -> (module, attribute, one-line help); the module owns the command's options.
_COMMANDS: dict[str, tuple[str, str, str]] = {
    "arena": ("sbl.cli.arena_cmd", "arena", "Random walk in the arena; write blobs and pictures."),
    "learn": ("sbl.cli.learn_cmd", "learn", "Replay a recorded run and print the learned rules."),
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


def _os_error_line(exc: OSError) -> str:
    where = f"{exc.filename}: " if exc.filename is not None else ""
    return f"{where}{exc.strerror or exc}"


def main(argv: list[str] | None = None) -> Any:
    """Entry point of the ``sbl`` console script."""
    try:
        with sigterm_unwinds():
            return cli.main(args=argv, prog_name="sbl", standalone_mode=False)
    except click.exceptions.Exit as exc:
        sys.exit(exc.exit_code)
    except click.UsageError as exc:
        # One line, as every bad input ends; the usage is one --help away.
        command = exc.ctx.command_path if exc.ctx is not None else "sbl"
        message = " ".join(exc.format_message().split())
        click.echo(f"sbl: error: {message} (see '{command} --help')", err=True)
        sys.exit(2)
    except click.ClickException as exc:
        exc.show()
        sys.exit(exc.exit_code)
    except click.exceptions.Abort:
        click.echo("sbl: aborted", err=True)
        sys.exit(130)
    except SblError as exc:
        click.echo(f"sbl: error: {exc}", err=True)
        sys.exit(2)
    except OSError as exc:
        click.echo(f"sbl: error: {_os_error_line(exc)}", err=True)
        sys.exit(2)
    except Terminated:
        click.echo("sbl: terminated", err=True)
        sys.exit(143)
