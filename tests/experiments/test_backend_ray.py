"""``--backend ray``: the same files as joblib's, resumed across backends, Ray only when asked.

The Ray tests start a small local Ray instance (two CPUs, a few seconds) and are skipped where Ray
is not installed; CI installs the extra (``pip install -e ".[ray]"``) and runs them. They use the
real agents with tiny parameters: Ray's workers are other processes, where no test double reaches.
"""

from __future__ import annotations

import importlib.util
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from sbl.cli import main
from sbl.experiments import get_experiment
from sbl.experiments.backends import RAY_MISSING
from sbl.experiments.sweep import run_experiment
from sbl.experiments.watermaze import WaterMazeParams

HAS_RAY = importlib.util.find_spec("ray") is not None
needs_ray = pytest.mark.skipif(
    not HAS_RAY, reason='Ray is not installed (an optional extra: pip install -e ".[ray]")'
)

# One xdist worker runs them in turn: each starts and ends a local Ray instance.
pytestmark = pytest.mark.xdist_group("ray")

TINY = WaterMazeParams(trials=3, block=2, max_actions=8)
RUN: dict[str, Any] = {
    "seeds": 2,
    "agents": ("sbl", "random", "qlearning"),
    "params": TINY,
    "progress": False,
}


def _files(root: Path) -> dict[str, bytes]:
    return {p.relative_to(root).as_posix(): p.read_bytes() for p in root.rglob("*") if p.is_file()}


@pytest.fixture
def local_ray() -> Iterator[None]:
    """End the local Ray instance the test's first Ray run starts."""
    import ray

    ray.shutdown()  # a run starts its own instance only when no connection is open
    yield
    ray.shutdown()


@needs_ray
def test_ray_writes_joblibs_bytes_and_each_backend_resumes_the_other(
    tmp_path: Path, local_ray: None
) -> None:
    import ray

    experiment = get_experiment("fig6b")
    by_joblib = run_experiment(experiment, out=tmp_path / "joblib", jobs=2, **RUN)
    by_ray = run_experiment(experiment, out=tmp_path / "ray", jobs=2, backend="ray", **RUN)
    assert ray.cluster_resources()["CPU"] == 2  # --jobs: the local instance's CPUs
    assert (by_joblib.ran, by_ray.ran) == (6, 6)
    expected = _files(tmp_path / "joblib")
    assert {"fig6b/fig6b.csv", "fig6b/summary.md", "fig6b/runs/platform-moves/sbl/seed-1.json"} <= (
        set(expected)
    )
    assert any(name.endswith(".png") for name in expected)
    assert _files(tmp_path / "ray") == expected  # CSV, plots, summary and every stored run

    # Runs stored by one backend are reused by the other; the missing one is recomputed.
    (tmp_path / "ray" / "fig6b" / "runs" / "platform-moves" / "qlearning" / "seed-0.json").unlink()
    resumed = run_experiment(experiment, out=tmp_path / "ray", jobs=2, **RUN)
    assert (resumed.ran, resumed.reused) == (1, 5)
    (tmp_path / "joblib" / "fig6b" / "runs" / "platform-moves" / "sbl" / "seed-1.json").unlink()
    resumed = run_experiment(experiment, out=tmp_path / "joblib", jobs=1, backend="ray", **RUN)
    assert (resumed.ran, resumed.reused) == (1, 5)
    assert _files(tmp_path / "ray") == _files(tmp_path / "joblib") == expected


@needs_ray
def test_no_cluster_at_the_address_exits_2_with_one_line(
    monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
    tmp_path: Path,
    local_ray: None,
) -> None:
    monkeypatch.delenv("RAY_ADDRESS", raising=False)
    monkeypatch.setenv("RAY_TMPDIR", str(tmp_path / "ray"))  # where `auto` looks: no cluster
    argv = ["experiment", "fig6b", "--backend", "ray", "--address", "auto", "--no-progress"]
    with pytest.raises(SystemExit) as exc:
        main([*argv, "--out", str(tmp_path / "out")])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("sbl: error: no Ray cluster at --address auto")


def test_without_ray_the_ray_backend_exits_2_with_one_line(
    monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    monkeypatch.setitem(sys.modules, "ray", None)  # `import ray` fails as if not installed
    with pytest.raises(SystemExit) as exc:
        main(["experiment", "fig6b", "--backend", "ray", "--out", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"sbl: error: {RAY_MISSING}"] and 'pip install -e ".[ray]"' in err[0]
    assert not any(tmp_path.iterdir())


def test_an_address_without_the_ray_backend_exits_2(
    capsys: pytest.CaptureFixture[str], tmp_path: Path
) -> None:
    with pytest.raises(SystemExit) as exc:
        main(["experiment", "fig6b", "--address", "auto", "--out", str(tmp_path)])
    assert exc.value.code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--backend ray" in err[0]


def test_the_joblib_backend_never_imports_ray(tmp_path: Path) -> None:
    script = f"""
import sys
from sbl.cli import experiment_cmd
from sbl.experiments import get_experiment
from sbl.experiments.sweep import run_experiment
from sbl.experiments.watermaze import WaterMazeParams
params = WaterMazeParams(trials=2, block=1, max_actions=5)
result = run_experiment(get_experiment("fig6b"), seeds=1, out={str(tmp_path)!r},
                        agents=("random",), params=params, progress=False)
assert result.ran == 1, result
print("ray" in sys.modules)
"""
    done = subprocess.run(
        [sys.executable, "-c", script], capture_output=True, text=True, check=True
    )
    assert done.stdout.strip() == "False"
