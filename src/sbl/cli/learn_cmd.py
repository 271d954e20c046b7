"""``sbl learn LOG.jsonl``: replay a recorded run through the learner and print its rules."""

from __future__ import annotations

import json
from collections import deque
from itertools import pairwise
from pathlib import Path

import click

from sbl.learner import Learner, rule_line
from sbl.runfiles import check_output_file
from sbl.runlog import iter_log

__all__ = ["learn"]


@click.command(help="Replay a recorded run (JSON lines) and print the learned rules.")
@click.argument("log", type=click.Path(exists=True, dir_okay=False, path_type=Path))
@click.option(
    "--model-in",
    type=click.Path(exists=True, dir_okay=False, path_type=Path),
    help="Continue from this saved model instead of an empty one.",
)
@click.option(
    "--model-out",
    type=click.Path(dir_okay=False, path_type=Path),
    help="Save the learned model here (written only if everything succeeded).",
)
@click.option("--json", "as_json", is_flag=True, help="Print one JSON object instead of text.")
@click.option("--ascii", "as_ascii", is_flag=True, help="Print rules without Unicode symbols.")
def learn(
    log: Path, model_in: Path | None, model_out: Path | None, as_json: bool, as_ascii: bool
) -> None:
    """Replay ``log``; every step with an action is one ``observe``."""
    if model_out is not None:
        check_output_file(model_out, option="--model-out")  # before the work, not after it
    learner = Learner.load(model_in) if model_in is not None else Learner()
    _replay_streamed(learner, log)
    if model_out is not None:
        learner.save(model_out)
    if as_json:
        obj = {
            "rules": [
                {
                    "id": rule.id,
                    "action": rule.action,
                    "text": rule.text(ascii=as_ascii),
                    "successes": rule.successes,
                    "failures": rule.failures,
                    "sibling": rule.sibling,
                }
                for rule in learner.rules
            ],
            "rejected": learner.rejected_count,
            "surprises": learner.surprise_count,
        }
        click.echo(json.dumps(obj, ensure_ascii=False))
        return
    for rule in learner.rules:
        click.echo(rule_line(rule, ascii=as_ascii))
    click.echo(
        f"{len(learner.rules)} rules, {learner.rejected_count} rejected, "
        f"{learner.surprise_count} surprises, {learner.steps} steps"
    )


def _replay_streamed(learner: Learner, log: Path) -> None:
    # Two passes, a line at a time: the log is validated whole before anything is learned, and
    # memory does not grow with it (sbl.learner.replay would keep every step's report).
    deque(iter_log(log), maxlen=0)
    for here, following in pairwise(iter_log(log)):
        if here.action is not None:
            learner.observe(here.scene, here.action, following.scene)
