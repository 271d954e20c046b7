"""``sbl learn BAG``: the options of a bag, and learning from one.

``sbl learn`` hands its input here when it is a bag (:func:`~sbl.bags.topics.is_bag_path`) or
when a bag option is given; its output is that of ``sbl learn LOG.jsonl`` and one more line (one
more key, ``"bag"``, with ``--json``): what the bag held and what was dropped.
"""

from __future__ import annotations

import json
import math
import os
import re
import sys
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager, suppress
from pathlib import Path
from typing import Any, Final, TypeVar

import click

from sbl.adapters import parse_palette
from sbl.bags.convert import BagConversion, BagSettings
from sbl.bags.decode import CommandThresholds
from sbl.bags.topics import bag_files, is_bag_path
from sbl.errors import ConfigError
from sbl.io import Staging, create_temporary, named_os_error, shown
from sbl.learner import Learner, replay
from sbl.learner.listing import learned_json, learned_line, rule_lines
from sbl.runfiles import check_output_file, check_outputs_apart
from sbl.runlog import LogEntry, LogWriter

__all__ = [
    "BAG_OPTION_NAMES",
    "bag_options",
    "bag_options_given",
    "check_learn_paths",
    "learn_bag",
]

F = TypeVar("F", bound=Callable[..., Any])

#: The keyword names of the options :func:`bag_options` adds, with their defaults.
BAG_OPTION_NAMES: Final[dict[str, Any]] = {
    "image_topic": None,
    "cmd_topic": None,
    "range_topic": None,
    "range_sector": 10.0,
    "palette": None,
    "background": None,
    "min_pixels": 4,
    "linear_threshold": 0.05,
    "angular_threshold": 0.1,
    "idle": "none",
    "settle": None,
    "log_out": None,
}


MAX_MIN_PIXELS = 100_000_000
"""Largest ``--min-pixels``: more pixels than any camera's frame (a count option has a maximum)."""


class _FiniteFloat(click.FloatRange):
    # A float option's range, NaN and infinities refused: a NaN passes every comparison a range
    # makes (a --linear-threshold nan made 48 commands one action), and no threshold, sector or
    # settle time is infinite.
    name = "float range"

    def convert(self, value: Any, param: click.Parameter | None, ctx: click.Context | None) -> Any:
        number = click.FLOAT.convert(value, param, ctx)
        if not math.isfinite(number):
            self.fail(f"{value} is not a finite number.", param, ctx)
        return super().convert(number, param, ctx)


def bag_options(command: F) -> F:
    """Add the options of ``sbl learn BAG`` to a click command (as keyword arguments)."""
    defaults = BAG_OPTION_NAMES
    options = [
        click.option("--image-topic", help="Camera topic (default: the bag's only image topic)."),
        click.option("--cmd-topic", help="Velocity command topic (default: the only Twist one)."),
        click.option(
            "--range-topic", help="LaserScan or Range topic (default: the only one, if any)."
        ),
        click.option(
            "--range-sector",
            type=_FiniteFloat(0.0, 360.0, min_open=True),
            default=defaults["range_sector"],
            show_default=True,
            help="Degrees about straight ahead whose nearest laser return is the range.",
        ),
        click.option(
            "--palette",
            help="Colour classes NAME=#rrggbb,... (default: found in the bag's images).",
        ),
        click.option(
            "--background",
            metavar="#RRGGBB",
            help="A colour that is no percept (sky, ceiling): its pixels make no blob.",
        ),
        click.option(
            "--min-pixels",
            type=click.IntRange(1, MAX_MIN_PIXELS),
            default=defaults["min_pixels"],
            show_default=True,
            help="Smallest colour region that is a percept, in pixels (at most 10^8).",
        ),
        click.option(
            "--linear-threshold",
            type=_FiniteFloat(0.0, min_open=True),
            default=defaults["linear_threshold"],
            show_default=True,
            help="m/s of linear.x from which a command is forward or backward.",
        ),
        click.option(
            "--angular-threshold",
            type=_FiniteFloat(0.0, min_open=True),
            default=defaults["angular_threshold"],
            show_default=True,
            help="rad/s of angular.z from which a command is left or right.",
        ),
        click.option(
            "--idle",
            type=click.Choice(["none", "stop"]),
            default=defaults["idle"],
            show_default=True,
            help="A command below both thresholds: no action, or the action 'stop'.",
        ),
        click.option(
            "--settle",
            type=_FiniteFloat(0.0),
            help="Take the scene after at most this many seconds after a command ends.",
        ),
        click.option(
            "--log-out",
            type=click.Path(dir_okay=False, path_type=Path),
            help="Write the bag converted to a JSON-lines log here (replayable by sbl learn).",
        ),
    ]
    for option in reversed(options):
        command = option(command)
    return command


def bag_options_given(options: Mapping[str, Any]) -> list[str]:
    """The bag options set to other than their defaults, as ``--option`` names."""
    return [
        "--" + key.replace("_", "-")
        for key, default in BAG_OPTION_NAMES.items()
        if options.get(key, default) != default
    ]


def _colour(text: str, option: str) -> tuple[int, int, int]:
    digits = text.strip().removeprefix("#")
    if not re.fullmatch(r"[0-9a-fA-F]{6}", digits):
        raise ConfigError(f"{option}: expected a colour as #rrggbb, got {text!r}")
    return (int(digits[0:2], 16), int(digits[2:4], 16), int(digits[4:6], 16))


