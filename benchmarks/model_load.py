"""A model's load time and memory grow in proportion to its size (issue 22).

Run: ``python benchmarks/model_load.py [--sizes 4 8 16 32]``. Learns a model of a few hundred
rules from random scenes, writes copies of it with its rules repeated (new ids) to about each
size in MB, loads each with ``Learner.load`` in a fresh process and prints the seconds, the peak
resident memory above an empty load's, and both per MB of model. Models are at most
``sbl.learner.model_io.MAX_MODEL_BYTES`` (64 MiB).
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
from pathlib import Path

import numpy as np

from sbl.learner import Learner
from sbl.percepts import Scene

_MEASURE = """
import resource, sys, time
from sbl.learner import Learner
started = time.perf_counter()
learner = Learner.load(sys.argv[1]) if sys.argv[1] != "-" else Learner()
seconds = time.perf_counter() - started
print(len(learner.rules), seconds, resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024)
"""


def _seed_model(path: Path, steps: int = 4000) -> dict[str, object]:
    rng = np.random.default_rng(0)

    def scene() -> Scene:
        return Scene.from_json(
            {
                f"p{int(rng.integers(0, 40))}": {
                    "size": float(rng.integers(1, 100)),
                    "x": float(rng.integers(0, 64)),
                    "y": float(rng.integers(0, 48)),
                }
                for _ in range(3)
            }
        )

    learner = Learner()
    before = scene()
    for k in range(steps):
        after = scene()
        learner.observe(before, ("forward", "left", "right")[k % 3], after)
        before = after
    learner.save(path)
    loaded: dict[str, object] = json.loads(path.read_text(encoding="utf-8"))
    return loaded


def _grown(model: dict[str, object], copies: int, path: Path) -> None:
    rules = model["rules"]
    state = model["state"]
    assert isinstance(rules, list) and isinstance(state, dict)
    step = state["next_id"]
    out = []
    for c in range(copies):
        for rule in rules:
            copy = dict(rule, id=rule["id"] + c * step)
            if copy["sibling"] is not None:
                copy["sibling"] = rule["sibling"] + c * step
            out.append(copy)
    head = {**model, "state": {**state, "next_id": step * copies}}
    keys = ("format", "version", "config", "state")
    text = ",\n".join(f"{json.dumps(k)}: {json.dumps(head[k])}" for k in keys)
    path.write_text(
        "{" + text + ',\n"rules": [\n' + ",\n".join(json.dumps(r) for r in out) + "\n]}\n",
        encoding="utf-8",
    )


def _load(path: str) -> tuple[int, float, float]:
    done = subprocess.run(
        [sys.executable, "-c", _MEASURE, path], capture_output=True, text=True, check=True
    )
    rules, seconds, peak = done.stdout.split()
    return int(rules), float(seconds), float(peak)


def main() -> None:
    """Measure and print one row a size."""
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--sizes", type=float, nargs="+", default=[4, 8, 16, 32])
    args = parser.parse_args()
    folder = Path(tempfile.mkdtemp(prefix="sbl-model-load-"))
    model = _seed_model(folder / "seed.json")
    seed_mb = (folder / "seed.json").stat().st_size / 1e6
    _, _, empty = _load("-")
    print("| model MB | rules | seconds | s per MB | peak RSS above empty (MiB) | MiB per MB |")
    print("| --- | --- | --- | --- | --- | --- |")
    for size in args.sizes:
        path = folder / f"model-{size:g}.json"
        _grown(model, max(1, round(size / seed_mb)), path)
        mb = path.stat().st_size / 1e6
        rules, seconds, peak = _load(str(path))
        extra = peak - empty
        print(
            f"| {mb:.1f} | {rules:,} | {seconds:.2f} | {seconds / mb:.3f} | {extra:.0f} "
            f"| {extra / mb:.1f} |"
        )


if __name__ == "__main__":
    main()
