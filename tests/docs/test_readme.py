"""The README as a guide: its two commands, what it says ``sbl run`` shows, its links.

The "From Python" example of ``docs/python.md`` is run as written and must reach its goal; the
README's "What you see" must be what ``sbl run`` prints (its trial lines, two of its rules and
every file it writes); every relative link of the README and of ``docs/`` must lead somewhere.
"""

from __future__ import annotations

import re
import tomllib
from pathlib import Path

import pytest

from sbl.cli import main
from sbl.runfiles import INCOMPLETE, RUN_OUTPUTS

ROOT = Path(__file__).resolve().parents[2]
README = ROOT / "README.md"
DOCS = sorted((ROOT / "docs").glob("*.md"))
TEXT = README.read_text(encoding="utf-8")


def _section(text: str, heading: str) -> str:
    """The text under ``heading`` (a whole heading line), up to the next heading of its level."""
    level = heading.split(" ")[0]
    start = text.index(f"\n{heading}\n") + len(heading) + 2
    end = text.find(f"\n{level} ", start)
    return text[start : end if end >= 0 else None]


def _blocks(text: str, language: str) -> list[str]:
    return re.findall(rf"^```{language}\n(.*?)^```", text, flags=re.DOTALL | re.MULTILINE)


def test_the_from_python_example_reaches_its_goal(capsys: pytest.CaptureFixture[str]) -> None:
    path = ROOT / "docs" / "python.md"
    code = _blocks(_section(path.read_text(encoding="utf-8"), "## A trial"), "python")[0]
    exec(compile(code, str(path), "exec"), {"__name__": "readme_example"})
    lines = capsys.readouterr().out.splitlines()
    reached, actions = lines[0].split()
    assert reached == "True", f"the example printed {lines[0]!r}"
    assert 0 < int(actions) <= 300
    assert len(lines) == 6 and all("->" in line or "→" in line for line in lines[1:])


def test_the_two_commands_are_the_install_the_demo_and_the_tests() -> None:
    [block, *_] = _blocks(_section(TEXT, "## Two commands"), "bash")
    commands = [line for line in block.splitlines() if line and not line.startswith("#")]
    assert commands == ["pip install -e . && sbl run", 'pip install -e ".[dev]" && pytest']
    # `sbl` is the package's own command, and CI runs the test command as the README writes it.
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
    assert project["project"]["scripts"]["sbl"] == "sbl.cli:main"
    assert 'pip install -e ".[dev]" && pytest\n' in (ROOT / ".ci" / "run").read_text()


def test_what_you_see_is_what_sbl_run_prints(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    section = _section(TEXT, "## What you see")
    shown, rules = _blocks(section, "text")
    out = tmp_path / "run"
    main(["run", "--out", str(out)])  # `sbl run` as the README runs it, into another folder
    printed = capsys.readouterr().out.splitlines()
    expected = "the README's 'What you see' is not what `sbl run` prints now: update it"
    assert printed[: len(shown.splitlines())] == shown.splitlines(), expected
    learned = (out / "rules.txt").read_text(encoding="utf-8").splitlines()
    for rule in rules.splitlines():
        assert rule in learned, f"{expected} (rule {rule.split()[0]})"
    # The table names every file the run wrote, and every file a run writes.
    listed = set(re.findall(r"^\| `(\w+\.\w+)` \|", section, flags=re.MULTILINE))
    assert listed == set(RUN_OUTPUTS) - {INCOMPLETE}
    assert {p.name for p in out.iterdir() if not p.name.startswith(".")} == listed
    assert "(docs/images/trace.png)" in section and (ROOT / "docs/images/trace.png").is_file()


_LINK = re.compile(r"\]\(([^)\s]+)\)")


def _anchors(text: str) -> set[str]:
    # GitHub's heading anchors: lower case, punctuation but '-' and '_' dropped, spaces to '-'.
    headings = re.findall(r"^#+ (.+)$", text, flags=re.MULTILINE)
    return {re.sub(r"[^\w\- ]", "", h.lower()).replace(" ", "-") for h in headings}


@pytest.mark.parametrize("page", [README, *DOCS], ids=lambda p: p.name)
def test_every_relative_link_leads_somewhere(page: Path) -> None:
    text = page.read_text(encoding="utf-8")
    # Code blocks hold no links (a command's `[--x](...)` is not one).
    prose = re.sub(r"^```.*?^```", "", text, flags=re.DOTALL | re.MULTILINE)
    for target in _LINK.findall(prose):
        if re.match(r"[a-z]+:", target):
            continue  # https:, mailto:
        path, _, anchor = target.partition("#")
        linked = (page.parent / path).resolve() if path else page
        assert linked.exists(), f"{page.name}: {target} does not exist"
        if anchor and linked.suffix == ".md":
            assert anchor in _anchors(linked.read_text(encoding="utf-8")), (
                f"{page.name}: {target}: no such heading"
            )


def test_the_readme_links_every_page_of_docs() -> None:
    linked = set(re.findall(r"\(docs/([\w-]+\.md)", TEXT))
    assert linked == {page.name for page in DOCS}
