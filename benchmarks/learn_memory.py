"""``sbl learn`` replays a log in memory that does not grow with the log (issue 22).

Run: ``python benchmarks/learn_memory.py [--lines 200000] [--small 20000]``. Records one random
walk of ``--lines`` actions with ``sbl arena`` (its ``frames.jsonl`` is an ``sbl learn`` log),
cuts its first ``--small`` actions off as a second log, and replays each with ``sbl learn`` in a
fresh process, printing the peak resident memory of each (``ru_maxrss``) and their ratio. The
promise: the long log's peak within 1.5x the short one's.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

_SBL = (sys.executable, "-m", "sbl")
_MEASURE = """
import resource, sys
from sbl.cli import main
try:
    main(["learn", sys.argv[1]])
except SystemExit as stop:
    code = stop.code
else:
    code = 0
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(f"{code} {peak:.1f}", file=sys.stderr)
"""


def _peak_mib(log: Path) -> tuple[float, float, str]:
    started = time.perf_counter()
    done = subprocess.run(
        [sys.executable, "-c", _MEASURE, str(log)],
        capture_output=True,
        text=True,
        check=False,
    )
    seconds = time.perf_counter() - started
    code, peak = done.stderr.strip().splitlines()[-1].split()
    if code != "0":
        raise SystemExit(f"sbl learn {log} failed: {done.stderr}")
    return float(peak), seconds, done.stdout.strip().splitlines()[-1]


def main() -> None:
    """Measure and print the two peaks."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--lines", type=int, default=200_000)
    parser.add_argument("--small", type=int, default=20_000)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="sbl-learn-memory-"))
    walk = folder / "walk"
    subprocess.run(
        [*_SBL, "arena", "--steps", str(args.lines), "--seed", str(args.seed), "--out", str(walk)],
        check=True,
        stdout=subprocess.DEVNULL,
    )
    big = walk / "frames.jsonl"
    small = folder / "small.jsonl"
    with big.open("rb") as source, small.open("wb") as target:
        for _ in range(args.small + 1):
            target.write(source.readline())
    print("| log | lines | MB | peak RSS (MiB) | seconds | sbl learn says |")
    print("| --- | --- | --- | --- | --- | --- |")
    peaks = []
    for log, lines in ((small, args.small + 1), (big, args.lines + 1)):
        peak, seconds, said = _peak_mib(log)
        peaks.append(peak)
        size = log.stat().st_size / 1e6
        print(f"| {log.name} | {lines:,} | {size:.1f} | {peak:.1f} | {seconds:.0f} | {said} |")
    ratio = peaks[1] / peaks[0]
    print(f"\npeak RSS ratio ({args.lines:,} / {args.small:,} lines): {ratio:.2f}x (at most 1.5x)")


if __name__ == "__main__":
    main()
