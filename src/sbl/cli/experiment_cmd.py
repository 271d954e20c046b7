"""``sbl experiment NAME``: reproduce one of the paper's experiments (or ``all``) with baselines.

Every failure is one line on standard error and exit status 2: bad options (``--seeds`` outside
1..10000, ``--jobs`` outside 1..1024, an empty ``--out``), an output folder that cannot be
written (checked before any work starts) or fills up on the way, a stored run that is not valid.
SIGTERM ends the command as Ctrl-C does, through its clean-up: workers stopped, temporary files
removed, the output folder left marked ``INCOMPLETE`` (:mod:`sbl.experiments.outputs`); its exit
status is 143, and running the command again resumes from the stored runs. With ``--json``
standard output holds one JSON line (where the outputs went and the checks' verdicts), and the
lines for a person go to standard error.
"""

from __future__ import annotations

import json
import sys
from pathlib import Path
from typing import Any

import click

from sbl.baselines import AGENTS, parse_agents
from sbl.cli.signals import Terminated, sigterm_unwinds
from sbl.errors import ConfigError
from sbl.experiments import EXPERIMENT_NAMES, get_experiment
from sbl.experiments.backends import BACKENDS
from sbl.experiments.outputs import holding, reason, shown
from sbl.experiments.plots import FigureFormat, parse_formats
from sbl.experiments.sweep import MAX_JOBS, MAX_SEEDS, run_experiment

__all__ = ["experiment"]


@click.command(
    "experiment",
    help=(
        "Reproduce an experiment of the paper: "
        + ", ".join(EXPERIMENT_NAMES)
        + ", or all (every one and REPORT.md). Each writes a CSV and its figures (PNG, PDF or "
        "SVG) into OUT/NAME/; "
        "finished runs are reused when the command is run again."
    ),
)
@click.argument("name")
@click.option(
    "--seeds",
    default=10,
    show_default=True,
    type=int,
    help=f"Seeds 0..K-1, K from 1 to {MAX_SEEDS}.",
)
@click.option(
    "--jobs",
    default=1,
    show_default=True,
    type=int,
    help=f"Runs at once (1 to {MAX_JOBS}): worker processes (joblib), or tasks on the Ray "
    "cluster (ray).",
)
@click.option(
    "--backend",
    default="joblib",
    show_default=True,
    type=click.Choice(BACKENDS),
    help="Where the runs go: local processes (joblib), or a Ray cluster (ray, an optional extra: "
    'pip install -e ".[ray]"). Both write the same files and reuse each other\'s runs.',
)
@click.option(
    "--address",
    default=None,
    help="With --backend ray: the cluster, 'auto' (the one this machine is part of), HOST:PORT "
    "or ray://HOST:PORT (Ray Client); default: start a local Ray instance of --jobs CPUs. "
    "Connect only to clusters you trust: their results are unpickled here.",
)
@click.option(
    "--out",
    default="sbl-out/experiments",
    show_default=True,
    help="Output folder; each experiment's folder in it holds a file INCOMPLETE until it is whole.",
)
@click.option(
    "--agents",
    default=None,
    help="Comma-separated agents (" + ", ".join(AGENTS) + "); default: each experiment's own.",
)
@click.option(
    "--format",
    "formats",
    default="png",
    show_default=True,
    help="The figures' file formats, comma-separated: png, pdf, svg (PDF and SVG are vector).",
)
@click.option(
    "--dpi",
    default=110,
    show_default=True,
    type=int,
    help="The figures' resolution, 20 to 1200 (PNG, and images inside PDF and SVG).",
)
@click.option(
    "--progress/--no-progress",
    default=True,
    help="A progress bar on stderr: actions done of planned, runs done, time left.",
)
@click.option(
    "--fresh",
    is_flag=True,
    help="Recompute every run, even stored ones (stored runs know the parameters, not the "
    "agents' code: use after changing an agent).",
)
@click.option(
    "--set",
    "set_texts",
    multiple=True,
    metavar="KEY=VALUE",
    help="A setting of the SBL agent by its dotted key, as sbl run --set (e.g. "
    "explorer.sweep.rate=0.1); may be repeated, applied after --agent-config. Part of each sbl "
    "run's stored key: use one --out per value swept.",
)
@click.option(
    "--agent-config",
    "agent_config_path",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Settings of the SBL agent (TOML or JSON), as sbl run --agent-config.",
)
@click.option(
    "--json",
    "as_json",
    is_flag=True,
    help='Standard output holds one JSON line {"name", "ran", "reused", "csv", "plots", '
    '"checks"} (for all: {"name", "report"}), the other lines go to standard error.',
)
def experiment(
    name: str,
    seeds: int,
    jobs: int,
    backend: str,
    address: str | None,
    out: str,
    agents: str | None,
    formats: str,
    dpi: int,
    progress: bool,
    fresh: bool,
    set_texts: tuple[str, ...],
    agent_config_path: Path | None,
    as_json: bool,
) -> None:
    """Run NAME and print where its outputs went."""
    look = FigureFormat(parse_formats(formats), dpi)
    if agent_config_path is not None:
        _check_input_apart(name, out, agent_config_path)
    settings = _agent_settings(agent_config_path, set_texts)
    try:
        with sigterm_unwinds(), holding(out):  # one writer per --out folder
            obj = _experiment(
                name,
                seeds,
                jobs,
                backend,
                address,
                out,
                agents,
                look,
                progress,
                fresh,
                as_json,
                settings,
            )
    except Terminated as exc:
        click.echo(
            f"sbl: terminated ({exc.name}): the runs stored so far are kept; run the command "
            "again to resume",
            err=True,
        )
        sys.exit(exc.status)
    except OSError as exc:  # the experiments name their files; this is the last resort
        where = f"{shown(exc.filename)}: " if exc.filename is not None else ""
        raise ConfigError(f"{where}{reason(exc)}") from None
    if as_json:  # the last line, once the folder is whole and released
        click.echo(json.dumps(obj, ensure_ascii=False))


