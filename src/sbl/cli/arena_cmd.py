"""``sbl arena``: a seeded random walk that writes the blobs it saw and pictures of the run.

Writes into ``--out``: ``frames.jsonl`` (one ``{"scene": ..., "action": ...}`` object a line, the
last line without ``"action"``, ``"goal": true`` where the platform signal was on),
``camera.png`` (the first and the last camera frames side by side, titled, axes in pixels) and
``topdown.png`` (the arena from above with the robot's trace, axes in metres, a legend below).
With ``--json`` standard output holds one JSON line, ``{"seed", "steps", "goal_frames",
"files": {"frames", "camera", "topdown"}}``, and the lines for a person go to standard error.
``--print-config`` prints a config file of every key with its meaning and default
(:func:`sbl.arena.config_toml.config_toml`). The walk ignores termination: it is one unbroken
run, so every line's scene is the one its action was taken in.

A bad ``--config`` (or ``--out`` that is a file, or a ``--config`` that is one of the files the
walk writes, through ``..``, symbolic or hard links) ends before any work with one line and exit
status 2. ``--steps`` is at most :data:`MAX_STEPS`; ``frames.jsonl`` is streamed to a temporary
file as the walk goes (memory does not grow with it), and every output is renamed into place
only once all are written (:class:`sbl.io.Staging`), so a failure leaves no file half-written
and the previous walk's files as they were.
"""

from __future__ import annotations

import io
import json
import math
import os
from array import array
from pathlib import Path
from typing import Any

import click
import numpy as np
from numpy.typing import NDArray

from sbl.io import Staging, create_temporary, named_os_error, shown

__all__ = ["MAX_STEPS", "OUTPUT_NAMES", "arena"]

MAX_STEPS = 1_000_000
"""Most actions of one walk (``--steps``)."""

OUTPUT_NAMES = ("frames.jsonl", "camera.png", "topdown.png")
"""The files ``sbl arena`` writes into ``--out``."""
# The trace drawn in topdown.png: at most this many points (a longer walk is thinned evenly).
_TRACE_POINTS = 20_000

# camera.png's frames are drawn about this many pixels wide each (at 110 dpi).
_PICTURE_SIDE = 400


def _png_bytes(figure: Any) -> bytes:
    buffer = io.BytesIO()
    figure.savefig(buffer, format="png", dpi=110)
    return buffer.getvalue()


def _camera_picture(
    first: NDArray[np.uint8], last: NDArray[np.uint8], steps: int, seed: int
) -> bytes:
    """The first and the last camera frames side by side, titled, axes in pixels."""
    from matplotlib.figure import Figure

    height, width = first.shape[:2]
    side = min(_PICTURE_SIDE / 100, 4.0)
    figure = Figure(figsize=(2 * side + 0.6, side * height / width + 1.1), layout="constrained")
    whens = ("before the first action", f"after {steps} actions")
    for ax, image, when in zip(figure.subplots(1, 2), (first, last), whens, strict=True):
        ax.imshow(image, interpolation="nearest")
        ax.set_title(f"camera, {when}", fontsize="medium")
        ax.set_xlabel("x (pixel column)")
        ax.set_ylabel("y (pixel row)")
    figure.suptitle(f"sbl arena: what the robot's camera saw (seed {seed})")
    return _png_bytes(figure)


def _topdown_picture(
    config: Any, positions: list[tuple[float, float]], platform: Any, steps: int, seed: int
) -> bytes:
    """The arena from above with the walk's trace, titled, axes in metres, a legend below."""
    from matplotlib.figure import Figure

    from sbl.arena.topdown import draw_arena

    figure = Figure(figsize=(5, 5.6), layout="constrained")
    ax = figure.subplots()
    platforms = [] if platform is None else [(platform[0], platform[1], config.platform_radius)]
    label = f"random walk, {steps} actions"
    draw_arena(ax, config, traces=[positions], platforms=platforms, labels=[label])
    ax.set_title(f"sbl arena: the walk from above (seed {seed})")
    return _png_bytes(figure)


def _print_config(context: click.Context, _param: click.Parameter, value: bool) -> None:
    # Eager: prints the file of every key and exits before the other options are looked at.
    if not value or context.resilient_parsing:
        return
    from sbl.arena.config_toml import config_toml

    click.echo(config_toml(), nl=False)
    context.exit(0)


