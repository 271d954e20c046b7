"""The README's Python example, run as written: it must reach its goal."""

from __future__ import annotations

import re
from pathlib import Path

import pytest

README = Path(__file__).resolve().parents[2] / "README.md"


def _python_block(after_heading: str) -> str:
    text = README.read_text(encoding="utf-8")
    section = text[text.index(after_heading) :]
    match = re.search(r"```python\n(.*?)```", section, flags=re.DOTALL)
    assert match is not None, f"no python block after {after_heading!r} in the README"
    return match.group(1)


def test_the_from_python_example_reaches_its_goal(capsys: pytest.CaptureFixture[str]) -> None:
    code = _python_block("## From Python")
    exec(compile(code, str(README), "exec"), {"__name__": "readme_example"})
    lines = capsys.readouterr().out.splitlines()
    reached, actions = lines[0].split()
    assert reached == "True", f"the README's example printed {lines[0]!r}"
    assert 0 < int(actions) <= 300
    assert len(lines) == 6 and all("->" in line or "→" in line for line in lines[1:])
