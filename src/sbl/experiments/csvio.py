"""The experiments' CSV files: written with exactly the listed columns, read back as strings."""

from __future__ import annotations

import csv
import io
import math
from collections.abc import Iterable, Mapping, Sequence
from pathlib import Path
from typing import Any

from sbl.errors import ConfigError
from sbl.io import atomic_write_text, read_text

__all__ = [
    "MAX_CSV_BYTES",
    "as_bool",
    "as_float",
    "cell",
    "csv_rows",
    "csv_text",
    "group_by",
    "read_csv",
    "write_csv",
]


def cell(value: Any) -> str:
    """A value as :func:`write_csv` writes it.

    Empty for None and non-finite numbers, booleans as ``true``/``false``, floats by ``repr`` (so
    they read back exactly).

    >>> [cell(v) for v in (None, True, 0.1, float("nan"), 3, "x")]
    ['', 'true', '0.1', '', '3', 'x']
    """
    if value is None:
        return ""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, float):
        return repr(value) if math.isfinite(value) else ""
    return str(value)


def write_csv(path: Path, rows: Iterable[Mapping[str, Any]], columns: Sequence[str]) -> Path:
    """Write ``rows`` with exactly ``columns`` (missing values empty; see :func:`cell`).

    Raises:
        ConfigError: a row has a column that is not listed.
    """
    return atomic_write_text(path, csv_text(path, rows, columns))


def csv_text(path: Path, rows: Iterable[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """The text :func:`write_csv` writes to ``path`` (named in its error).

    Raises:
        ConfigError: a row has a column that is not listed.
    """
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(columns)
    for row in rows:
        extra = set(row) - set(columns)
        if extra:
            raise ConfigError(f"{path.name}: row has unlisted columns {sorted(extra)}")
        writer.writerow([cell(row.get(column)) for column in columns])
    return buffer.getvalue()


MAX_CSV_BYTES = 1 << 30
"""Largest CSV read back for the plots and the summary (1 GiB)."""


def read_csv(path: Path) -> list[dict[str, str]]:
    """The rows of a CSV written by :func:`write_csv`, as strings.

    Raises:
        ConfigError: the file cannot be read or is not UTF-8 text.
    """
    text = read_text(path, what="CSV file", error=ConfigError, limit=MAX_CSV_BYTES)
    return csv_rows(text)


def csv_rows(text: str) -> list[dict[str, str]]:
    """The rows of a CSV's ``text``, as :func:`read_csv` gives them."""
    return list(csv.DictReader(io.StringIO(text, newline="")))


def as_float(text: str) -> float:
    """A CSV cell as a number (an empty cell is NaN)."""
    return float(text) if text != "" else math.nan


def as_bool(text: str) -> bool:
    """A CSV cell written from a boolean."""
    return text == "true"


def group_by(
    rows: Iterable[dict[str, str]], *columns: str
) -> dict[tuple[str, ...], list[dict[str, str]]]:
    """Rows grouped by the values of ``columns``, groups in first-seen order."""
    groups: dict[tuple[str, ...], list[dict[str, str]]] = {}
    for row in rows:
        groups.setdefault(tuple(row[c] for c in columns), []).append(row)
    return groups
