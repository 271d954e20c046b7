"""Peak memory of a long ``sbl run``, the outputs' writing included, at several lengths (issue 32).

Run: ``python benchmarks/run_memory.py [--steps 20000,200000] [--goal hidden,visible] [--preset
arena,general] [--world NAME] [--extrapolate N]``; ``--steps`` takes two or more lengths, shortest
first (with three or more, each run is printed as it ends). Each measurement is a fresh process
doing what ``sbl run --faults random-sensors=1 --trials 1 --max-actions STEPS`` does
(:func:`sbl.session.run_session` streaming into a :class:`sbl.runfiles.RunFolder`, then
:func:`sbl.session.write_outputs`, which draws ``trace.png`` and ``learning.png``), on an arena
whose platform no robot can stand on (radius 1 cm in a corner), so the one trial never ends; the
agent is built from ``--preset`` (``arena``, ``sbl run``'s, or ``general``, ``sbl run --env``'s). It
prints the process's peak resident set size (``ru_maxrss``: the run and the writing), the resident
size when the run ended, and the seconds. The promise: the peak at the longer length at most
:data:`TARGET` times the shorter's.

Long runs take a while (about 3 ms a step), so ``--extrapolate N`` also reads the growth a step
between the two longest lengths and gives the peak it implies at ``N`` steps and its ratio to the
second longest length's peak (to the shorter's, with two lengths): for 10^5 to 10^6, ``--steps
20000,100000,200000 --extrapolate 1000000`` (past 100,000 steps the arena's trace ring of 100,000
poses is full, so the growth a step there is the one that goes on).

What grew: ``trace.png`` drew each trial's trace (thinned to 20,000 points) as one line, and Agg
keeps a cell for every pixel a line's outline crosses until the line is drawn; the points of a
thinned trace lie more steps apart the longer the run, so the drawn length, and the memory, grew
with it (~750 bytes a step: 119 MiB at 20,000 steps, 256 MiB at 200,000). The trace is now drawn as
lines of a bounded length (:data:`sbl.arena.topdown.LINE_LENGTH`).

Measured on this code (2 shared cores, ``--steps 20000,100000,200000 --extrapolate 1000000``; peaks
in MiB at 20,000, 100,000 and 200,000 steps, seconds of each run): arena preset, hidden goal 104.3,
106.3, 107.9 (1.04x from 20,000 to 200,000; 99, 405, 525 s), visible goal 102.4, 106.6, 107.9
(1.05x; 31, 103, 307 s); general preset, hidden goal 104.2, 106.4, 107.8 (1.03x; 45, 213, 667 s).
From 20,000 to 100,000 steps the peak grows 26, 55 and 29 bytes a step: the learner's counts, 12
(three C ints a step, kept for ``learning.csv`` and ``learning.png``), the arena's trace ring, 16 a
pose, full at 100,000 poses, and with the visible goal presumably the homing steps ``trace.png``
draws (at most 20,000 a trial; not traced). Past it, +17, +14 and +14 bytes a step, the counts' 12
(12 MB at 10^6): implied at 10^6, 120.9, 118.6 and 118.8 MiB, 1.14x, 1.11x and 1.12x the peak at
100,000. Measured long (the arena preset, hidden goal, one run each): 111.4 MiB at 500,000 steps
(524 s) and 115.9 at 1,000,000 (968 s): from 10^5 to 10^6, 1.09x (1.11x from 20,000), +12 and +9
bytes a step past 200,000 and 500,000, the counts' 12. The general preset with the visible goal (no
command's preset: ``sbl run --env`` hides the goal) searches 150 expansions every step, about 85 ms
a step here, so 200,000 steps would take hours: 99.3 MiB at 1,000 steps and 100.5 at 3,000 (340 s
both), the same filling of the first thousands of steps as the hidden goal's (99.3 at 500, 100.9 at
2,000), not measured further. On main at 354ad94 (the general preset's hidden goal is then the
routes goal source, its graph bounded by MAX_NODES), general preset, hidden goal: 109.9, 112.1 and
112.6 MiB at 20,000, 100,000 and 200,000 steps (1.03x; 109 s the first two, 171 s the third).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import time
from pathlib import Path

TARGET = 1.2

_MEASURE = """
import json, os, resource, sys, tempfile, time
from pathlib import Path
sys.path.insert(0, sys.argv[5])
from worlds import WORLDS
from sbl.agent.build import preset
from sbl.arena import ArenaConfig
from sbl.runfiles import RunFolder
from sbl.session import run_session, write_outputs

