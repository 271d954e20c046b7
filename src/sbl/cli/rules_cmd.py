"""``sbl rules MODEL``: a model's rules, filtered by action, percept and evidence, and sorted.

``MODEL`` is a model (``sbl learn --model-out``, a run's ``model.json``), a saved agent (``sbl
run --model-out``) or a run folder (its ``model.json``). ``--action`` and ``--percept`` (each may
be repeated: any of them) keep the rules about that action, or that speak of that percept in
their condition or prediction; ``--min-tested N`` keeps those tested at least N times;
``--sort evidence`` lists the most tested first, ``--sort id`` (the default) in the model's
order. The text is one :func:`~sbl.learner.rule_line` a rule, then a line of counts; ``--json``
prints one JSON line instead, ``{"model", "rules": [{"id", "action", "text", "successes",
"failures", "sibling"}], "listed", "total", "never_tested"}``. An action or percept no rule
speaks of is one line and exit status 2, as every bad input.
"""

from __future__ import annotations

import json
from pathlib import Path

import click

from sbl.errors import ConfigError, ModelError
from sbl.io import open_regular, shown
from sbl.learner import Learner, rule_line, rules_json
from sbl.learner.listing import SORTS, select_rules
from sbl.learner.rules import evidence

__all__ = ["rules"]

MAX_TESTED = 10**12
"""Largest ``--min-tested``: more tests than any run makes (10^5 trials of 10^7 actions)."""

#: How a saved agent state (``sbl run --model-out``) begins, as :meth:`SblAgent.save` writes it.
_AGENT_HEAD = b'{"format": "sbl-agent"'


@click.command("rules")
@click.argument("model", type=click.Path(exists=True, path_type=Path))
@click.option(
    "--action",
    "actions",
    multiple=True,
    help="Only the rules about this action (any case); may be repeated.",
)
@click.option(
    "--percept",
    "percepts",
    multiple=True,
    help="Only the rules that speak of this percept, in condition or prediction; may be repeated.",
)
@click.option(
    "--min-tested",
    type=click.IntRange(min=0, max=MAX_TESTED),
    default=0,
    show_default=True,
    help="Only the rules whose prediction was tested at least this many times (at most 10^12).",
)
@click.option(
    "--sort",
    type=click.Choice(SORTS),
    default="id",
    show_default=True,
    help="evidence: the most tested first (ties by id); id: the model's order.",
)
@click.option(
    "--json",
    "as_json",
    is_flag=True,
    help="Print one JSON line instead of text.",
)
@click.option("--ascii", "as_ascii", is_flag=True, help="Print rules without Unicode symbols.")
def rules(
    model: Path,
    actions: tuple[str, ...],
    percepts: tuple[str, ...],
    min_tested: int,
    sort: str,
    as_json: bool,
    as_ascii: bool,
) -> None:
    """List the rules of MODEL (a model, a saved agent or a run folder), filtered and sorted."""
    path = model / "model.json" if model.is_dir() else model
    if model.is_dir() and not path.exists():
        raise ConfigError(f"{shown(str(model))}: a folder, and no model.json in it (a run's)")
    learner = _read(path)
    chosen = select_rules(
        learner.rules,
        actions=actions,
        percepts=percepts,
        min_tested=min_tested,
        sort="evidence" if sort == "evidence" else "id",
    )
    never = sum(not evidence(rule) for rule in learner.rules)
    if as_json:
        obj = {
            "model": str(path),
            "rules": rules_json(chosen, ascii=as_ascii),
            "listed": len(chosen),
            "total": len(learner.rules),
            "never_tested": never,
        }
        click.echo(json.dumps(obj, ensure_ascii=False))
        return
    for rule in chosen:
        click.echo(rule_line(rule, ascii=as_ascii))
    click.echo(f"{len(chosen)} of {len(learner.rules)} rules listed; {never} never tested")


def _read(path: Path) -> Learner:
    # A model, or the learner of a saved agent; errors name the file (and the line of a model).
    with open_regular(path, what="model", error=ModelError) as file:
        head = file.read(len(_AGENT_HEAD))
    if head == _AGENT_HEAD:
        from sbl.agent import SblAgent

        return SblAgent.load(path).learner
    return Learner.load(path)
