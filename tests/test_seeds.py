"""The one derivation of a run's random streams, pinned to the numbers the runs were drawn with."""

from __future__ import annotations

import zlib

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from sbl.errors import ConfigError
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
