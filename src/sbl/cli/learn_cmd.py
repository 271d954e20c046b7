"""``sbl learn LOG.jsonl``: replay a recorded run through the learner and print its rules."""

from __future__ import annotations

import json
import sys
from collections import deque
from itertools import pairwise
from pathlib import Path
from typing import Any

import click

from sbl.bags.command import bag_options, bag_options_given, check_learn_paths, learn_bag
from sbl.bags.topics import is_bag_path
from sbl.errors import ConfigError
from sbl.learner import Learner
from sbl.learner.listing import learned_json, learned_line, rule_lines
from sbl.runlog import iter_log

__all__ = ["learn"]


@click.command(
    help="Replay a recorded run (JSON lines, or a ROS bag: see the bag options) and print the "
    "learned rules."
)
@click.argument("log", type=click.Path(exists=True, path_type=Path))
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
@bag_options
def learn(
    log: Path,
    model_in: Path | None,
    model_out: Path | None,
    as_json: bool,
    as_ascii: bool,
    **bag: Any,
) -> None:
    """Replay ``log``; every step with an action is one ``observe``."""
    if is_bag_path(log):  # sbl learn BAG: sbl.bags reads it, this command prints the same way
        learn_bag(
            log, bag, model_in=model_in, model_out=model_out, as_json=as_json, as_ascii=as_ascii
        )
        return
    if bag_options_given(bag):
        raise ConfigError(f"{bag_options_given(bag)[0]}: only for a ROS bag, and {log} is none")
    # Before the work, not after it: writable, and neither the log nor the model read.
    check_learn_paths(log, model_in=model_in, model_out=model_out, log_out=None)
    learner = Learner.load(model_in) if model_in is not None else Learner()
    _replay_streamed(learner, log)
    if model_out is not None:
        learner.save(model_out)
    if as_json:
        obj = {
            **learned_json(learner, ascii=as_ascii),
            # Only once LearnerConfig.max_rules has bitten, as in the saved model.
            **({"capped": learner.capped_count} if learner.capped_count else {}),
        }
        click.echo(json.dumps(obj, ensure_ascii=False))
        return
    for line in rule_lines(learner, ascii=as_ascii, encoding=getattr(sys.stdout, "encoding", None)):
        click.echo(line)
    click.echo(
        learned_line(learner)
        + (f", {learner.capped_count} refused by the rule cap" if learner.capped_count else "")
    )


def _replay_streamed(learner: Learner, log: Path) -> None:
    # Two passes, a line at a time: the log is validated whole before anything is learned, and
    # memory does not grow with it (sbl.learner.replay would keep every step's report).
    deque(iter_log(log), maxlen=0)
    for here, following in pairwise(iter_log(log)):
        if here.action is not None:
            learner.observe(here.scene, here.action, following.scene)