@click.command("arena")
@click.option(
    "--print-config",
    is_flag=True,
    is_eager=True,
    expose_value=False,
    callback=_print_config,
    help="Print a config file of every table and key, each with its meaning and default "
    "(TOML, commented), and exit.",
)
@click.option(
    "--config",
    "config_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Arena settings (.toml or .json); the defaults otherwise.",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the env and walk.")
@click.option(
    "--steps",
    type=click.IntRange(min=0, max=MAX_STEPS),
    default=200,
    show_default=True,
    help=f"Actions to take (at most {MAX_STEPS:,}).",
)
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("sbl-out/arena"),
    show_default=True,
    help="Folder to write frames.jsonl, camera.png and topdown.png into.",
)
@click.option(
    "--json",
    "as_json",
    is_flag=True,
    help='Standard output holds one JSON line {"seed", "steps", "goal_frames", "files"}, the '
    "other lines go to standard error.",
)
def arena(config_path: Path | None, seed: int, steps: int, out: Path, as_json: bool) -> None:
    """Random walk in the arena; write the blobs seen and pictures of the run."""
    from sbl.arena.config import ArenaConfig
    from sbl.arena.env import ArenaEnv
    from sbl.errors import ConfigError
    from sbl.runfiles import check_output_folder, check_outputs_apart

    if not 0 <= seed < 2**63:
        raise ConfigError(f"--seed must be between 0 and 2**63 - 1, got {seed}")
    check_output_folder(out, option="--out")
    # No input is an output: the config is none of the files the walk writes (through `..`,
    # symbolic or hard links), checked before it is read and before any work.
    if config_path is not None:
        check_outputs_apart(
            [(f"--out {shown(str(out))}:", out / name) for name in OUTPUT_NAMES],
            [("the --config arena config", config_path)],
        )
    config = ArenaConfig.from_file(config_path) if config_path is not None else ArenaConfig()
    out.mkdir(parents=True, exist_ok=True)
    env = ArenaEnv(config, render_mode="rgb_array")
    fd, frames_tmp = create_temporary(out, "frames.jsonl")
    with Staging() as stage, os.fdopen(fd, "w", encoding="utf-8") as frames_file:
        stage.adopt(frames_tmp, out / "frames.jsonl")
        goals, first_image, xs, ys = _walk(env, seed, steps, frames_file, frames_tmp)
        frames_file.close()
        last_image = env.camera_image()

        every = max(1, math.ceil(len(xs) / _TRACE_POINTS))
        trace = [(xs[k], ys[k]) for k in range(0, len(xs), every)]
        if (len(xs) - 1) % every:
            trace.append((xs[-1], ys[-1]))
        camera_png = _camera_picture(first_image, last_image, steps, seed)
        topdown_png = _topdown_picture(config, trace, env.platform, steps, seed)
        camera = stage.write_bytes(out / "camera.png", camera_png)
        topdown = stage.write_bytes(out / "topdown.png", topdown_png)
        stage.commit()
    click.echo(f"{steps} steps, {goals} frames on the platform", err=as_json)
    files = {"frames": out / "frames.jsonl", "camera": camera, "topdown": topdown}
    for path in files.values():
        click.echo(f"wrote {shown(str(path))}", err=as_json)
    if as_json:
        obj = {"seed": seed, "steps": steps, "goal_frames": goals}
        click.echo(json.dumps({**obj, "files": {k: str(v) for k, v in files.items()}}))


def _walk(
    env: Any, seed: int, steps: int, frames: Any, frames_path: Path
) -> tuple[int, NDArray[np.uint8], array[float], array[float]]:
    # The walk, each frame written as it is seen: (frames on the platform, first image, trace).
    # The walk's choices have a generator of their own, apart from the world's noise.
    choices = np.random.default_rng([seed, 1])
    _, info = env.reset(seed=seed)
    first_image = env.camera_image()
    xs, ys = array("d", [info["pose"].x]), array("d", [info["pose"].y])
    goals = 0

    def write(record: dict[str, Any]) -> None:
        try:
            frames.write(json.dumps(record, allow_nan=False) + "\n")
        except OSError as exc:
            raise named_os_error(exc, str(frames_path)) from None

    for _ in range(steps):
        action = int(choices.integers(len(env.action_names)))
        record: dict[str, Any] = {"scene": info["scene"].to_json()}
        record["action"] = env.action_names[action]
        if info["on_platform"]:
            record["goal"] = True
            goals += 1
        write(record)
        _, _, _, _, info = env.step(action)
        xs.append(info["pose"].x)
        ys.append(info["pose"].y)
    last: dict[str, Any] = {"scene": info["scene"].to_json()}
    if info["on_platform"]:
        last["goal"] = True
        goals += 1
    write(last)
    return goals, first_image, xs, ys
