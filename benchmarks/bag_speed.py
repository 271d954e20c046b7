"""Speed and memory of ``sbl learn BAG``'s conversion: frames a second, RSS at 2,000 and 20,000.

Run: ``nice -n 10 python benchmarks/bag_speed.py [--speed-frames 400] [--memory-frames 20000]``.

Speed: an arena walk seen through a 640×480 camera is recorded as a ROS 2 MCAP bag (raw
``sensor_msgs/Image`` rgb8, ``LaserScan``, ``Twist`` at 10 Hz; ``tests/bags/bag_recordings.py``
records it), then converted as ``sbl learn BAG`` converts it (:class:`sbl.bags.BagConversion`:
read, decode, perceive, align) with the arena's palette. It prints frames a second by the wall
clock and by this process's CPU time (what one free core does: the machine is shared), and the
CPU time per frame of perception alone on the same frames. Target (issue 25): 200 frames a second.

Memory: a walk of ``--memory-frames`` frames (64×48 camera) recorded the same way is converted
with ``--log-out``-style writing to a file; the resident set size (``/proc/self/statm``) is printed
at 2,000 frames and at the end. Target: RSS at 20,000 frames at most 1.5× RSS at 2,000.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from sbl.arena.camera import Camera
from sbl.arena.config import BACKGROUND_RGB, ArenaConfig
from sbl.arena.perception import Perceiver
from sbl.bags import BagConversion, BagSettings
from sbl.runlog import LogWriter

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests" / "bags"))
from bag_recordings import record, walk

SPEED_TARGET = 200.0
MEMORY_TARGET = 1.5


def rss_mib() -> float:
    """The resident set size now, in MiB."""
    with open("/proc/self/statm", encoding="ascii") as handle:
        pages = int(handle.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def settings_for(config: ArenaConfig) -> BagSettings:
    camera = Camera(config)
    palette = {
        name: (int(r), int(g), int(b))
        for name, (r, g, b) in zip(camera.class_names[1:], camera.palette[1:], strict=True)
    }
    return BagSettings(palette=palette, background=BACKGROUND_RGB)


def speed(frames: int, folder: Path, kind: str, frames_per_step: int) -> None:
    config = ArenaConfig.from_mapping({"camera": {"width": 640, "height": 480}})
    steps = walk(seed=0, steps=max(1, frames // frames_per_step) - 1, config=config)
    frames = len(steps) * frames_per_step
    name = f"speed{frames_per_step}" + (".bag" if kind == "ros1" else f"_{kind}")
    bag = record(folder / name, kind, steps, frames_per_step=frames_per_step)  # type: ignore[arg-type]
    size = sum(p.stat().st_size for p in ([bag] if bag.is_file() else bag.iterdir()))
    conversion = BagConversion(bag, settings_for(config))
    wall, cpu = time.perf_counter(), time.process_time()
    lines = sum(1 for _ in conversion.entries())
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    report = conversion.report
    assert report is not None and report.alignment.frames == frames
    camera = Camera(config)
    perceiver = Perceiver(camera.palette, camera.class_names, config.camera.min_blob_pixels)
    alone = time.process_time()
    for step in steps:
        perceiver.perceive(step.image)
    alone = (time.process_time() - alone) / len(steps)
    camera_rate = f"{frames_per_step * 2} Hz camera, " if frames_per_step > 1 else ""
    print(
        f"speed ({kind}, 640×480 rgb8, {camera_rate}{frames} frames of which "
        f"{report.alignment.frames_used} are scenes, {size / 2**20:.0f} MiB, {lines} lines): "
        f"{frames / wall:.0f} frames/s by the wall clock, {frames / cpu:.0f} frames/s of CPU "
        f"time ({1000 * cpu / frames:.2f} ms a frame; perception alone "
        f"{1000 * alone:.2f} ms a scene); target {SPEED_TARGET:.0f}: "
        f"{'met' if frames / cpu >= SPEED_TARGET else 'NOT met'} (CPU), "
        f"{'met' if frames / wall >= SPEED_TARGET else 'not met'} (wall, load "
        f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)"
    )


def memory(frames: int, folder: Path) -> None:
    # The bag is made here, converted in a fresh process: its RSS is the conversion's alone.
    bag = record(folder / "memory", "mcap", walk(seed=1, steps=frames - 1, config=ArenaConfig()))
    size = sum(p.stat().st_size for p in bag.iterdir())
    child = [sys.executable, __file__, "--convert", str(bag), "--memory-frames", str(frames)]
    result = subprocess.run(child, capture_output=True, text=True, check=True)
    print(f"memory (mcap, 64×48, {frames} frames, {size / 2**20:.0f} MiB bag): {result.stdout}")


def convert(bag: Path, frames: int) -> None:
    conversion = BagConversion(bag, settings_for(ArenaConfig()))
    checkpoints: dict[int, float] = {}
    started = time.perf_counter()
    with LogWriter(bag.parent / "converted.jsonl") as log:
        for line, entry in enumerate(conversion.entries(), start=1):
            log.write_entry(entry)
            if line in (2_000, frames):
                checkpoints[line] = rss_mib()
    elapsed = time.perf_counter() - started
    first, last = checkpoints[2_000], checkpoints.get(frames, rss_mib())
    print(
        f"converted in {elapsed:.1f} s; RSS {first:.1f} MiB at 2,000 frames, {last:.1f} MiB at "
        f"{frames}: {last / first:.3f}× (target ≤ {MEMORY_TARGET}×: "
        f"{'met' if last / first <= MEMORY_TARGET else 'NOT met'})",
        end="",
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speed-frames", type=int, default=400)
    parser.add_argument("--memory-frames", type=int, default=20_000)
    parser.add_argument(
        "--kinds", default="mcap", help="bags for the speed figure: mcap,sqlite3,ros1"
    )
    parser.add_argument("--convert", type=Path, help=argparse.SUPPRESS)  # the memory child
    args = parser.parse_args()
    if args.convert is not None:
        convert(args.convert, args.memory_frames)
        return
    np.seterr(all="raise")
    with tempfile.TemporaryDirectory() as temporary:
        folder = Path(temporary)
        for kind in args.kinds.split(",") if args.speed_frames else []:
            # A camera at 30 Hz with an action every half second, then every frame a scene.
            speed(args.speed_frames, folder, kind, frames_per_step=15)
            speed(args.speed_frames // 2, folder, kind, frames_per_step=1)
        if args.memory_frames:
            memory(args.memory_frames, folder)


if __name__ == "__main__":
    main()
