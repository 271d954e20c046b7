"""Peak memory of a long ``sbl run``, the outputs' writing included, at two lengths (issue 32).

Run: ``python benchmarks/run_memory.py [--steps 20000,200000] [--goal hidden,visible]
[--preset arena,general] [--world NAME]``. Each measurement is a fresh process doing what ``sbl run
--faults random-sensors=1 --trials 1 --max-actions STEPS`` does (:func:`sbl.session.run_session`
streaming into a :class:`sbl.runfiles.RunFolder`, then :func:`sbl.session.write_outputs`, which
draws ``trace.png`` and ``learning.png``), on an arena whose platform no robot can stand on (radius
1 cm in a corner), so the one trial never ends; the agent is built from ``--preset`` (``arena``,
``sbl run``'s, or ``general``, ``sbl run --env``'s). It prints the process's peak resident set
size (``ru_maxrss``: the run and the writing), the resident size when the run ended, and the
seconds. The promise: the peak at the longer length at most :data:`TARGET` times the shorter's.

Long runs take a while (about 3 ms a step), so ``--extrapolate N`` also reads the growth a step
between the two lengths and gives the ratio it implies from the shorter length to ``N`` steps
(for 10^5 to 10^6: ``--steps 100000,300000 --extrapolate 1000000``; the growth a step is an upper
bound where a part of it is bounded, the arena's trace ring of 100,000 poses).

What grew: ``trace.png`` drew each trial's trace (thinned to 20,000 points) as one line, and Agg
keeps a cell for every pixel a line's outline crosses until the line is drawn; the points of a
thinned trace lie more steps apart the longer the run, so the drawn length, and the memory, grew
with it (~750 bytes a step: 119 MiB at 20,000 steps, 256 MiB at 200,000). The trace is now drawn
as lines of a bounded length (:data:`sbl.arena.topdown.LINE_LENGTH`).

Measured on this code (2 shared cores): arena preset, hidden goal 103.9 MiB at 20,000 steps and
108.0 MiB at 200,000 (1.04x, +24 bytes a step: the counts' 12 and the arena's trace ring, full at
100,000 poses); visible goal 103.6 and 107.8 MiB (1.04x); general preset, hidden goal 103.3 MiB
at 10,000 and 104.2 at 30,000 (+51 bytes a step, the trace picture still filling to its 20,000
points: 1.09x implied at 200,000). Past 100,000 steps the growth is the counts' 12 bytes a step
(about 1.1x from 10^5 to 10^6, extrapolated, not run).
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
    parser.add_argument("--steps", default="20000,200000", help="two lengths, short,long")
    parser.add_argument("--goal", default="hidden,visible", help="goals, comma-separated")
    parser.add_argument("--preset", default="arena,general", help="agent presets")
    parser.add_argument("--world", default="default", help="a world of benchmarks/worlds.py")
    parser.add_argument(
        "--extrapolate", type=int, default=None, help="also the ratio implied at this many steps"
    )
    args = parser.parse_args()
    short, long = (int(n) for n in args.steps.split(","))
    verdicts = []
    for preset in args.preset.split(","):
        for goal in args.goal.split(","):
            began = time.perf_counter()
            a = measure(short, goal, preset, args.world)
            b = measure(long, goal, preset, args.world)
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
                implied = (a["peak"] + per_step * (args.extrapolate - short) / 2**20) / a["peak"]
                line += f"; implied at {args.extrapolate:,}: {implied:.2f}x"
                ok = ok and implied <= TARGET
            verdicts.append(ok)
            print(line, flush=True)
    met = all(verdicts)
    print(f"target: peak at most {TARGET}x the shorter run's: {'met' if met else 'NOT met'}")


if __name__ == "__main__":
    main()
