"""Issue 32: every option bounded, every float finite, every output encoding printable.

``--dwell`` is at most ``--max-actions`` (dwell actions are outside the cap, so an unbounded
dwell grew a trial's log without end); every float option refuses NaN and infinities in one
line naming it (a NaN passes every comparison a range makes).
"""

from __future__ import annotations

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
