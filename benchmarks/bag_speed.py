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


def speed(frames: int, folder: Path, kind: str) -> None:
    config = ArenaConfig.from_mapping({"camera": {"width": 640, "height": 480}})
    steps = walk(seed=0, steps=frames - 1, config=config)
    bag = record(folder / ("speed.bag" if kind == "ros1" else f"speed_{kind}"), kind, steps)  # type: ignore[arg-type]
    size = sum(p.stat().st_size for p in ([bag] if bag.is_file() else bag.iterdir()))
    conversion = BagConversion(bag, settings_for(config))
    wall, cpu = time.perf_counter(), time.process_time()
    lines = sum(1 for _ in conversion.entries())
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    assert conversion.report is not None and conversion.report.alignment.frames == frames
    camera = Camera(config)
    perceiver = Perceiver(camera.palette, camera.class_names, config.camera.min_blob_pixels)
    alone = time.process_time()
    for step in steps:
        perceiver.perceive(step.image)
    alone = time.process_time() - alone
    print(
        f"speed ({kind}, 640×480 rgb8, {frames} frames, {size / 2**20:.0f} MiB, {lines} lines): "
        f"{frames / wall:.0f} frames/s by the wall clock, {frames / cpu:.0f} frames/s of CPU "
        f"time ({1000 * cpu / frames:.2f} ms a frame, of which perception alone "
        f"{1000 * alone / frames:.2f} ms); target {SPEED_TARGET:.0f}: "
        f"{'met' if frames / cpu >= SPEED_TARGET else 'NOT met'} (CPU), "
        f"{'met' if frames / wall >= SPEED_TARGET else 'not met'} (wall, load "
        f"{os.getloadavg()[0]:.1f} on {os.cpu_count()} cores)"
    )


def memory(frames: int, folder: Path) -> None:
    config = ArenaConfig()
    bag = record(folder / "memory", "mcap", walk(seed=1, steps=frames - 1, config=config))
    size = sum(p.stat().st_size for p in bag.iterdir())
    conversion = BagConversion(bag, settings_for(config))
    checkpoints: dict[int, float] = {}
    started = time.perf_counter()
    with LogWriter(folder / "converted.jsonl") as log:
        for line, entry in enumerate(conversion.entries(), start=1):
            log.write_entry(entry)
            if line in (2_000, frames):
                checkpoints[line] = rss_mib()
    elapsed = time.perf_counter() - started
    checkpoints.setdefault(frames, rss_mib())
    first, last = checkpoints.get(2_000, checkpoints[frames]), checkpoints[frames]
    print(
        f"memory (mcap, 64×48, {frames} frames, {size / 2**20:.0f} MiB bag, {elapsed:.1f} s): "
        f"RSS {first:.1f} MiB at 2,000 frames, {last:.1f} MiB at {frames}: "
        f"{last / first:.3f}× (target ≤ {MEMORY_TARGET}×: "
        f"{'met' if last / first <= MEMORY_TARGET else 'NOT met'})"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speed-frames", type=int, default=400)
    parser.add_argument("--memory-frames", type=int, default=20_000)
    parser.add_argument("--kinds", default="mcap", help="bags for the speed figure: mcap,sqlite3,ros1")
    args = parser.parse_args()
    np.seterr(all="raise")
    with tempfile.TemporaryDirectory() as temporary:
        folder = Path(temporary)
        for kind in args.kinds.split(",") if args.speed_frames else []:
            speed(args.speed_frames, folder, kind)
        if args.memory_frames:
            memory(args.memory_frames, folder)


if __name__ == "__main__":
    main()
