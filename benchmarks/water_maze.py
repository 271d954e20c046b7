"""The water maze (Fig. 6a, 6b) over many seeds: SBL against the oracle and against Q-learning.

Usage::

    python benchmarks/water_maze.py [--seeds 20] [--first-seed 0] [--jobs 2] [--out FILE]

Runs ``sbl experiment fig6a`` / ``fig6b``'s very runs (:func:`sbl.experiments.watermaze.run_maze`,
9 trials, the start or the platform moved every 3, cap 300) for ``sbl`` and ``qlearning`` on each
seed, and prints per panel: SBL's median actions / oracle actions over the later trials of each
block (an unreached trial counts the cap) with a 95% bootstrap interval over seeds, trials
reached, and SBL's total actions as a share of Q-learning's on the same seeds. A benchmark: it
prints what it measured.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import Any

from joblib import Parallel, delayed

sys.path.insert(0, str(Path(__file__).parent))
from agent_quality import seed_bootstrap
from sbl.experiments.common import Job
from sbl.experiments.watermaze import WaterMazeParams, run_maze
from sbl.io import atomic_write_json

PANELS = {"fig6a": "start", "fig6b": "platform"}


def job(panel: str, agent: str, seed: int) -> dict[str, Any]:
    params = WaterMazeParams()
    started = time.process_time()
    results = run_maze(Job(panel, "", agent, seed), params, PANELS[panel])
    return {
        "panel": panel,
        "agent": agent,
        "seed": seed,
        "actions": [r.actions for r in results],
        "reached": [r.reached for r in results],
        "oracle": [r.oracle_actions for r in results],
        "seconds": time.process_time() - started,
    }


def later_ratios(run: dict[str, Any], block: int, cap: int) -> list[float]:
    return [
        (actions if reached else cap) / oracle
        for i, (actions, reached, oracle) in enumerate(
            zip(run["actions"], run["reached"], run["oracle"], strict=True)
        )
        if i % block >= 1 and oracle
    ]


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--first-seed", type=int, default=0)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--panels", default="fig6a,fig6b")
    parser.add_argument("--out", type=Path, default=None)
    args = parser.parse_args()
    params = WaterMazeParams()
    seeds = range(args.first_seed, args.first_seed + args.seeds)
    figures: dict[str, Any] = {"args": vars(args) | {"out": str(args.out)}, "panels": {}}
    for panel in args.panels.split(","):
        started = time.perf_counter()
        runs = Parallel(n_jobs=args.jobs)(
            delayed(job)(panel, agent, s) for agent in ("sbl", "qlearning") for s in seeds
        )
        sbl = [r for r in runs if r["agent"] == "sbl"]
        qlearning = [r for r in runs if r["agent"] == "qlearning"]
        median, lo, hi = seed_bootstrap(
            [later_ratios(r, params.block, params.max_actions) for r in sbl]
        )
        mine = sum(sum(r["actions"]) for r in sbl)
        theirs = sum(sum(r["actions"]) for r in qlearning)
        reached = sum(sum(r["reached"]) for r in sbl)
        trials = sum(len(r["reached"]) for r in sbl)
        figures["panels"][panel] = {
            "later_median_ratio": median,
            "interval": [lo, hi],
            "reached": reached,
            "trials": trials,
            "sbl_actions": mine,
            "qlearning_actions": theirs,
            "share_of_qlearning": mine / theirs if theirs else None,
            "runs": runs,
        }
        print(
            f"{panel} seeds {seeds.start}-{seeds.stop - 1}: sbl later trials median actions/oracle "
            f"{median:.2f} [{lo:.2f}, {hi:.2f}], reached {reached}/{trials}; sbl {mine} vs "
            f"qlearning {theirs} actions ({mine / max(1, theirs):.2f}x); "
            f"{time.perf_counter() - started:.0f} s",
            flush=True,
        )
    if args.out is not None:
        atomic_write_json(args.out, figures)
    return 0


if __name__ == "__main__":
    sys.exit(main())
