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


class FakeClock:
    def __init__(self) -> None:
        self.now = 1000.0

    def __call__(self) -> float:
        return self.now


def test_no_eta_until_the_rate_has_settled() -> None:
    clock = FakeClock()
    bar = SweepBar("x", [100] * 10, enabled=False, clock=clock)
    assert bar.eta() is None and "ETA settling" in bar.postfix()
    clock.now += 10
    bar.report(0, 50)  # 5 % done, no run finished
    assert bar.eta() is None and "ETA settling" in bar.postfix()
    clock.now += 10
    bar.report(1, 50)  # 10 % done: settled; 100 actions in 20 s, 900 left
    assert bar.eta() == pytest.approx(180.0)
    assert bar.postfix() == "runs 0/10, 5 actions/s, ETA 03:00"
    bar.close()


def test_three_finished_runs_settle_the_rate_too() -> None:
    clock = FakeClock()
    bar = SweepBar("x", [1] * 100, enabled=False, unit="runs", clock=clock)
    for index in range(3):
        assert bar.eta() is None
        clock.now += 60
        bar.finish(index)
    # 3 runs in 3 minutes, 97 left: 97 minutes, in runs (the units planned).
    assert bar.eta() == pytest.approx(97 * 60.0)
    assert bar.postfix() == "runs 3/100, 1 runs/min, ETA 1:37:00"
    bar.close()


def test_the_rate_is_averaged_over_the_whole_run_not_the_last_reports() -> None:
    # Four jobs of 1,000 actions, each 5 s at 2 actions a second then 5 s at 18, over and over
    # (10 a second on average: all done at 100 s), reporting every half second. The rate of the
    # last few reports is 8 or 72 a second, an ETA 9 times another; the run's average puts the
    # end between 100 s and 136 s from the first ETA on, within 13 % of it from 30 s on.
    def count(t: float) -> int:
        whole, rest = divmod(t, 10.0)
        return int(100 * whole + (2 * rest if rest <= 5 else 10 + 18 * (rest - 5)))

    clock = FakeClock()
    start = clock.now
    bar = SweepBar("x", [1000] * 4, enabled=False, clock=clock)
    ends: list[tuple[float, float]] = []
    for tick in range(1, 200):
        clock.now = start + tick * 0.5
        for index in range(4):
            bar.report(index, count(tick * 0.5))
        eta = bar.eta()
        if eta is not None:
            ends.append((tick * 0.5, tick * 0.5 + eta))
    assert ends[0][0] == 10.0  # settled at 10 %: 400 actions
    assert all(100.0 <= end <= 136.4 for _, end in ends)
    assert all(end <= 113.0 for t, end in ends if t >= 30)
    for index in range(4):
        bar.finish(index)
    assert bar.eta() is None  # all done: nothing left
    bar.close()


def test_the_bar_shows_the_rate_and_eta(capsys: pytest.CaptureFixture[str]) -> None:
    import io

    clock = FakeClock()
    shown = io.StringIO()
    bar = SweepBar("fig6a", [100, 100], enabled=True, clock=clock, file=shown)
    clock.now += 30
    bar.finish(0)
    bar.close()
    line = shown.getvalue().replace("\r", "\n").strip().splitlines()[-1]
    assert line.startswith("fig6a:  50%|")
    assert line.endswith("| 100/200 actions [00:00, runs 1/2, 3.33 actions/s, ETA 00:30]")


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
    assert "64.0/64.0 actions [" in err or "64/64 actions [" in err  # 2 seeds × 4 trials × 8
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
