"""What the ``sbl run`` output tests share: a short run's options, and ``sbl run`` in-process."""

from __future__ import annotations

import pytest

from sbl.cli import main

SHORT = ["--trials", "1", "--max-actions", "3"]


def sbl_run(args: list[str], capsys: pytest.CaptureFixture[str]) -> tuple[int, list[str]]:
    """``sbl run ARGS``'s exit status and the lines it wrote to stderr."""
    with pytest.raises(SystemExit) as info:
        main(["run", *args])
        raise SystemExit(0)
    code = info.value.code
    return int(code) if isinstance(code, int) else 1, capsys.readouterr().err.strip().splitlines()
