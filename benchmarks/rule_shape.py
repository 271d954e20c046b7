"""How readable the printed rules of ``sbl run`` are: nesting of negations and condition size.

Usage: ``python benchmarks/rule_shape.py [--seeds 5] [--trials 3]``

For each seed, the main job (visible goal, the default arena) and, over the rules it ends with,
the deepest negation inside a negation (``¬(¬a ∧ b)`` is 1) and the most atoms in one condition.
Prints both per seed and their maxima; asserts nothing.
"""

from __future__ import annotations

import argparse

from sbl.learner.expressions import condition_atoms, condition_depth
from sbl.session import run_session


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--trials", type=int, default=3)
    args = parser.parse_args()
    depths, atoms = [], []
    for seed in range(args.seeds):
        rules = run_session(seed=seed, trials=args.trials).agent.learner.rules
        depth = max((condition_depth(c) for r in rules for c in r.conditions), default=0)
        size = max((sum(len(condition_atoms(c)) for c in r.conditions) for r in rules), default=0)
        depths.append(depth)
        atoms.append(size)
        print(
            f"seed {seed}: {len(rules)} rules; deepest negation in a negation {depth}; "
            f"most atoms in a condition {size}",
            flush=True,
        )
    print(
        f"over {args.seeds} seeds: deepest negation in a negation {max(depths)}; "
        f"most atoms in a condition {max(atoms)}"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
