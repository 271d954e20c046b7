"""Fuzz tests (issue 12): arena configs, config files, fault specs and ``sbl arena --config``.

Whatever they are given, each either succeeds or fails with the one documented error: a
:class:`ConfigError` of one line that names where (the file, or ``faults:``), and from the command
line exit status 2 with one line on standard error and no traceback. Few examples each (CI stays
fast); the profile is derandomized (tests/conftest.py), so a run is the same every time.
"""

from __future__ import annotations

import contextlib
import io
import json
import math
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sbl.arena.config import ArenaConfig
from sbl.arena.faults import (
    MAX_FAULT_SENSORS,
    MAX_FAULTS,
    ConstantSensors,
    RandomSensors,
    parse_faults,
)
from sbl.cli import main
from sbl.errors import ConfigError

FEW = settings(max_examples=50, suppress_health_check=[HealthCheck.too_slow])

_FIELDS = {
    "arena": ["size", "walls", "floor", "wall_height"],
    "camera": ["width", "height", "fov_deg", "mount_height", "min_blob_pixels"],
    "robot": ["radius", "step", "turn_deg"],
    "noise": ["slip", "range", "misclassify"],
    "range_sensor": ["max_range"],
    "start": ["x", "y", "heading_deg"],
    "platform": ["x", "y", "radius"],
}
_KEYS = sorted({key for keys in _FIELDS.values() for key in keys} | {"bogus"})

# Numbers near the defaults (often valid) and the ones issue 12 is about.
_extremes = st.sampled_from(
    [0, -1, 1e308, -1e308, 1e12, 1e13, 10**19, 10**25, 10**400, math.nan, math.inf, -math.inf]
)
_numbers = st.one_of(
    st.floats(min_value=-1.0, max_value=12.0), st.integers(min_value=-5, max_value=5000), _extremes
)
_scalars = st.one_of(
    _numbers,
    st.booleans(),
    st.text(max_size=6),
    st.sampled_from(["red", "green", "blue", "yellow", "white", "grey", "²", "nan"]),
)
_values = st.recursive(
    _scalars,
    lambda inner: (
        st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=4), inner, max_size=3)
    ),
    max_leaves=6,
)
_sections = st.dictionaries(
    st.sampled_from([*_FIELDS, "bogus"]),
    st.dictionaries(st.sampled_from(_KEYS), st.one_of(_numbers, _values), max_size=3),
    max_size=3,
)
_mappings = st.one_of(
    _sections,
    _sections.map(lambda m: {**m, "actions": ["forward", "left", "right"]}),
    st.dictionaries(st.text(max_size=5), _values, max_size=3),
)


def _assert_one_line(error: ConfigError, prefix: str) -> None:
    text = str(error)
    assert text.startswith(prefix), text
    assert "\n" not in text and len(text) < 400, text


@FEW
@given(_mappings)
def test_any_mapping_is_a_config_or_one_config_error(raw: dict[str, Any]) -> None:
    try:
        config = ArenaConfig.from_mapping(raw, source="fuzz.toml")
    except ConfigError as error:
        _assert_one_line(error, "fuzz.toml: ")
    else:
        assert config.arena.size <= 10.0 and config.camera.width * config.camera.height <= 1 << 20


def _toml_value(value: Any) -> str | None:
    # The TOML of a generated value (None where TOML has no form for it).
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, int):
        return str(value)
    if isinstance(value, float):
        return (
            "nan"
            if math.isnan(value)
            else ("inf" if value > 0 else "-inf")
            if math.isinf(value)
            else repr(value)
        )
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, list):
        items = [_toml_value(v) for v in value]
        return None if None in items else "[" + ", ".join(i for i in items if i) + "]"
    if isinstance(value, dict):
        pairs = [(json.dumps(k), _toml_value(v)) for k, v in value.items()]
        if any(v is None for _, v in pairs):
            return None
        return "{" + ", ".join(f"{k} = {v}" for k, v in pairs) + "}"
    return None


def _toml(raw: dict[str, Any]) -> str:
    lines: list[str] = []
    for section, table in raw.items():
        if not isinstance(table, dict):
            value = _toml_value(table)
            if value is not None:
                lines.insert(0, f"{json.dumps(section)} = {value}")
            continue
        lines.append(f"[{json.dumps(section)}]")
        for key, value in table.items():
            text = _toml_value(value)
            if text is not None:
                lines.append(f"{json.dumps(key)} = {text}")
    return "\n".join(lines) + "\n"


