"""``sbl experiment NAME``: reproduce one of the paper's experiments (or ``all``) with baselines."""

from __future__ import annotations

from pathlib import Path

import click

from sbl.baselines import AGENTS, parse_agents
from sbl.experiments import EXPERIMENT_NAMES, get_experiment
from sbl.experiments.common import BACKENDS, run_experiment

__all__ = ["experiment"]


@click.command(
    "experiment",
    help=(
        "Reproduce an experiment of the paper: "
        + ", ".join(EXPERIMENT_NAMES)
        + ", or all (every one and REPORT.md). Each writes a CSV and PNG plots into OUT/NAME/; "
        "finished runs are reused when the command is run again."
    ),
)
@click.argument("name")
@click.option("--seeds", default=10, show_default=True, type=int, help="Seeds 0..K-1.")
@click.option(
    "--jobs",
    default=1,
    show_default=True,
    type=int,
    help="Runs at once: worker processes (joblib), or tasks on the Ray cluster (ray).",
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
    "or ray://HOST:PORT (Ray Client); default: start a local Ray instance of --jobs CPUs.",
)
@click.option(
    "--out",
    default="sbl-experiments",
    show_default=True,
    type=click.Path(file_okay=False, path_type=Path),
    help="Output folder.",
)
@click.option(
    "--agents",
    default=None,
    help="Comma-separated agents (" + ", ".join(AGENTS) + "); default: each experiment's own.",
)
@click.option("--progress/--no-progress", default=True, help="Progress bars on stderr.")
@click.option(
    "--fresh",
    is_flag=True,
    help="Recompute every run, even stored ones (stored runs know the parameters, not the "
    "agents' code: use after changing an agent).",
)
def experiment(
    name: str,
    seeds: int,
    jobs: int,
    backend: str,
    address: str | None,
    out: Path,
    agents: str | None,
    progress: bool,
    fresh: bool,
) -> None:
    """Run NAME and print where its outputs went."""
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
        )
        click.echo(f"report: {report}")
        return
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
    )
    click.echo(f"{result.name}: {result.ran} runs computed, {result.reused} reused")
    click.echo(f"data: {result.csv}")
    for plot in result.plots:
        click.echo(f"plot: {plot}")
    for check in result.summary.checks:
        click.echo(f"{check.verdict} {check.claim}: {check.detail}")
