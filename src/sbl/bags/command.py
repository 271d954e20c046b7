"""``sbl learn BAG``: the options of a bag, and learning from one.

``sbl learn`` hands its input here when it is a bag (:func:`~sbl.bags.topics.is_bag_path`) or
when a bag option is given; its output is that of ``sbl learn LOG.jsonl`` and one more line (one
more key, ``"bag"``, with ``--json``): what the bag held and what was dropped.
"""

from __future__ import annotations

import json
import os
import re
import secrets
from collections.abc import Callable, Iterable, Iterator, Mapping
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Final, TypeVar

import click

from sbl.adapters import parse_palette
from sbl.bags.convert import BagConversion, BagSettings
from sbl.bags.decode import CommandThresholds
from sbl.errors import ConfigError
from sbl.io import named_os_error
from sbl.learner import Learner, replay, rule_line
from sbl.learner.listing import learned_json, learned_line
from sbl.runfiles import check_output_file
from sbl.runlog import LogEntry, LogWriter

__all__ = ["BAG_OPTION_NAMES", "bag_options", "bag_options_given", "learn_bag"]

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
            type=click.FloatRange(0.0, 360.0, min_open=True),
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
            type=click.IntRange(1),
            default=defaults["min_pixels"],
            show_default=True,
            help="Smallest colour region that is a percept, in pixels.",
        ),
        click.option(
            "--linear-threshold",
            type=click.FloatRange(0.0, min_open=True),
            default=defaults["linear_threshold"],
            show_default=True,
            help="m/s of linear.x from which a command is forward or backward.",
        ),
        click.option(
            "--angular-threshold",
            type=click.FloatRange(0.0, min_open=True),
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
            type=click.FloatRange(0.0),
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
def _streamed_log(path: Path | None) -> Iterator[Callable[[LogEntry], None] | None]:
    # Lines go to a temporary file beside `path`, renamed into place only if all went well;
    # a failure to write names `path`, the file the user asked for.
    if path is None:
        yield None
        return
    temporary = path.parent / f".{path.name}.{secrets.token_hex(6)}.tmp"
    try:
        writer = LogWriter(temporary)
    except OSError as exc:
        raise named_os_error(exc, str(path)) from None

    def write(entry: LogEntry) -> None:
        try:
            writer.write_entry(entry)
        except OSError as exc:
            raise named_os_error(exc, str(path)) from None

    try:
        yield write
        writer.close()
        try:
            os.replace(temporary, path)
        except OSError as exc:
            raise named_os_error(exc, str(path)) from None
    finally:
        writer.close()
        temporary.unlink(missing_ok=True)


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

    Nothing is written unless everything succeeded: ``--log-out`` streams to a temporary file,
    renamed into place at the end, and ``--model-out`` is written last.

    Raises:
        BagError: the bag cannot be learned from.
        ConfigError: an option's value is wrong.
    """
    log_out: Path | None = options.get("log_out")
    for path, option in ((model_out, "--model-out"), (log_out, "--log-out")):
        if path is not None:
            check_output_file(path, option=option)  # before the work, not after it
    settings = _settings(options)
    learner = Learner.load(model_in) if model_in is not None else Learner()
    conversion = BagConversion(bag, settings)
    with _streamed_log(log_out) as write:
        replay(learner, _tee(conversion.entries(), write))
    report = conversion.report
    assert report is not None  # entries() ran to its end
    if model_out is not None:
        learner.save(model_out)
    # The output of `sbl learn LOG.jsonl` (sbl.cli.learn_cmd), and what the bag held.
    if as_json:
        obj = {**learned_json(learner, ascii=as_ascii), "bag": report.to_json()}
        click.echo(json.dumps(obj, ensure_ascii=False))
        return
    for rule in learner.rules:
        click.echo(rule_line(rule, ascii=as_ascii))
    click.echo(learned_line(learner))
    click.echo(report.line())
