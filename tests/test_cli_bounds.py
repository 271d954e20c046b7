"""Issue 32: every option bounded, every float finite, every output encoding printable.

``--dwell`` is at most ``--max-actions`` (dwell actions are outside the cap, so an unbounded
dwell grew a trial's log without end); every float option refuses NaN and infinities in one
line naming it (a NaN passes every comparison a range makes). ``sbl learn`` and ``sbl run``
print on an 8-bit standard output without the rules' symbols (cp1252, a Windows pipe's): rules
in the ASCII notation, other characters as escapes, ``--json`` still the same JSON.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from sbl.cli import main
from sbl.runfiles import INCOMPLETE

LOG = (
    '{"scene": {"Red": {"size": 9, "x": 3, "y": 1}}, "action": "forward"}\n'
    '{"scene": {"Red": {"size": 12, "x": 3, "y": 1}}}\n'
)


def _sbl(argv: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, str, list[str]]:
    with pytest.raises(SystemExit) as stop:
        main(argv)
        raise SystemExit(0)
    captured = capsys.readouterr()
    code = stop.value.code
    return code if isinstance(code, int) else 1, captured.out, captured.err.splitlines()


FLOAT_OPTIONS = ["--range-sector", "--linear-threshold", "--angular-threshold", "--settle"]


@pytest.mark.parametrize("option", FLOAT_OPTIONS)
@pytest.mark.parametrize("value", ["nan", "NaN", "inf", "-inf", "1e400", "-nan"])
def test_a_float_option_refuses_nan_and_infinities(
    option: str, value: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = tmp_path / "run.bag"
    bag.write_bytes(b"")  # refused before the bag is looked at
    code, out, err = _sbl(["learn", str(bag), option, value], capsys)
    assert code == 2 and out == "" and len(err) == 1, err
    assert err[0] == (
        f"sbl: error: Invalid value for '{option}': {value} is not a finite number. "
        "(see 'sbl learn --help')"
    )


@pytest.mark.parametrize(("option", "value"), [("--range-sector", "361"), ("--settle", "-1")])
def test_a_float_option_keeps_its_range(
    option: str, value: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    code, _, err = _sbl(["learn", str(tmp_path / "none.bag"), option, value], capsys)
    assert code == 2 and len(err) == 1 and f"'{option}'" in err[0], err


def test_dwell_is_at_most_the_action_cap(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "out"
    args = ["run", "--goal", "hidden", "--trials", "1", "--max-actions", "10", "--out", str(out)]
    for dwell in ("11", "10000000000"):
        code, stdout, err = _sbl([*args, "--dwell", dwell], capsys)
        assert code == 2 and stdout == "" and len(err) == 1, err
        assert (
            err[0] == f"sbl: error: --dwell must be at most --max-actions (10), got {int(dwell):,}"
        )
        assert not out.exists()  # before any work
    code, _, err = _sbl([*args, "--dwell", "10"], capsys)
    assert code == 0, err
    assert (out / "log.jsonl").is_file() and not (out / INCOMPLETE).exists()


SRC = str(Path(__file__).resolve().parents[1] / "src")


def _sbl_in(encoding: str, *args: str) -> subprocess.CompletedProcess[bytes]:
    env = {**os.environ, "PYTHONIOENCODING": encoding, "PYTHONPATH": SRC}
    return subprocess.run(
        [sys.executable, "-m", "sbl", *args], capture_output=True, env=env, timeout=300
    )


@pytest.mark.parametrize("encoding", ["cp1252", "latin-1"])
def test_sbl_learn_prints_on_an_8_bit_standard_output(encoding: str, tmp_path: Path) -> None:
    log = tmp_path / "run.jsonl"
    log.write_text(LOG)
    ascii_listing = _sbl_in("utf-8", "learn", str(log), "--ascii")
    assert ascii_listing.returncode == 0 and b" -> FORWARD -> " in ascii_listing.stdout
    done = _sbl_in(encoding, "learn", str(log))
    assert done.returncode == 0 and done.stderr == b"", done.stderr
    assert done.stdout == ascii_listing.stdout  # the ASCII notation, chosen by itself
    as_json = _sbl_in(encoding, "learn", str(log), "--json")
    assert as_json.returncode == 0 and as_json.stderr == b"", as_json.stderr
    unicode_json = _sbl_in("utf-8", "learn", str(log), "--json")
    assert b"\\u2192" in as_json.stdout  # escaped in the JSON string, and the same value
    assert json.loads(as_json.stdout.decode(encoding)) == json.loads(unicode_json.stdout)
    assert "\u2192" in json.loads(unicode_json.stdout)["rules"][0]["text"]


def test_sbl_run_prints_paths_on_an_8_bit_standard_output(tmp_path: Path) -> None:
    out = tmp_path / "run \u2184\U0001f600"
    done = _sbl_in("cp1252", "run", "--trials", "1", "--max-actions", "20", "--out", str(out))
    assert done.returncode == 0 and b"Traceback" not in done.stderr, done.stderr
    assert (out / "rules.txt").is_file()
    spelled = str(tmp_path).encode("cp1252") + b"/run \\u2184\\ud83d\\ude00/rules.txt"
    assert b"    rules: " + spelled + b"\n" in done.stdout


# Issue 32's audit: every count option of every command, and the check that bounds it.
_CHECKED_IN_CODE = {
    ("arena", "--seed"),
    ("experiment", "--seeds"),
    ("experiment", "--jobs"),
    ("experiment", "--dpi"),
    ("run", "--seed"),
    ("run", "--max-actions"),
    ("run", "--trials"),
    ("run", "--dwell"),  # at most --max-actions
}


def _number_options() -> list[tuple[str, str, object]]:
    import importlib

    import click

    from sbl.cli import _COMMANDS

    found: list[tuple[str, str, object]] = []
    for name, (module, attr, _) in sorted(_COMMANDS.items()):
        command = getattr(importlib.import_module(module), attr)
        for param in command.params:
            if isinstance(param.type, click.types.IntParamType | click.types.FloatParamType):
                found.append((name, param.opts[0], param.type))
    return found


def test_every_count_option_has_a_maximum_and_every_float_is_finite() -> None:
    import click

    from sbl.bags.command import _FiniteFloat

    for name, option, kind in _number_options():
        if isinstance(kind, click.types.FloatParamType):
            assert isinstance(kind, _FiniteFloat), (name, option)
        elif (name, option) not in _CHECKED_IN_CODE:
            assert isinstance(kind, click.IntRange) and kind.max is not None, (name, option)


@pytest.mark.parametrize(
    ("name", "option"),
    sorted(
        (n, o)
        for n, o, kind in _number_options()
        if "seed" not in o and "Int" in type(kind).__name__
    ),
)
def test_a_huge_count_is_one_line_before_any_work(
    name: str, option: str, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    bag = tmp_path / "run.bag"
    bag.write_bytes(b"")
    model = tmp_path / "model.json"
    from sbl.learner import Learner

    Learner().save(model)
    lead = {
        "learn": ["learn", str(bag)],
        "rules": ["rules", str(model)],
        "run": ["run", "--goal", "hidden"],
        "arena": ["arena"],
        "experiment": ["experiment", "fig6a"],
    }[name]
    out = ["--out", str(tmp_path / "out")] if name in ("run", "arena", "experiment") else []
    code, _, err = _sbl([*lead, option, str(10**30), *out], capsys)
    assert code == 2 and len(err) == 1, err
    assert option in err[0], err
    assert not (tmp_path / "out").exists()
