"""Issue 30: a missing package, module or env id in any ``--env`` form is one line, exit 2.

Each form is run by the real command line in a fresh interpreter in which the package is absent
(``sys.modules[NAME] = None``: importing it raises ``ImportError``, as where it is not
installed): a plain id whose package registers it (``MiniGrid-...``), ``PACKAGE:ID``, a dotted
``module:ID``, an id registered with an entry point in a missing package, a namespaced id
(``ALE/...``), an unknown id, a malformed ``:ID``; and the other imports an option triggers: a
``--wrapper`` of a missing package, a package present whose own dependency is missing. Each
ends with one line naming what is missing and, where one is known, the install command.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

MINIGRID = 'pip install "sbl[minigrid]"'

# Runs `sbl ARGV...` for each argv in turn, in this interpreter, with the modules given absent,
# and prints one JSON row per run: the exit status, standard error, and any traceback.
RUNNER = textwrap.dedent(
    """
    import contextlib, io, json, sys, traceback
    absent, runs = json.loads(sys.argv[1])
    for name in absent:
        sys.modules[name] = None
    from sbl.cli import main
    for argv in runs:
        err = io.StringIO()
        code, crash = None, None
        with contextlib.redirect_stderr(err), contextlib.redirect_stdout(io.StringIO()):
            try:
                main(argv)
            except SystemExit as exc:
                code = exc.code
            except BaseException:
                crash = traceback.format_exc()
        print(json.dumps({"code": code, "err": err.getvalue(), "crash": crash}))
    """
)

# A module that registers ids whose entry points live in packages that are not there.
REGISTERS = textwrap.dedent(
    """
    import gymnasium as gym

    gym.register(id="Borrowed-v0", entry_point="minigrid.envs:EmptyEnv")
    gym.register(id="Nowhere-v0", entry_point="sbl_no_such_package:Env")
    """
)


def _run(tmp_path: Path, absent: list[str], runs: list[list[str]]) -> list[dict[str, object]]:
    (tmp_path / "registers_borrowed.py").write_text(REGISTERS, encoding="utf-8")
    out = str(tmp_path / "out")
    argvs = [["run", *argv, "--out", out] for argv in runs]
    src = Path(__file__).resolve().parents[2] / "src"
    done = subprocess.run(
        [sys.executable, "-c", RUNNER, json.dumps([absent, argvs])],
        capture_output=True,
        text=True,
        timeout=300,
        cwd=tmp_path,
        env={**os.environ, "PYTHONPATH": f"{src}{os.pathsep}{tmp_path}"},
    )
    assert done.returncode == 0, done.stderr
    rows = [json.loads(line) for line in done.stdout.splitlines()]
    assert len(rows) == len(runs)
    return rows


def _one_line(row: dict[str, object]) -> str:
    assert row["crash"] is None, row["crash"]
    assert row["code"] == 2, row
    err = str(row["err"])
    assert "Traceback" not in err
    lines = err.strip().split("\n")
    assert len(lines) == 1, err
    assert lines[0].startswith("sbl: error: ")
    return lines[0]


# (--env and what follows it, what the line must hold)
WITHOUT_MINIGRID: list[tuple[list[str], list[str]]] = [
    (
        ["--env", "MiniGrid-Empty-6x6-v0"],
        ["--env MiniGrid-Empty-6x6-v0:", "no package 'minigrid'", MINIGRID, "PACKAGE:ID"],
    ),
    (
        ["--env", "minigrid:MiniGrid-Empty-6x6-v0"],
        ["--env minigrid:MiniGrid-Empty-6x6-v0:", "no module 'minigrid'", MINIGRID],
    ),
    (
        ["--env", "minigrid.envs:MiniGrid-Empty-6x6-v0"],
        ["--env minigrid.envs:MiniGrid-Empty-6x6-v0:", "no module 'minigrid", MINIGRID],
    ),
    (
        ["--env", "registers_borrowed:Borrowed-v0"],
        ["--env registers_borrowed:Borrowed-v0:", "no module 'minigrid", MINIGRID],
    ),
    (
        ["--env", "registers_borrowed:Nowhere-v0"],
        ["no module 'sbl_no_such_package'", "install the package that provides it"],
    ),
    (
        ["--env", "sbl_no_such_package:Thing-v0"],
        ["no module 'sbl_no_such_package'", "install the package that provides it"],
    ),
    (
        ["--env", "ALE/Pong-v5"],
        ["no package 'ale_py' to register it", "pip install ale-py"],
    ),
    (
        ["--env", "Sblnothing-v0"],
        ["'Sblnothing-v0' is not registered", "name the package that registers it as PACKAGE:ID"],
    ),
    # Issue 32: a typo of a package sbl knows is not repeated as a package to install.
    (
        ["--env", "Minigird-Empty-6x6-v0"],
        ["no package 'minigird' to register it: did you mean 'minigrid'?", MINIGRID],
    ),
    (
        ["--env", "ale_pyy:ALE/Pong-v5"],
        ["there is no module 'ale_pyy': did you mean 'ale_py'? (pip install ale-py)"],
    ),
    (["--env", ":Thing-v0"], ["--env :Thing-v0: expected ID or PACKAGE:ID"]),
    (["--env", "a:b:c"], ["--env a:b:c: expected ID or PACKAGE:ID"]),
    (
        ["--env", "CartPole-v1", "--wrapper", "minigrid.wrappers:RGBImgObsWrapper"],
        ["--wrapper minigrid.wrappers:RGBImgObsWrapper:", "no module 'minigrid", MINIGRID],
    ),
]


def test_every_env_form_without_its_package_is_one_line(tmp_path: Path) -> None:
    rows = _run(tmp_path, ["minigrid"], [argv for argv, _ in WITHOUT_MINIGRID])
    for (argv, parts), row in zip(WITHOUT_MINIGRID, rows, strict=True):
        line = _one_line(row)
        for part in parts:
            assert part in line, (argv, line)
    assert not (tmp_path / "out").exists()  # nothing was run, nothing written


def test_a_package_whose_own_dependency_is_missing_says_which(tmp_path: Path) -> None:
    # MiniGrid installed but its pygame missing: not "there is no package minigrid".
    pytest.importorskip("minigrid", reason='needs the [minigrid] extra (pip install -e ".[dev]")')
    forms = [["--env", "MiniGrid-Empty-6x6-v0"], ["--env", "minigrid:MiniGrid-Empty-6x6-v0"]]
    for row in _run(tmp_path, ["pygame"], forms):
        line = _one_line(row)
        assert "importing 'minigrid' failed, it needs the module 'pygame'" in line, line
        assert MINIGRID in line


def test_an_import_no_check_named_is_still_one_line(tmp_path: Path) -> None:
    # The command line's last net: an ImportError from deep inside is one line with its extra.
    code = textwrap.dedent(
        """
        import sys
        import sbl.cli.run_cmd as run_cmd

        def run_env(*args, **kwargs):
            import ray  # absent below

        run_cmd._run_env = run_env
        sys.modules["ray"] = None
        from sbl.cli import main
        main(["run", "--env", "CartPole-v1", "--out", sys.argv[1]])
        """
    )
    src = Path(__file__).resolve().parents[2] / "src"
    done = subprocess.run(
        [sys.executable, "-c", code, str(tmp_path / "out")],
        capture_output=True,
        text=True,
        timeout=300,
        env={**os.environ, "PYTHONPATH": str(src)},
    )
    assert done.returncode == 2, done.stderr
    assert done.stderr.count("\n") == 1 and "Traceback" not in done.stderr
    assert done.stderr.startswith("sbl: error: import of ray halted")
    assert done.stderr.rstrip().endswith('pip install "sbl[ray]"')
