"""``sbl run``: learn from scratch in the arena and reach a goal (the main job)."""

from __future__ import annotations

import json
from pathlib import Path

import click
from tqdm import tqdm

from sbl.arena import ArenaConfig
from sbl.runner import StepRecord
from sbl.session import run_session, summary, write_outputs


@click.command()
@click.option(
    "--config",
    "config_path",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Arena config (TOML or JSON); defaults to the built-in arena.",
)
@click.option("--seed", type=int, default=0, show_default=True, help="Seed of world and agent.")
@click.option(
    "--goal",
    type=click.Choice(["visible", "hidden"]),
    default="visible",
    show_default=True,
    help="visible: the agent is shown the goal scene; hidden: the water-maze platform.",
)
@click.option(
    "--faults",
    default="",
    help="Faults and the step each starts, e.g. random-sensors=2,rotate-camera=90@150.",
)
@click.option("--max-actions", type=int, default=300, show_default=True, help="Cap per trial.")
@click.option("--trials", type=int, default=3, show_default=True, help="Trials in a row.")
@click.option(
    "--model-in",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Start from a saved agent state (or an `sbl learn` model) instead of from scratch.",
)
@click.option(
    "--model-out",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Save the agent's whole state (model, goal scenes, counters) here.",
)
@click.option(
    "--out",
    type=click.Path(file_okay=False, path_type=Path),
    default=Path("sbl-out"),
    show_default=True,
    help="Folder for rules, log, trace and plots.",
)
@click.option("--json", "as_json", is_flag=True, help="End with one JSON summary line.")
def run(
    config_path: Path | None,
    seed: int,
    goal: str,
    faults: str,
    max_actions: int,
    trials: int,
    model_in: Path | None,
    model_out: Path | None,
    out: Path,
    as_json: bool,
) -> None:
    """Learn a world model from surprises and use it to reach the goal, TRIALS times."""
    config = ArenaConfig.from_file(config_path) if config_path is not None else ArenaConfig()
    with tqdm(
        total=trials * max_actions, desc="sbl run", unit="action", leave=False, disable=None
    ) as bar:

        def on_step(record: StepRecord) -> None:
            bar.update(1)
            bar.set_postfix(rules=record.rules, surprises=record.surprises, refresh=False)

        result = run_session(
            config=config,
            seed=seed,
            goal="hidden" if goal == "hidden" else "visible",
            faults=faults,
            max_actions=max_actions,
            trials=trials,
            model_in=model_in,
            on_step=on_step,
        )
    files = write_outputs(result, out, config, model_out)
    obj = summary(result)
    for k, trial in enumerate(obj["trials"], start=1):
        status = "reached" if trial["reached"] else "NOT reached"
        click.echo(
            f"trial {k}: goal {status} in {trial['actions']} actions "
            f"(shortest possible: {trial['oracle_actions']})"
        )
    click.echo(
        f"model: {obj['rules']} rules (max {obj['rules_max']}, avg {obj['rules_avg']}), "
        f"{obj['surprises']} surprises, {obj['rejected']} rejected"
    )
    for name, path in files.items():
        click.echo(f"{name:>9}: {path}")
    if as_json:
        click.echo(json.dumps(obj))
