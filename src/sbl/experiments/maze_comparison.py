"""SBL against the baselines over the water maze's panels (fig6a, fig6b), for the report.

:func:`maze_fractions` gives SBL's total actions as a fraction of each baseline's;
:func:`maze_floor` each learning baseline's against a random walk's. Both read the panels' CSV
rows and close the training section of ``REPORT.md`` (:mod:`sbl.experiments.report`).
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence

from sbl.experiments.csvio import as_float
from sbl.experiments.stats import mean_ci
from sbl.experiments.tables import fmt, markdown_table

__all__ = ["PERCEPT_LEARNERS", "maze_floor", "maze_fractions"]


def maze_fractions(panels: Mapping[str, Sequence[dict[str, str]]]) -> str:
    """SBL's total actions over each water-maze panel as a fraction of each baseline's.

    ``panels`` maps a panel's name (``fig6a``…) to its CSV rows. Totals are summed over the seeds
    both agents ran; the oracle is left out (it is the physical limit, not a learner). Ends with a
    sentence for every panel where SBL does not win; empty when no panel has SBL.
    """
    baselines: list[str] = []
    fractions: dict[tuple[str, str], float] = {}
    for panel, rows in panels.items():
        totals: dict[str, dict[str, float]] = {}
        for row in rows:
            seeds = totals.setdefault(row["agent"], {})
            seeds[row["seed"]] = seeds.get(row["seed"], 0.0) + as_float(row["actions"])
        if "sbl" not in totals:
            continue
        for agent, theirs in totals.items():
            if agent in ("sbl", "oracle"):
                continue
            if agent not in baselines:
                baselines.append(agent)
            shared = set(totals["sbl"]) & set(theirs)
            mine = sum(totals["sbl"][s] for s in shared)
            fractions[(agent, panel)] = mine / max(1.0, sum(theirs[s] for s in shared))
    if not baselines:
        return ""
    names = list(panels)
    table = [
        [agent, *(fmt(fractions.get((agent, p), math.nan), 2) for p in names)]
        for agent in baselines
    ]
    lines = [
        "SBL's total actions over the water maze as a fraction of each baseline's (same seeds; "
        "below 1: SBL needed fewer):",
        "",
        markdown_table(["baseline", *names], table),
    ]
    losses = [
        f"SBL does not win against `{agent}` in {panel}: {value:.2f}× its actions."
        for (agent, panel), value in fractions.items()
        if value >= 1.0
    ]
    return "\n".join([*lines, "", *losses] if losses else lines)


#: The baselines that see what SBL sees (percepts), not the true pose.
PERCEPT_LEARNERS: tuple[str, ...] = ("qlearning", "dynaq")


def maze_floor(panels: Mapping[str, Sequence[dict[str, str]]]) -> str:
    """Each learning baseline's total actions over each water-maze panel against ``random``'s.

    A baseline worse than a random walk is no evidence for or against SBL, so the report says
    where one is: the fraction of random's actions, and the mean difference per seed (paired: a
    seed is the same layout and world for both) with its 95% bootstrap interval. Empty without
    random.
    """
    names, table, worse = list(panels), [], []
    per_panel: dict[str, dict[str, dict[str, float]]] = {}
    for panel, rows in panels.items():
        totals: dict[str, dict[str, float]] = {}
        for row in rows:
            seeds = totals.setdefault(row["agent"], {})
            seeds[row["seed"]] = seeds.get(row["seed"], 0.0) + as_float(row["actions"])
        per_panel[panel] = totals
    learners = list(
        dict.fromkeys(
            agent
            for totals in per_panel.values()
            if "random" in totals
            for agent in totals
            if agent not in ("sbl", "random", "oracle")
        )
    )
    for agent in learners:
        cells = []
        for panel in names:
            totals = per_panel[panel]
            if agent not in totals or "random" not in totals:
                cells.append("-")
                continue
            shared = sorted(set(totals[agent]) & set(totals["random"]))
            differences = [totals[agent][s] - totals["random"][s] for s in shared]
            fraction = sum(totals[agent][s] for s in shared) / max(
                1.0, sum(totals["random"][s] for s in shared)
            )
            mean, lo, hi = mean_ci(differences)
            interval = f" [{lo:+.0f}, {hi:+.0f}]" if not math.isnan(lo) else f", n={len(shared)}"
            cell = f"{fraction:.2f} ({mean:+.0f}{interval})"
            cells.append(cell)
            if fraction > 1.0:
                worse.append(f"`{agent}` took more actions than `random` in {panel}: {cell}.")
        table.append([agent, *cells])
    if not table:
        return ""
    lines = [
        "Are the baselines sound? Each learning baseline's total actions over the water maze as a "
        "fraction of `random`'s (same seeds), and its mean difference per seed against random "
        "[95% bootstrap interval]:",
        "",
        markdown_table(["baseline", *names], table),
    ]
    if worse:
        lines += ["", *worse]
    if any(agent in text for agent in PERCEPT_LEARNERS for text in worse):
        lines += [
            "",
            "`qlearning` and `dynaq` see the percepts SBL sees, and a view stands for many "
            "places: two in five of the poses more than 0.5 m from the platform show a view also "
            "seen on it (`benchmarks/baselines_soundness.py`), so a table of views cannot point "
            "to the platform from everywhere, and in 9 trials these learners search about as a "
            "random walk does; the interval of the difference says whether they are worse. "
            "`qlearning-pose` and `dynaq-pose` learn the task: from a fixed start their late "
            "trials take about twice the oracle's actions (the same benchmark).",
        ]
    return "\n".join(lines)
