"""Time ``sbl experiment all`` from scratch: the budget is 10 minutes for 10 seeds on 2 jobs.

Usage::

    python benchmarks/experiments_speed.py [--seeds 10] [--jobs 2] [--out DIR] [--agents LIST]

Runs the command line exactly as a user would (a fresh output folder, so nothing is reused),
prints the wall time and whether it is within the budget (and the CPU time, which on a shared
machine tells what the run would take alone), and writes ``speed.json`` beside the report.
``REPORT.md`` lists the time of each experiment.
"""

from __future__ import annotations

import argparse
import json
import resource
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
    cpu_before = resource.getrusage(resource.RUSAGE_CHILDREN)
    done = subprocess.run(command, check=False)
    seconds = time.perf_counter() - started
    cpu_after = resource.getrusage(resource.RUSAGE_CHILDREN)
    # CPU time of the command and the worker processes it waited for: on a machine shared with
    # other work, cpu / jobs estimates the wall time the run would take alone.
    cpu = (cpu_after.ru_utime - cpu_before.ru_utime) + (cpu_after.ru_stime - cpu_before.ru_stime)
    verdict = "PASS" if done.returncode == 0 and seconds < LIMIT_S else "FAIL"
    result = {
        "command": command[2:],
        "seconds": round(seconds, 1),
        "cpu_seconds": round(cpu, 1),
        "limit_seconds": LIMIT_S,
        "exit_status": done.returncode,
        "verdict": verdict,
    }
    (out / "speed.json").write_text(json.dumps(result, indent=2) + "\n", encoding="utf-8")
    print(
        f"{verdict}: {seconds:.0f} s wall (limit {LIMIT_S:.0f} s), {cpu:.0f} s CPU "
        f"(~{cpu / max(1, args.jobs):.0f} s on {args.jobs} idle cores); "
        f"report in {out / 'REPORT.md'}"
    )
    return 0 if verdict == "PASS" else 1


if __name__ == "__main__":
    sys.exit(main())
