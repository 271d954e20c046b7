"""Time ``sbl experiment all`` from scratch: the budget is 10 minutes for 10 seeds on 2 jobs.

Usage::

    python benchmarks/experiments_speed.py [--seeds 10] [--jobs 2] [--out DIR] [--agents LIST]

Runs the command line exactly as a user would (a fresh output folder, so nothing is reused),
prints the wall time and whether it is within the budget, and writes ``speed.json`` beside the
report. ``REPORT.md`` lists the time of each experiment.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

LIMIT_S = 600.0


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=10)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--out", type=Path, default=None, help="default: a temporary folder")
    parser.add_argument("--agents", default=None)
    args = parser.parse_args()
    out = args.out or Path(tempfile.mkdtemp(prefix="sbl-speed-"))
    if out.exists() and any(out.iterdir()):
        print(f"{out}: not empty; give a fresh folder so nothing is reused", file=sys.stderr)
        return 2
    command = [
        sys.executable,
        "-m",
        "sbl",
        "experiment",
        "all",
        "--seeds",
        str(args.seeds),
        "--jobs",
        str(args.jobs),
        "--out",
        str(out),
        "--no-progress",
    ]
    if args.agents:
        command += ["--agents", args.agents]
    started = time.perf_counter()
    done = subprocess.run(command, check=False)
    seconds = time.perf_counter() - started
    verdict = "PASS" if done.returncode == 0 and seconds < LIMIT_S else "FAIL"
    result = {
        "command": command[2:],
        "seconds": round(seconds, 1),
        "limit_seconds": LIMIT_S,
        "exit_status": done.returncode,
        "verdict": verdict,
    }
    (out / "speed.json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    print(f"{verdict}: {seconds:.0f} s (limit {LIMIT_S:.0f} s); report in {out / 'REPORT.md'}")
    return 0 if verdict == "PASS" else 1


if __name__ == "__main__":
    sys.exit(main())
