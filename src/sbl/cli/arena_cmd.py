"""``sbl arena``: a seeded random walk that writes the blobs it saw and pictures of the run.

Writes into ``--out``: ``frames.jsonl`` (one ``{"scene": ..., "action": ...}`` object a line, the
last line without ``"action"``, ``"goal": true`` where the platform signal was on),
``camera.png`` (the first and the last camera frames side by side, upscaled) and ``topdown.png``
(the arena from above with the robot's trace). The walk ignores termination: it is one unbroken
run, so every line's scene is the one its action was taken in.

A bad ``--config`` (or ``--out`` that is a file) ends before any work with one line and exit
status 2. Every output is made in memory first and each file is written whole (atomically), so
a failure leaves no file half-written.
"""

from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import click
import numpy as np
from numpy.typing import NDArray

from sbl.io import atomic_write_bytes, atomic_write_text

__all__ = ["arena"]

_UPSCALE = 6
# camera.png's longer side is upscaled to about this many pixels at most (a 64-pixel camera: 6×).
_PICTURE_SIDE = 400


def _png_bytes(image: NDArray[np.uint8]) -> bytes:
    from matplotlib import image as mpimage

    buffer = io.BytesIO()
    mpimage.imsave(buffer, image, format="png")
    return buffer.getvalue()


def _side_by_side(first: NDArray[np.uint8], last: NDArray[np.uint8]) -> NDArray[np.uint8]:
    gap = np.full((first.shape[0], 2, 3), 255, dtype=np.uint8)
    both = np.concatenate([first, gap, last], axis=1)
    scale = max(1, min(_UPSCALE, _PICTURE_SIDE // max(first.shape[:2])))
    upscaled: NDArray[np.uint8] = np.repeat(np.repeat(both, scale, axis=0), scale, axis=1)
    return upscaled


@click.command("arena")
@click.option(
    "--config",
    "config_path",
    type=click.Path(dir_okay=False, path_type=Path),
    default=None,
    help="Arena settings (.toml or .json); the defaults otherwise.",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of the env and walk.")
@click.option(
    "--steps", type=click.IntRange(min=0), default=200, show_default=True, help="Actions to take."
)
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("arena-run"),
    show_default=True,
    help="Folder to write frames.jsonl, camera.png and topdown.png into.",
)
def arena(config_path: Path | None, seed: int, steps: int, out: Path) -> None:
    """Random walk in the arena; write the blobs seen and pictures of the run."""
    from sbl.arena.config import ArenaConfig
    from sbl.arena.env import ArenaEnv
    from sbl.errors import ConfigError
    from sbl.runfiles import check_output_folder

    if not 0 <= seed < 2**63:
        raise ConfigError(f"--seed must be between 0 and 2**63 - 1, got {seed}")
    config = ArenaConfig.from_file(config_path) if config_path is not None else ArenaConfig()
    check_output_folder(out, option="--out")
    env = ArenaEnv(config, render_mode="rgb_array")
    # The walk's choices have a generator of their own, apart from the world's noise.
    choices = np.random.default_rng([seed, 1])
    _, info = env.reset(seed=seed)
    first_image = env.camera_image()
    lines: list[str] = []
    positions = [(info["pose"].x, info["pose"].y)]
    for _ in range(steps):
        action = int(choices.integers(len(env.action_names)))
        record: dict[str, Any] = {"scene": info["scene"].to_json()}
        record["action"] = env.action_names[action]
        if info["on_platform"]:
            record["goal"] = True
        lines.append(json.dumps(record, allow_nan=False))
        _, _, _, _, info = env.step(action)
        positions.append((info["pose"].x, info["pose"].y))
    last: dict[str, Any] = {"scene": info["scene"].to_json()}
    if info["on_platform"]:
        last["goal"] = True
    lines.append(json.dumps(last, allow_nan=False))
    last_image = env.camera_image()

    from sbl.arena.topdown import topdown_image

    camera_png = _png_bytes(_side_by_side(first_image, last_image))
    topdown_png = _png_bytes(topdown_image(config, env.pose, positions, env.platform, pixels=400))
    frames = atomic_write_text(out / "frames.jsonl", "\n".join(lines) + "\n")
    camera = atomic_write_bytes(out / "camera.png", camera_png)
    topdown = atomic_write_bytes(out / "topdown.png", topdown_png)
    goals = sum(1 for line in lines if '"goal": true' in line)
    click.echo(f"{steps} steps, {goals} frames on the platform")
    for path in (frames, camera, topdown):
        click.echo(f"wrote {path}")