steps, goal, preset_name, world = int(sys.argv[1]), sys.argv[2], sys.argv[3], sys.argv[4]
settings = {**WORLDS[world], "platform": {"x": 0.05, "y": 0.05, "radius": 0.01}}
config = ArenaConfig.from_mapping(settings, source=f"world {world}")
began = time.perf_counter()
with tempfile.TemporaryDirectory(prefix="sbl-run-memory-") as out:
    result = run_session(
        config=config, seed=0, goal=goal, faults="random-sensors=1", trials=1,
        max_actions=steps, agent_config=preset(preset_name), folder=RunFolder(out),
    )
    with open("/proc/self/statm", encoding="ascii") as handle:
        after_run = int(handle.read().split()[1]) * os.sysconf("SC_PAGE_SIZE") / 2**20
    assert result.folder is not None
    write_outputs(result, result.folder, config, None)
peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
print(json.dumps({"peak": peak, "after_run": after_run, "seconds": time.perf_counter() - began,
                  "rules": len(result.agent.learner.rules)}))
"""


def measure(steps: int, goal: str, preset: str, world: str) -> dict[str, float]:
    """One run of ``steps`` actions in a fresh process: peak and end-of-run RSS (MiB), seconds."""
    here = str(Path(__file__).parent)
    done = subprocess.run(
        [sys.executable, "-c", _MEASURE, str(steps), goal, preset, world, here],
        capture_output=True,
        text=True,
        check=False,
    )
    if done.returncode != 0:
        raise SystemExit(f"the run of {steps} steps failed:\n{done.stderr}")
    result: dict[str, float] = json.loads(done.stdout.splitlines()[-1])
    return result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--steps", default="20000,200000", help="lengths, shortest first, comma-separated"
    )
    parser.add_argument("--goal", default="hidden,visible", help="goals, comma-separated")
    parser.add_argument("--preset", default="arena,general", help="agent presets")
    parser.add_argument("--world", default="default", help="a world of benchmarks/worlds.py")
    parser.add_argument(
        "--extrapolate", type=int, default=None, help="also the ratio implied at this many steps"
    )
    args = parser.parse_args()
    lengths = [int(n) for n in args.steps.split(",")]
    if len(lengths) < 2 or lengths != sorted(set(lengths)):
        parser.error("--steps: two or more different lengths, shortest first")
    short, long = lengths[0], lengths[-1]
    verdicts = []
    for preset in args.preset.split(","):
        for goal in args.goal.split(","):
            began = time.perf_counter()
            runs = []
            for steps in lengths:
                run = measure(steps, goal, preset, args.world)
                runs.append(run)
                if len(lengths) > 2:
                    print(
                        f"{preset:>7} preset, {goal:>7} goal, {steps:,} steps: peak "
                        f"{run['peak']:.1f} MiB, after the run {run['after_run']:.1f}, rules "
                        f"{run['rules']:.0f}, {run['seconds']:.0f} s",
                        flush=True,
                    )
            a, b = runs[0], runs[-1]
            ratio = b["peak"] / a["peak"]
            per_step = (b["peak"] - a["peak"]) * 2**20 / (long - short)
            line = (
                f"{preset:>7} preset, {goal:>7} goal: peak {a['peak']:6.1f} MiB at {short:,} "
                f"steps, {b['peak']:6.1f} MiB at {long:,} ({ratio:.2f}x, {per_step:+.0f} B a "
                f"step; after the run {a['after_run']:.1f} and {b['after_run']:.1f}; rules "
                f"{a['rules']:.0f} and {b['rules']:.0f}; {time.perf_counter() - began:.0f} s)"
            )
            ok = ratio <= TARGET
            if args.extrapolate is not None:
                # The growth a step between the two longest lengths: the bounded parts (the
                # arena's trace ring, the trace picture's points) are full there, at most.
                c = runs[-2]
                slope = (b["peak"] - c["peak"]) * 2**20 / (long - lengths[-2])
                base = c if len(lengths) > 2 else a
                start = lengths[-2] if len(lengths) > 2 else short
                at_n = b["peak"] + slope * (args.extrapolate - long) / 2**20
                implied = at_n / base["peak"]
                line += (
                    f"; {slope:+.0f} B a step from {lengths[-2]:,} to {long:,}, implied at "
                    f"{args.extrapolate:,}: {at_n:.1f} MiB, {implied:.2f}x {start:,}'s"
                )
                ok = ok and implied <= TARGET
            verdicts.append(ok)
            print(line, flush=True)
    met = all(verdicts)
    print(f"target: peak at most {TARGET}x the shorter run's: {'met' if met else 'NOT met'}")


if __name__ == "__main__":
    main()
