"""``sbl experiment all``: every experiment, then ``REPORT.md`` with tables, pictures and checks.

The report puts the paper's numbers beside ours and states every measured check as PASS or FAIL
with its numbers; where a figure falls short, it says so. It also times the whole run: the check
"all with 10 seeds and 2 jobs in under 10 minutes" is judged only on a run that computed
everything (a resumed run reuses stored results, so its time says nothing);
``python benchmarks/experiments_speed.py`` runs it from scratch and says where the time goes.
"""

from __future__ import annotations

import os
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from sbl.errors import ConfigError
from sbl.experiments import EXPERIMENT_NAMES, get_experiment
from sbl.experiments.outputs import mark_complete, mark_incomplete, prepare, writing
from sbl.experiments.plots import FigureFormat
from sbl.experiments.spec import Check, ExperimentResult
from sbl.experiments.sweep import check_counts, run_experiment
from sbl.experiments.tables import markdown_table
from sbl.io import atomic_write_text

__all__ = ["TIME_LIMIT_S", "run_all", "write_report"]

#: The time budget of ``all --seeds 10 --jobs 2``, seconds (``benchmarks/experiments_speed.py``).
TIME_LIMIT_S = 600.0

#: The training experiment in ``all``: its trials and most seeds. Its full size (50 trials of
#: every learner, on every seed) costs more processor time than the rest of ``all`` together,
#: most of it SBL's, which plans at every step -- ``sbl experiment training --seeds 10 --jobs 2
#: --out DIR`` then ``python benchmarks/experiments_speed.py --breakdown DIR`` shows the time per
#: agent -- so ``all`` runs fewer, and its report says so; ``sbl experiment training`` runs them
#: all.
ALL_TRAINING_TRIALS = 30
ALL_TRAINING_SEEDS = 4


def run_all(
    *,
    seeds: int,
    out: str | os.PathLike[str],
    jobs: int = 1,
    agents: Sequence[str] | None = None,
    progress: bool = True,
    params: Mapping[str, Any] | None = None,
    fresh: bool = False,
    backend: str = "joblib",
    address: str | None = None,
    formats: Sequence[str] = ("png",),
    dpi: int = 110,
    agent_settings: Mapping[str, Any] | None = None,
) -> Path:
    """Run every experiment (resuming stored results) and write ``out/REPORT.md``.

    Experiments that measure only agents outside ``agents`` (fig5a and fig5b without ``sbl``) are
    skipped and the report says so. ``params`` maps experiment names to parameters replacing
    their own (tests use tiny ones); ``fresh`` recomputes everything; ``backend`` and ``address``
    say where the runs go and ``formats`` and ``dpi`` how the figures are written
    (:func:`~sbl.experiments.sweep.run_experiment`); ``agent_settings`` go to the SBL agent of
    every experiment that runs it. ``out`` holds an
    ``INCOMPLETE`` marker (:mod:`sbl.experiments.outputs`) until ``REPORT.md`` is written.

    Returns:
        The report's path.

    Raises:
        ConfigError: as :func:`~sbl.experiments.sweep.run_experiment` does (and agent settings
            with no experiment running the SBL agent), before any work for
            bad options and an output folder that cannot be written.
    """
    check_counts(seeds, jobs)
    FigureFormat(tuple(formats), dpi)  # a bad format or dpi is refused before any work
    if agent_settings and not any(
        "sbl" in get_experiment(n).select_agents(agents) for n in EXPERIMENT_NAMES
    ):
        raise ConfigError(
            "the agent settings (--set, --agent-config) are the SBL agent's, and no experiment "
            "runs it with these --agents"
        )
    folder = prepare(out, "", files=("REPORT.md",))
    mark_incomplete(
        folder,
        "`sbl experiment all` is writing this folder, or it stopped before it finished: "
        "REPORT.md and the experiments' folders are not all there, or not up to date. Run the "
        "command again to resume from the stored runs.",
    )
    chosen_names = [n for n in EXPERIMENT_NAMES if get_experiment(n).select_agents(agents)]
    for name in chosen_names:  # every folder checked before the first experiment runs
        prepare(folder, name, files=(f"{name}.csv", "summary.md"))
    results: list[ExperimentResult] = []
    skipped = [n for n in EXPERIMENT_NAMES if n not in chosen_names]
    notes: dict[str, str] = {}
    started = time.perf_counter()
    for name in chosen_names:
        experiment = get_experiment(name)
        chosen, seeds_here = (params or {}).get(name), seeds
        if name == "training" and chosen is None:
            chosen, seeds_here, notes[name] = _training_budget(experiment.params, seeds)
        results.append(
            run_experiment(
                experiment,
                seeds=seeds_here,
                out=folder,
                jobs=jobs,
                agents=agents,
                progress=progress,
                params=chosen,
                fresh=fresh,
                backend=backend,
                address=address,
                formats=formats,
                dpi=dpi,
                agent_settings=agent_settings
                if "sbl" in experiment.select_agents(agents)
                else None,
            )
        )
    elapsed = time.perf_counter() - started
    report = write_report(
        folder, results, seeds=seeds, jobs=jobs, elapsed=elapsed, skipped=skipped, notes=notes
    )
    mark_complete(folder)
    return report


