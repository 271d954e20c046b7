"""Figures a reviewer accepts: bounded intervals, none from too few seeds, formats, progress."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from sbl.cli import main
from sbl.errors import ConfigError
from sbl.experiments import get_experiment, progress
from sbl.experiments.plots import FigureFormat, figure_format, parse_formats, plot_lines
from sbl.experiments.progress import SweepBar, counting, reporting
from sbl.experiments.stats import MIN_SEEDS, mean_ci
from sbl.experiments.sweep import run_experiment
from sbl.experiments.tables import fmt_ci
from sbl.experiments.watermaze import WaterMazeParams
from sbl.percepts import Scene
from sbl.runner import StepRecord

TINY_MAZE = WaterMazeParams(trials=4, block=2, max_actions=8)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.integers(0, 300), min_size=MIN_SEEDS, max_size=40))
def test_intervals_of_a_capped_count_stay_within_its_bounds(values: list[int]) -> None:
    mean, lo, hi = mean_ci([float(v) for v in values])
    assert 0.0 <= lo <= mean <= hi <= 300.0
    assert min(values) <= lo and hi <= max(values)


@pytest.mark.parametrize("n", range(1, MIN_SEEDS))
def test_no_interval_from_fewer_than_five_seeds(n: int) -> None:
    values = [0.0, 300.0, 5.0, 72.0][:n]
    mean, lo, hi = mean_ci(values)
    assert mean == pytest.approx(sum(values) / n)
    assert math.isnan(lo) and math.isnan(hi)
    assert fmt_ci(values) == f"{sum(values) / n:.1f} (n={n})"


def test_a_summary_of_two_seeds_says_why_it_has_no_intervals(tmp_path: Path) -> None:
    result = run_experiment(
        get_experiment("fig6a"),
        seeds=2,
        out=tmp_path,
        agents=("random",),
        progress=False,
        params=TINY_MAZE,
    )
    markdown = result.summary.markdown
    assert "No interval is given where fewer than 5 seeds were run (here 2)" in markdown
    assert "[" not in markdown.split("| random |")[1].splitlines()[0]  # no interval in its row


def test_figures_are_written_in_every_format_asked(tmp_path: Path) -> None:
    series = {"sbl": {1.0: [3.0] * 5, 2.0: [2.0] * 5}}
    with figure_format(FigureFormat(("png", "pdf", "svg"), 72)):
        first = plot_lines(tmp_path / "f.png", series, title="t", xlabel="x", ylabel="y")
    assert first == tmp_path / "f.png"
    assert (tmp_path / "f.png").read_bytes().startswith(b"\x89PNG")
    assert (tmp_path / "f.pdf").read_bytes().startswith(b"%PDF")
    assert b"<svg" in (tmp_path / "f.svg").read_bytes()[:2000]


def test_dpi_sets_the_png_resolution(tmp_path: Path) -> None:
    from matplotlib import image

    series = {"sbl": {1.0: [3.0] * 5}}
    sizes = []
    for dpi in (50, 100):
        with figure_format(FigureFormat(("png",), dpi)):
            path = plot_lines(tmp_path / f"d{dpi}.png", series, title="t", xlabel="x", ylabel="y")
        sizes.append(image.imread(path).shape[1])
    assert sizes[1] == pytest.approx(2 * sizes[0], rel=0.02)


@pytest.mark.parametrize(
    ("formats", "dpi", "message"),
    [("png,gif", 110, "unknown format 'gif'"), ("", 110, "--format"), ("png", 5, "--dpi")],
)
def test_bad_formats_and_dpi_are_refused(formats: str, dpi: int, message: str) -> None:
    with pytest.raises(ConfigError, match=message):
        FigureFormat(parse_formats(formats), dpi)


def test_the_cli_refuses_a_bad_format_with_one_line(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["experiment", "fig6a", "--format", "png,bmp", "--out", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown format 'bmp'" in err[0]


def test_table1_plots_whole_trials_and_marks_the_fault(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    from sbl.experiments import table1

    calls: list[dict[str, Any]] = []

    def capture(path: Path, series: object, **kw: Any) -> Path:
        calls.append(kw)
        return path

    monkeypatch.setattr(table1, "plot_lines", capture)
    rows = [
        {"config": config, "agent": "sbl", "seed": "0", "trial": str(k), "actions": "5"}
        | {"after_fault": "true" if config == "rotate-camera" and k >= 2 else "false"}
        for config in ("none", "rotate-camera")
        for k in range(4)
    ]
    table1._plot(rows, tmp_path)
    none, rotated = calls
    assert none["xticks"] == [1, 2, 3, 4] and none["marks"] == []
    assert rotated["marks"] == [(2.5, "rotate-camera=90 from here")]


def _step(index: int, *, dwelling: bool = False) -> StepRecord:
    scene = Scene.from_json({})
    return StepRecord(index, scene, "a", scene, 0.0, {}, None, None, None, dwelling)


def test_counting_reports_actions_of_the_plan_trial_by_trial(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    monkeypatch.setattr(progress, "REPORT_INTERVAL_S", 0.0)
    reports: list[int] = []
    seen: list[int] = []
    with reporting(reports.append):
        count = counting(10, lambda step: seen.append(step.index))
        assert count is not None
        for index in (1, 2, 3):  # a trial reached after 3 actions
            count(_step(index))
        count(_step(4, dwelling=True))  # dwelling is not counted
        for index in (1, 2):  # the next trial: the first counted its whole cap
            count(_step(index))
    assert reports == [1, 2, 3, 11, 12]
    assert seen == [1, 2, 3, 4, 1, 2]
    assert counting(10) is None  # outside a sweep, nothing is counted


def test_the_bar_counts_actions_done_of_planned() -> None:
    bar = SweepBar("x", [100, 100], enabled=False)
    bar.report(0, 40)
    bar.report(0, 30)  # a stale count
    assert bar.done == 40
    bar.finish(1)
    assert bar.done == 140
    bar.report(1, 50)  # after its end, a job's count changes nothing
    bar.finish(0)
    assert bar.done == 200 and bar.finished_runs == 2
    bar.close()


@pytest.mark.parametrize("jobs", [1, 2])
def test_progress_is_shown_in_actions_with_runs(
    jobs: int, tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    run_experiment(
        get_experiment("fig6a"),
        seeds=2,
        out=tmp_path,
        jobs=jobs,
        agents=("random",),
        progress=True,
        params=TINY_MAZE,
    )
    err = capsys.readouterr().err
    assert "64.0/64.0 [" in err or "64/64 [" in err  # 2 seeds × 4 trials × 8 actions
    assert "runs 2/2" in err
    assert not (tmp_path / "fig6a" / "runs" / ".progress").exists()


@pytest.mark.xdist_group("ray")
def test_ray_keeps_its_log_lines_off_the_terminal(
    tmp_path: Path, capfd: pytest.CaptureFixture[str]
) -> None:
    ray = pytest.importorskip("ray", reason='Ray is not installed (pip install -e ".[ray]")')
    ray.shutdown()
    try:
        run_experiment(
            get_experiment("fig6a"),
            seeds=2,
            out=tmp_path,
            jobs=2,
            agents=("random",),
            progress=True,
            params=TINY_MAZE,
            backend="ray",
        )
    finally:
        ray.shutdown()
    err = capfd.readouterr().err
    lines = [line for line in err.replace("\r", "\n").splitlines() if line.strip()]
    assert lines and all(line.startswith("fig6a:") for line in lines), lines[:5]
    assert "runs 2/2" in err