def _check_input_apart(name: str, out: str, agent_config: Path) -> None:
    # No input is an output: the agent config is not the lock in --out (nor, for all, REPORT.md
    # and its marker), nor in the folder of an experiment this command writes (its CSV, plots,
    # summary and stored runs), through `..` or symbolic links, nor a hard link to a file there.
    import os

    from sbl.folderlock import LOCK_NAME
    from sbl.io import INCOMPLETE
    from sbl.runfiles import check_outputs_apart, same_file

    names = EXPERIMENT_NAMES if name == "all" else (get_experiment(name).name,)
    root = Path(out)
    what = ("the --agent-config agent config", agent_config)
    files = [root / LOCK_NAME, *((root / "REPORT.md", root / INCOMPLETE) if name == "all" else ())]
    check_outputs_apart([(f"--out {shown(out)}:", file) for file in files], [what])
    real = Path(os.path.realpath(agent_config))
    for folder in (root / n for n in names):
        inside = real.is_relative_to(os.path.realpath(folder))
        linked = folder.is_dir() and any(
            same_file(child, agent_config) for child in folder.iterdir() if child.is_file()
        )
        if inside or linked:
            where = "is in" if inside else "is a hard link to a file in"
            raise ConfigError(
                f"--agent-config {shown(str(agent_config))}: {where} {shown(str(folder))}, which "
                "the experiment writes; an output never replaces an input, keep it elsewhere"
            )


def _agent_settings(file: Path | None, sets: tuple[str, ...]) -> dict[str, Any]:
    # The SBL agent's settings, checked over the arena preset (every experiment is in the arena).
    if file is None and not sets:
        return {}
    from sbl.agent.build import preset
    from sbl.cli.agent_settings import agent_overrides

    return agent_overrides(preset("arena"), file=file, sets=sets)


def _experiment(
    name: str,
    seeds: int,
    jobs: int,
    backend: str,
    address: str | None,
    out: str,
    agents: str | None,
    look: FigureFormat,
    progress: bool,
    fresh: bool,
    as_json: bool,
    settings: dict[str, Any],
) -> dict[str, Any]:
    # The lines for a person (on standard error with --json) and the JSON document's contents.
    chosen = parse_agents(agents) if agents is not None else None
    if name == "all":
        from sbl.experiments.report import run_all

        report = run_all(
            seeds=seeds,
            out=out,
            jobs=jobs,
            agents=chosen,
            progress=progress,
            fresh=fresh,
            backend=backend,
            address=address,
            formats=look.formats,
            dpi=look.dpi,
            agent_settings=settings,
        )
        click.echo(f"report: {shown(report)}", err=as_json)
        return {"name": name, "report": str(report)}
    result = run_experiment(
        get_experiment(name),
        seeds=seeds,
        out=out,
        jobs=jobs,
        agents=chosen,
        progress=progress,
        fresh=fresh,
        backend=backend,
        address=address,
        formats=look.formats,
        dpi=look.dpi,
        agent_settings=settings,
    )
    click.echo(f"{result.name}: {result.ran} runs computed, {result.reused} reused", err=as_json)
    click.echo(f"data: {shown(result.csv)}", err=as_json)
    plots = [plot.with_suffix("." + suffix) for plot in result.plots for suffix in look.formats]
    for plot in plots:
        click.echo(f"plot: {shown(plot)}", err=as_json)
    for check in result.summary.checks:
        click.echo(f"{check.verdict} {check.claim}: {check.detail}", err=as_json)
    return {
        "name": result.name,
        "ran": result.ran,
        "reused": result.reused,
        "csv": str(result.csv),
        "plots": [str(plot) for plot in plots],
        "checks": [
            {"verdict": c.verdict, "claim": c.claim, "detail": c.detail}
            for c in result.summary.checks
        ],
    }
