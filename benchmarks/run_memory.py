"""Memory and time of a long ``sbl run``: RSS and µs per step at 10⁴, 10⁵ and 10⁶ steps.

Run: ``python benchmarks/run_memory.py [--steps 1000000] [--world NAME] [--out DIR]``. It does what
``sbl run --goal hidden --faults random-sensors=1 --trials 1 --max-actions STEPS`` does (the same
:func:`sbl.session.run_session` streaming into a :class:`sbl.runfiles.RunFolder`, then
:func:`sbl.session.write_outputs`), on an arena whose platform no robot can stand on (radius 1 cm in
a corner), so the trial never ends. At every checkpoint it prints the resident set size (from
``/proc/self/statm``, Linux) and the mean time per step since the previous checkpoint. The target
(issue 12): RSS at 10⁶ steps at most 1.5× RSS at 10⁵ — the log and the trace go to disk as they are
made, the arena keeps the latest 100,000 poses of its trace (16 bytes each), and the learner's
counts take 12 bytes a step.
"""

from __future__ import annotations

import argparse
import os
import resource
import sys
import tempfile
import time
from pathlib import Path

from sbl.arena import ArenaConfig
from sbl.runfiles import RunFolder
from sbl.runner import StepRecord
from sbl.session import run_session, write_outputs

sys.path.insert(0, str(Path(__file__).parent))
from worlds import WORLDS

TARGET = 1.5


def rss_mib() -> float:
    """The resident set size now, in MiB."""
    with open("/proc/self/statm", encoding="ascii") as handle:
        pages = int(handle.read().split()[1])
    return pages * os.sysconf("SC_PAGE_SIZE") / 2**20


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=1_000_000)
    parser.add_argument("--out", type=Path, default=None, help="output folder (default: temp)")
    parser.add_argument("--world", default="default", choices=sorted(WORLDS), help="worlds.py")
    args = parser.parse_args()
    checkpoints = [n for n in (10_000, 100_000, 1_000_000) if n <= args.steps]
    if args.steps not in checkpoints:
        checkpoints.append(args.steps)
    # The world's own settings, with a platform no robot can stand on (1 cm, in a corner).
    settings = {**WORLDS[args.world], "platform": {"x": 0.05, "y": 0.05, "radius": 0.01}}
    config = ArenaConfig.from_mapping(settings, source=f"world {args.world}")
    out = args.out or Path(tempfile.mkdtemp(prefix="sbl-run-memory-"))
    rows: list[tuple[int, float, float]] = []
    last = [time.perf_counter(), 0]

    def probe(record: StepRecord) -> None:
        if record.index in checkpoints:
            now = time.perf_counter()
            per_step = (now - last[0]) / (record.index - last[1]) * 1e6
            rows.append((record.index, rss_mib(), per_step))
            print(
                f"{record.index:>9,} steps: RSS {rows[-1][1]:7.1f} MiB, {per_step:7.0f} µs/step",
                flush=True,
            )
            last[0], last[1] = now, record.index

    print(
        f"sbl run on world {args.world}, hidden goal that cannot be reached, random-sensors=1, "
        f"into {out}"
    )
    result = run_session(
        config=config,
        seed=0,
        goal="hidden",
        faults="random-sensors=1",
        trials=1,
        max_actions=args.steps,
        on_step=probe,
        folder=RunFolder(out),
    )
    assert result.folder is not None
    run_peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(f"peak RSS during the run: {run_peak:.1f} MiB")
    began = time.perf_counter()
    write_outputs(result, result.folder, config, None)
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    print(
        f"outputs written in {time.perf_counter() - began:.1f} s; peak RSS {peak:.1f} MiB "
        f"(the write phase draws the trace and the curves with matplotlib)"
    )
    print(f"rules at the end: {len(result.agent.learner.rules)}")
    by_steps = {n: rss for n, rss, _ in rows}
    if 100_000 in by_steps and 1_000_000 in by_steps:
        ratio = by_steps[1_000_000] / by_steps[100_000]
        verdict = "met" if ratio <= TARGET else "NOT met"
        print(f"RSS at 10^6 / RSS at 10^5 = {ratio:.2f} (target <= {TARGET}: {verdict})")


if __name__ == "__main__":
    main()