def _settings(options: Mapping[str, Any]) -> BagSettings:
    palette = options.get("palette")
    background = options.get("background")
    return BagSettings(
        image_topic=options.get("image_topic"),
        cmd_topic=options.get("cmd_topic"),
        range_topic=options.get("range_topic"),
        range_sector_deg=float(options.get("range_sector", 10.0)),
        palette=None if palette is None else parse_palette(palette),
        background=None if background is None else _colour(background, "--background"),
        min_pixels=int(options.get("min_pixels", 4)),
        thresholds=CommandThresholds(
            linear=float(options.get("linear_threshold", 0.05)),
            angular=float(options.get("angular_threshold", 0.1)),
            idle_action="stop" if options.get("idle") == "stop" else None,
        ),
        settle=options.get("settle"),
    )


@contextmanager
def _staged_log(path: Path | None, stage: Staging) -> Iterator[Callable[[LogEntry], None] | None]:
    # Lines go to a temporary file beside `path` (made exclusively, never through a symbolic
    # link), staged for `path` once the block ends well; a failure to write names `path`.
    if path is None:
        yield None
        return
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, temporary = create_temporary(path.parent, path.name)
    except OSError as exc:
        raise named_os_error(exc, str(path)) from None
    writer = LogWriter(temporary, handle=os.fdopen(fd, "w", encoding="utf-8", newline=""))

    def write(entry: LogEntry) -> None:
        try:
            writer.write_entry(entry)
        except OSError as exc:
            raise named_os_error(exc, str(path)) from None

    try:
        yield write
        try:
            writer.close()
        except OSError as exc:
            raise named_os_error(exc, str(path)) from None
        stage.adopt(temporary, path)
    except BaseException:
        with suppress(OSError):
            writer.close()
        temporary.unlink(missing_ok=True)
        raise


def check_learn_paths(
    source: Path, *, model_in: Path | None, model_out: Path | None, log_out: Path | None
) -> None:
    """Check ``sbl learn``'s outputs before any work: each writable, none an input or another.

    ``source`` is the log or the bag read (every file of a bag folder counts as an input, each
    checked to be a regular file, :func:`~sbl.bags.topics.bag_files`).

    Raises:
        ConfigError: an output cannot be written, is (through ``..``, symbolic or hard links) the
            log, a file of the bag, the ``--model-in`` model, or the other output.
        BagError: a file of the bag is not a regular file.
    """
    given = (("--log-out", log_out), ("--model-out", model_out))
    outputs = [(option, path) for option, path in given if path is not None]
    for option, path in outputs:
        check_output_file(path, option=option)
    inputs: list[tuple[str, Path]] = []
    if is_bag_path(source):
        inputs = [
            (
                "the input bag"
                if file == source
                else f"the file {shown(file.name)} of the input bag {shown(str(source))}",
                file,
            )
            for file in bag_files(source)
        ]
    else:
        inputs = [("the input log", source)]
    if model_in is not None:
        inputs.append(("the --model-in model", model_in))
    check_outputs_apart(outputs, inputs)


def _tee(
    entries: Iterable[LogEntry], write: Callable[[LogEntry], None] | None
) -> Iterator[LogEntry]:
    for entry in entries:
        if write is not None:
            write(entry)
        yield entry


def learn_bag(
    bag: Path,
    options: Mapping[str, Any],
    *,
    model_in: Path | None,
    model_out: Path | None,
    as_json: bool,
    as_ascii: bool,
) -> None:
    """Learn from ``bag`` read with the bag ``options``; print as ``sbl learn LOG`` does.

    Nothing is written unless everything succeeded, and then both outputs together: ``--log-out``
    streams to a temporary file and ``--model-out`` is staged beside it (:class:`sbl.io.Staging`);
    both are renamed into place only once both are whole, so a failure (a full disk) leaves the
    previous files exactly as they were. Every output is checked first
    (:func:`check_learn_paths`).

    Raises:
        BagError: the bag cannot be learned from.
        ConfigError: an option's value is wrong.
    """
    log_out: Path | None = options.get("log_out")
    # Before the work, not after it.
    check_learn_paths(bag, model_in=model_in, model_out=model_out, log_out=log_out)
    settings = _settings(options)
    learner = Learner.load(model_in) if model_in is not None else Learner()
    conversion = BagConversion(bag, settings)
    with Staging() as stage:
        with _staged_log(log_out, stage) as write:
            replay(learner, _tee(conversion.entries(), write))
        report = conversion.report
        assert report is not None  # entries() ran to its end
        if model_out is not None:
            stage.write_text(model_out, learner.dumps())
        stage.commit()  # both outputs in place together, once both are whole
    # The output of `sbl learn LOG.jsonl` (sbl.cli.learn_cmd), and what the bag held.
    if as_json:
        obj = {**learned_json(learner, ascii=as_ascii), "bag": report.to_json()}
        click.echo(json.dumps(obj, ensure_ascii=False))
        return
    for line in rule_lines(learner, ascii=as_ascii, encoding=getattr(sys.stdout, "encoding", None)):
        click.echo(line)
    click.echo(learned_line(learner))
    click.echo(report.line())
