"""Stored runs: each job's rows in ``DIR/NAME/runs/CONFIG/AGENT/seed-N.json``, with the job's key.

A part file is one JSON object, ``{"key": {...}, "rows": [...]}``, written atomically by the worker
that computed it. The key (experiment, version, configuration, agent, seed, parameters, the SBL
agent's settings where some were given, a baseline's hyper-parameters where it has some) says which
run it holds: a file of another key (other parameters, settings or hyper-parameters, an older
version) is recomputed and replaced. A file of this key that is not a valid run -- not UTF-8 JSON,
empty, no rows, a row without exactly the experiment's columns, a cell that is not a number, text,
boolean or null, a row of another configuration, agent or seed -- is refused with a
:class:`~sbl.errors.ConfigError` naming the file and the row, never dropped from the results: delete
it (or run with ``--fresh``) to recompute it. What a cell means is not checked here: a stored number
written as text fails when the summary reads it, naming the runs' folder
(:func:`~sbl.experiments.sweep.run_experiment`).
"""

from __future__ import annotations

import json
from dataclasses import asdict
from pathlib import Path
from typing import Any

from sbl.baselines import agent_values
from sbl.errors import ConfigError
from sbl.experiments.outputs import shown, writing
from sbl.experiments.spec import Experiment, Job, Row
from sbl.io import atomic_write_json, loads_json, read_text

__all__ = ["MAX_PART_BYTES", "key", "load_part", "part_path", "store_part"]

_HINT = "delete it (or run with --fresh) to recompute the run"

_SCALARS = (str, int, float, bool, type(None))


def key(experiment: Experiment, job: Job) -> dict[str, Any]:
    """What a stored run of ``job`` must have been computed with to be reused."""
    found = {
        "experiment": experiment.name,
        "version": experiment.version,
        "config": job.config,
        "agent": job.agent,
        "seed": job.seed,
        "params": asdict(experiment.params),
    }
    if job.agent_settings:  # runs without settings keep the key they were stored with
        found["agent_settings"] = dict(job.agent_settings)
    values = agent_values(job.agent)
    if values is not None:  # a baseline's runs of other hyper-parameters are not reused
        found["agent_values"] = values
    return found


def part_path(out_dir: Path, job: Job) -> Path:
    """Where ``job``'s rows are stored under the experiment's folder ``out_dir``."""
    return out_dir / "runs" / job.config / job.agent / f"seed-{job.seed}.json"


MAX_PART_BYTES = 64 << 20
"""Largest stored run read back (64 MiB; one run's rows are kilobytes)."""


def load_part(path: Path, experiment: Experiment, job: Job) -> list[Row] | None:
    """The stored rows of ``job`` at ``path``, or None where there are none of its key.

    Raises:
        ConfigError: the file has ``job``'s key but is not a valid run of it (see the module
            docstring), or cannot be read.
    """
    if not path.exists() and not path.is_symlink():
        return None
    try:
        text = read_text(path, what="stored run", error=ConfigError, limit=MAX_PART_BYTES)
    except ConfigError as exc:  # it names the file as it is: keep the line one line
        raise ConfigError(shown(str(exc))) from None
    if not text.strip():
        raise ConfigError(f"{shown(path)}: an empty stored run ({len(text)} bytes); {_HINT}")
    stored = loads_json(text, where=shown(path), error=ConfigError)
    if not isinstance(stored, dict) or "key" not in stored:
        raise ConfigError(f"{shown(path)}: not a stored run (no key); {_HINT}")
    # JSON turns tuples into lists: compare through a JSON round trip of the key.
    if stored["key"] != json.loads(json.dumps(key(experiment, job))):
        return None
    rows = stored.get("rows")
    if not isinstance(rows, list):
        raise ConfigError(f"{shown(path)}: a stored run without a list of rows; {_HINT}")
    if not rows:
        raise ConfigError(
            f"{shown(path)}: a stored run with no rows (its seed would be missing); {_HINT}"
        )
    columns = set(experiment.columns)
    expected = {"config": job.config, "agent": job.agent, "seed": job.seed}
    for index, row in enumerate(rows):
        where = f"{shown(path)}: rows[{index}]"
        if not isinstance(row, dict):
            raise ConfigError(f"{where} is a {type(row).__name__}, not an object; {_HINT}")
        extra = sorted(set(row) - columns)
        if extra:
            raise ConfigError(
                f"{where} has columns {experiment.name} does not have {extra}; {_HINT}"
            )
        missing = [column for column in experiment.columns if column not in row]
        if missing:
            raise ConfigError(f"{where} lacks columns {missing}; {_HINT}")
        for column, value in row.items():
            if not isinstance(value, _SCALARS):
                raise ConfigError(
                    f"{where}: {column} is a {type(value).__name__}, not a number or text; {_HINT}"
                )
        for column, value in expected.items():
            if column not in columns:
                continue
            if row[column] != value or type(row[column]) is not type(value):
                raise ConfigError(
                    f"{where} is of {column} {row[column]!r}, not {value!r} as the file's key "
                    f"says; {_HINT}"
                )
    return rows


def store_part(experiment: Experiment, job: Job, rows: list[Row], path: str | Path) -> Path:
    """Store ``rows`` of ``job`` at ``path`` with its key (atomically).

    Raises:
        ConfigError: the file cannot be written (the path and the system's reason).
    """
    with writing("a stored run", path):
        return atomic_write_json(path, {"key": key(experiment, job), "rows": rows}, indent=None)
