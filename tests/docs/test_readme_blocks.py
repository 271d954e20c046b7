"""Every code block of the README and of ``docs/*.md``, as copied; the command table's options.

Python blocks are run (a block that imports an optional extra that is not installed is skipped,
and the skip says which extra); the "From Python" example of ``docs/python.md`` is run, with its
checks, by ``test_readme.py``. Shell blocks are checked command by command: every ``sbl``
command is parsed by the real command line (its options and values must be accepted; it is not
run, as some are sweeps of hours), every ``pip install -e`` names extras that exist, every file
named exists. JSON blocks are read as log lines, TOML blocks as arena configs.
"""

from __future__ import annotations

import contextlib
import re
import shlex
import tomllib
from pathlib import Path

import click
import pytest

from sbl.arena import ArenaConfig
from sbl.cli import cli
from sbl.runlog import read_log

ROOT = Path(__file__).resolve().parents[2]
#: The README and every page of docs/: each block of each is checked.
PAGES = {
    path.relative_to(ROOT).as_posix(): path.read_text(encoding="utf-8")
    for path in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
}
BLOCKS = [
    (m.group(1), m.group(2), f"{name}:{text[: m.start()].count(chr(10)) + 1}")
    for name, text in PAGES.items()
    for m in re.finditer(r"^```(\w*)\n(.*?)^```", text, flags=re.DOTALL | re.MULTILINE)
]
#: Modules of the optional extras: a block importing one runs only where it is installed.
EXTRAS = {"stable_baselines3": "rl", "torch": "rl", "ray": "ray", "minigrid": "minigrid"}
PYTHON_PAGE = PAGES["docs/python.md"]
FROM_PYTHON = PYTHON_PAGE[PYTHON_PAGE.index("## A trial") :].split("```python\n")[1].split("```")[0]
COMMAND_LINE = PAGES["docs/command-line.md"]


def _blocks(kind: str) -> list[tuple[str, str]]:
    return [(code, where) for language, code, where in BLOCKS if language == kind]


def test_the_pages_have_blocks_of_every_kind() -> None:
    assert {language for language, _, _ in BLOCKS} >= {"python", "bash", "toml", "json", "text"}
    assert len(PAGES) > 5 and FROM_PYTHON in [c for c, _ in _blocks("python")]


PYTHON = [b for b in _blocks("python") if b[0] != FROM_PYTHON]


@pytest.mark.parametrize(("code", "where"), PYTHON, ids=[where for _, where in PYTHON])
def test_python_blocks_run_as_copied(
    code: str, where: str, capsys: pytest.CaptureFixture[str]
) -> None:
    for module, extra in EXTRAS.items():
        if re.search(rf"^\s*(from|import) {module}\b", code, flags=re.MULTILINE):
            pytest.importorskip(
                module, reason=f'the block needs the [{extra}] extra (pip install -e ".[{extra}]")'
            )
    exec(compile(code, str(ROOT / where.split(":")[0]), "exec"), {"__name__": "readme_block"})
    capsys.readouterr()


def _commands(code: str) -> list[list[str]]:
    commands = []
    for line in code.splitlines():
        line = line.split(" #")[0].strip()
        if not line or line.startswith("#"):
            continue
        commands += [shlex.split(part) for part in line.split("&&")]
    return commands


SHELL = [command for code, _ in _blocks("bash") for command in _commands(code)]


def test_the_shell_blocks_are_found() -> None:
    assert ["sbl", "run"] in SHELL and ["pytest"] in SHELL


@pytest.mark.parametrize("command", SHELL, ids=lambda c: " ".join(c)[:60])
def test_shell_commands_are_valid_as_copied(command: list[str]) -> None:
    program, *args = command
    if program == "sbl":
        name, *rest = args
        sub = cli.get_command(click.Context(cli), name)
        assert sub is not None, f"no command sbl {name}"
        try:
            with contextlib.suppress(click.exceptions.Exit):  # --help, --print-config end at once
                sub.make_context(name, list(rest), parent=click.Context(cli, info_name="sbl"))
        except click.BadParameter as exc:
            # The user's own files (a bag, a log) are not here; every other option must parse.
            if "does not exist" not in str(exc):
                raise
    elif program == "pip":
        extras = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"][
            "optional-dependencies"
        ]
        for target in args:
            if target.startswith(".["):
                for extra in target[2:-1].split(","):
                    assert extra in extras, f"no extra [{extra}] in pyproject.toml"
    elif program in ("python", "pytest"):
        # pytest's arguments are all paths; python's first is its script, the rest the script's.
        for target in args if program == "pytest" else args[:1]:
            if not target.startswith("-") and ("/" in target or target.endswith(".py")):
                assert (ROOT / target.split("::")[0]).exists(), target
    elif program.startswith("."):
        assert (ROOT / program).exists(), program
    else:
        pytest.fail(f"the docs run {program!r}, which this test does not know how to check")


@pytest.mark.parametrize("code", [c for c, _ in _blocks("json")], ids=lambda c: c[:40])
def test_json_blocks_are_log_lines(code: str, tmp_path: Path) -> None:
    path = tmp_path / "log.jsonl"
    path.write_text(code, encoding="utf-8")
    assert read_log(path)


@pytest.mark.parametrize("code", [c for c, _ in _blocks("toml")])
def test_toml_blocks_are_arena_configs(code: str) -> None:
    ArenaConfig.from_mapping(tomllib.loads(code))


def _row(command: str) -> str:
    rows = [line for line in COMMAND_LINE.splitlines() if line.startswith(f"| `sbl {command} ")]
    assert len(rows) == 1, f"the command table has {len(rows)} rows for sbl {command}"
    return rows[0]


@pytest.mark.parametrize("name", ["run", "learn", "rules", "arena", "experiment"])
def test_the_command_table_lists_every_option(name: str) -> None:
    command = cli.get_command(click.Context(cli), name)
    assert command is not None
    row = _row(name)
    for parameter in command.params:
        if isinstance(parameter, click.Option):
            for option in parameter.opts + parameter.secondary_opts:
                if option.startswith("--") and option != "--help":
                    assert f"[{option}" in row or f"|{option}" in row, f"sbl {name} {option}"