def _training_budget(params: Any, seeds: int) -> tuple[Any, int, str]:
    """The training experiment's parameters and seeds in ``all``, and the report's note on it."""
    import dataclasses

    trials = min(params.trials, ALL_TRAINING_TRIALS)
    few = min(seeds, ALL_TRAINING_SEEDS)
    note = (
        f"In `sbl experiment all` this experiment runs {trials} trials (not {params.trials}) on "
        f"seeds 0-{few - 1} (not all {seeds}), to keep `all` within its time budget; "
        f"`sbl experiment training --seeds {seeds}` runs {params.trials} trials on every seed."
    )
    return dataclasses.replace(params, trials=trials), few, note


def _timing_check(
    results: Sequence[ExperimentResult], *, seeds: int, jobs: int, elapsed: float
) -> Check:
    claim = f"`sbl experiment all --seeds 10 --jobs 2` finishes in under {TIME_LIMIT_S:.0f} s"
    reused = sum(r.reused for r in results)
    ran = sum(r.ran for r in results)
    detail = f"this run: --seeds {seeds} --jobs {jobs}, {ran} runs computed, {reused} reused, "
    detail += f"{elapsed:.0f} s"
    if reused or seeds != 10 or jobs != 2:
        return Check(claim, None, detail + " -- not the stated conditions")
    return Check(claim, elapsed < TIME_LIMIT_S, detail)


def _training_extra(results: Sequence[ExperimentResult]) -> list[str]:
    """The training section's closing: SBL and the baselines over the water maze's panels.

    SBL against each baseline, and each baseline against a random walk
    (:mod:`sbl.experiments.maze_comparison`).
    """
    from sbl.experiments.csvio import read_csv
    from sbl.experiments.maze_comparison import maze_floor, maze_fractions

    panels = {r.name: read_csv(r.csv) for r in results if r.name in ("fig6a", "fig6b")}
    texts = [maze_fractions(panels), maze_floor(panels)] if panels else []
    return [line for text in texts if text for line in ("", text)]


def write_report(
    out: Path,
    results: Sequence[ExperimentResult],
    *,
    seeds: int,
    jobs: int,
    elapsed: float,
    skipped: Sequence[str] = (),
    agents: Sequence[str] | None = None,
    notes: Mapping[str, str] | None = None,
) -> Path:
    """Write ``out/REPORT.md`` from the experiments' results.

    ``notes`` maps an experiment's name to a line to add to its section.
    """
    checks = [check for result in results for check in result.summary.checks]
    checks.append(_timing_check(results, seeds=seeds, jobs=jobs, elapsed=elapsed))
    passed = sum(c.passed is True for c in checks)
    failed = sum(c.passed is False for c in checks)
    lines = [
        "# Surprise-Based Learning: the paper's experiments, reproduced",
        "",
        "Ranasinghe & Shen (ICDL 2009), §V, in the simulated arena, with baselines on the same "
        f"worlds, seeds and fault schedules. {seeds} seeds, {jobs} worker processes, "
        f"{elapsed:.0f} s. Intervals are 95% percentile-bootstrap intervals of the mean over "
        "seeds, given for 5 seeds or more. "
        "Every table and picture is drawn from the CSV beside it.",
        "",
        f"## Checks: {passed} pass, {failed} fail, {len(checks) - passed - failed} not measured",
        "",
        *(check.line() for check in checks),
    ]
    lines += [
        "",
        markdown_table(
            ["experiment", "runs computed", "runs reused", "seconds"],
            [[r.name, r.ran, r.reused, f"{r.seconds:.0f}"] for r in results],
        ),
    ]
    if agents is not None and "sbl" not in agents:
        lines += ["", "SBL was not among the agents, so none of its checks was measured."]
    if skipped:
        lines += ["", f"Skipped (no agent they can measure was chosen): {', '.join(skipped)}."]
    for result in results:
        experiment = get_experiment(result.name)
        lines += ["", f"## {experiment.title}", ""]
        if (notes or {}).get(result.name):
            lines += [(notes or {})[result.name], ""]
        lines += [result.summary.markdown, ""]
        for plot in result.plots:
            relative = plot.relative_to(out)
            lines.append(f"![{relative.stem}]({relative.as_posix()})")
        lines.append("")
        lines.append(
            f"Data: [`{result.csv.relative_to(out).as_posix()}`]"
            f"({result.csv.relative_to(out).as_posix()})"
        )
        if result.summary.checks:
            lines += ["", *(check.line() for check in result.summary.checks)]
        if result.name == "training":
            lines += _training_extra(results)
    path = Path(out) / "REPORT.md"
    with writing("the report", path):
        return atomic_write_text(path, "\n".join(lines) + "\n")
