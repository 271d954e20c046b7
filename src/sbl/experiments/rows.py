"""The CSV columns that several experiments share: one row per trial, or one row per step."""

from __future__ import annotations

from typing import Any

from sbl.experiments.spec import Job, Row
from sbl.runner import StepRecord, TrialResult

__all__ = ["TRIAL_COLUMNS", "step_row", "trial_row"]

#: The columns of :func:`trial_row`, in the order the trial-based experiments list them.
TRIAL_COLUMNS: tuple[str, ...] = (
    "reached",
    "actions",
    "oracle_actions",
    "rules_max",
    "rules_mean",
    "rules_end",
    "rejected_end",
    "surprises_end",
)


def trial_row(result: TrialResult) -> Row:
    """The per-trial columns every trial-based experiment shares (:data:`TRIAL_COLUMNS`).

    ``rules_max`` / ``rules_mean`` / ``rules_end`` are the active rule count's maximum, mean and
    last value over the trial's steps (empty for agents without rules); ``rejected_end`` and
    ``surprises_end`` the rejected rules and surprises counted at the trial's last step.
    """
    rules = result.rules
    return {
        "reached": result.reached,
        "actions": result.actions,
        "oracle_actions": result.oracle_actions,
        "rules_max": max(rules) if rules else None,
        "rules_mean": sum(rules) / len(rules) if rules else None,
        "rules_end": rules[-1] if rules else None,
        "rejected_end": result.rejected[-1] if result.rejected else None,
        "surprises_end": result.surprises[-1] if result.surprises else None,
    }


def step_row(job: Job, step: StepRecord, **columns: Any) -> Row:
    """One CSV row of a step-based experiment: the job's keys, ``columns``, the step's counts."""
    return {
        "config": job.config,
        **columns,
        "agent": job.agent,
        "seed": job.seed,
        "step": step.index,
        "action": step.action,
        "rules": step.rules,
        "rejected": step.rejected,
        "surprises": step.surprises,
    }
