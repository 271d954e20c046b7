"""``sbl arena``'s pictures read on their own; every command writes under ``sbl-out/``."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import click
import pytest

from sbl.cli import arena_cmd, cli, main

ROOT = Path(__file__).resolve().parents[2]


def test_the_pictures_are_titled_and_labelled(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    figures: list[Any] = []
    drawn = arena_cmd._png_bytes

    def keep(figure: Any) -> bytes:
        figures.append(figure)
        return drawn(figure)

    monkeypatch.setattr(arena_cmd, "_png_bytes", keep)
    main(["arena", "--steps", "4", "--out", str(tmp_path)])
    camera, topdown = figures
    assert "camera" in camera.get_suptitle()
    for ax in camera.axes:
        assert ax.get_title() and "pixel" in ax.get_xlabel() and "pixel" in ax.get_ylabel()
    (ax,) = topdown.axes
    assert "from above" in ax.get_title()
    assert "m" in ax.get_xlabel() and ax.get_legend() is not None
    assert (tmp_path / "camera.png").read_bytes().startswith(b"\x89PNG")


@pytest.mark.parametrize(
    ("command", "folder"),
    [("run", "sbl-out/run"), ("arena", "sbl-out/arena"), ("experiment", "sbl-out/experiments")],
)
def test_every_command_writes_under_one_ignored_root(command: str, folder: str) -> None:
    sub = cli.get_command(click.Context(cli), command)
    assert sub is not None
    (out,) = [p for p in sub.params if p.name in ("out", "out_text")]
    assert str(out.default) == folder
    assert "sbl-out/" in (ROOT / ".gitignore").read_text().splitlines()
