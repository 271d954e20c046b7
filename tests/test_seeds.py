"""The one derivation of a run's random streams, pinned to the numbers the runs were drawn with.

And the one rule: ``sbl run --seed N`` and seed N of an experiment reset the world with N and build
the agent with N.
"""

from __future__ import annotations

import zlib
from typing import Any

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sbl import session
from sbl.errors import ConfigError
from sbl.experiments import training
from sbl.experiments.spec import Job
from sbl.experiments.worlds import seeds_for
from sbl.seeds import LEGACY_KEYS, derive, sequence


@given(seed=st.integers(0, 2**63 - 1), purpose=st.sampled_from(["env", "agent", "starts", "x"]))
def test_a_purpose_is_keyed_by_the_crc_of_its_name(seed: int, purpose: str) -> None:
    # What the experiments' seeds_for computed before sbl.seeds owned it.
    crc = zlib.crc32(purpose.encode("utf-8"))
    expected = int(np.random.SeedSequence([seed, crc]).generate_state(1)[0])
    assert derive(seed, purpose) == seeds_for(seed, purpose) == expected


@pytest.mark.parametrize(("purpose", "key"), [("visible starts", 7), ("hidden starts", 11)])
def test_sbl_runs_start_streams_keep_their_old_keys(purpose: str, key: int) -> None:
    assert LEGACY_KEYS[purpose] == key
    for seed in (0, 3, 2**63 - 1):
        ours = np.random.default_rng(sequence(seed, purpose)).random(4)
        theirs = np.random.default_rng([seed, key]).random(4)
        assert ours.tolist() == theirs.tolist()


def test_purposes_give_independent_streams() -> None:
    assert len({derive(0, p) for p in ("env", "agent", "starts", *LEGACY_KEYS)}) == 5
    assert derive(0, "env") != derive(1, "env")


def test_a_negative_seed_is_refused_in_one_line() -> None:
    with pytest.raises(ConfigError, match=r"^seed -1: a run's seed is 0 or more$"):
        derive(-1, "env")


def test_sbl_run_and_an_experiment_seed_the_world_and_the_agent_alike(
    monkeypatch: pytest.MonkeyPatch,
) -> None:
    seen: list[tuple[dict[str, Any], Any]] = []

    def record(env: Any, agent: Any, **kwargs: Any) -> list[Any]:
        seen.append((agent.to_json(), kwargs["seed"]))
        return []

    monkeypatch.setattr(session, "run_trials", record)
    monkeypatch.setattr(training, "run_trials", record)
    session.run_session(seed=3, goal="hidden", trials=1)  # what sbl run --seed 3 runs
    training.EXPERIMENT.run(Job("training", "platform-fixed", "sbl", 3), training.EXPERIMENT.params)
    (run_agent, run_world), (experiment_agent, experiment_world) = seen
    assert run_world == experiment_world == 3
    assert run_agent == experiment_agent  # every part's random stream included