def _render(raw: dict[str, Any], suffix: str) -> bytes:
    if suffix == ".json":
        return json.dumps(raw, default=str).encode("utf-8")
    return _toml(raw).encode("utf-8")


_files = st.tuples(
    _mappings,
    st.sampled_from([".toml", ".json"]),
    st.one_of(st.none(), st.tuples(st.integers(min_value=0, max_value=200), st.binary(max_size=4))),
)


def _write(folder: Path, raw: dict[str, Any], suffix: str, damage: Any) -> Path:
    content = _render(raw, suffix)
    if damage is not None:
        at, junk = damage
        content = content[:at] + junk + content[at:]
    path = folder / f"arena{suffix}"
    path.write_bytes(content)
    return path


@FEW
@given(_files)
def test_any_file_is_a_config_or_one_config_error_naming_it(case: Any) -> None:
    raw, suffix, damage = case
    with tempfile.TemporaryDirectory() as folder:
        path = _write(Path(folder), raw, suffix, damage)
        try:
            ArenaConfig.from_file(path)
        except ConfigError as error:
            _assert_one_line(error, f"{path}: ")


_fault_text = st.lists(
    st.one_of(
        st.sampled_from(
            [
                "constant-sensors=",
                "random-sensors=",
                "rotate-camera=",
                "swap-left-right",
                "@",
                ",",
                "=",
                " ",
                "90",
                "180",
                "2",
                "0",
                "64",
                "65",
                "20000",
                "²",
                "٣",
                "-1",
                "9" * 30,
                "blind",
            ]
        ),
        st.text(max_size=3),
    ),
    max_size=8,
).map("".join)


@FEW
@given(_fault_text)
def test_any_fault_spec_is_faults_within_limits_or_one_config_error(text: str) -> None:
    try:
        faults = parse_faults(text)
    except ConfigError as error:
        _assert_one_line(error, "faults: ")
    else:
        assert len(faults) <= MAX_FAULTS
        sensors = sum(f.count for f in faults if isinstance(f, ConstantSensors | RandomSensors))
        assert sensors <= MAX_FAULT_SENSORS


def _cli(args: list[str]) -> tuple[int, str]:
    err = io.StringIO()
    with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
        try:
            main(args)
        except SystemExit as exit_:
            return int(exit_.code or 0), err.getvalue()
    return 0, err.getvalue()


@settings(max_examples=25, suppress_health_check=[HealthCheck.too_slow])
@given(_files)
def test_sbl_arena_with_any_config_file_runs_or_exits_2_with_one_line(case: Any) -> None:
    raw, suffix, damage = case
    with tempfile.TemporaryDirectory() as folder:
        path = _write(Path(folder), raw, suffix, damage)
        out = Path(folder) / "out"
        status, err = _cli(["arena", "--config", str(path), "--steps", "2", "--out", str(out)])
        if status == 0:
            assert (out / "frames.jsonl").exists()
        else:
            assert status == 2, err
            lines = err.splitlines()
            assert len(lines) == 1 and lines[0].startswith(f"sbl: error: {path}: "), err
            assert not out.exists()  # nothing half-written


@pytest.mark.parametrize(
    ("name", "content", "commands"),
    [
        ("deep.toml", "x = " + "[" * 5000 + "]" * 5000, ("arena", "run")),
        ("big.json", '{"camera": {"width": ' + "9" * 5000 + "}}", ("arena",)),
        ("huge.toml", "[arena]\nsize = 1e308\n", ("arena",)),
        ("wide.toml", "[camera]\nwidth = 100000000000000000\n", ("arena",)),
    ],
    ids=["deep", "big-int", "1e308", "wide-camera"],
)
def test_the_real_command_line_says_one_line_and_no_traceback(
    tmp_path: Path, name: str, content: str, commands: tuple[str, ...]
) -> None:
    path = tmp_path / name
    path.write_text(content, encoding="utf-8")
    for command in commands:
        done = subprocess.run(
            [
                sys.executable,
                "-m",
                "sbl",
                command,
                "--config",
                str(path),
                "--out",
                str(tmp_path / "o"),
            ],
            capture_output=True,
            text=True,
            timeout=120,
            check=False,
        )
        assert done.returncode == 2, done.stderr
        assert "Traceback" not in done.stderr
        assert len(done.stderr.splitlines()) == 1
        assert done.stderr.startswith(f"sbl: error: {path}: ")
        assert not (tmp_path / "o").exists()
