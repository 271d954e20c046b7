"""Issue 22: the Gymnasium face keeps the library's promises (seeds, order of calls)."""

from __future__ import annotations

import numpy as np
import pytest

from sbl.arena import ArenaEnv
from sbl.errors import SblError


@pytest.mark.parametrize("seed", [0, 7, 2**63 - 1, np.int64(5), np.uint32(9), np.int8(3)])
def test_reset_accepts_ints_and_numpy_integers_up_to_2_63_minus_1(seed: object) -> None:
    env = ArenaEnv()
    _, info = env.reset(seed=seed)  # type: ignore[arg-type]
    again = ArenaEnv()
    _, same = again.reset(seed=int(seed))  # type: ignore[call-overload]
    assert info["scene"] == same["scene"]


@pytest.mark.parametrize("seed", [1.0, 1.5, "3", True, [1], b"1"])
def test_reset_refuses_other_kinds_of_seed_with_type_error(seed: object) -> None:
    with pytest.raises(TypeError, match="seed must be an integer"):
        ArenaEnv().reset(seed=seed)  # type: ignore[arg-type]


@pytest.mark.parametrize("seed", [-1, 2**63, 2**70, np.int64(-3), np.uint64(2**64 - 1)])
def test_reset_refuses_seeds_out_of_range_with_an_sbl_error(seed: object) -> None:
    with pytest.raises(SblError, match=r"seed must be between 0 and 2\*\*63 - 1"):
        ArenaEnv().reset(seed=seed)  # type: ignore[arg-type]


def test_stepping_before_reset_or_after_close_is_an_sbl_error() -> None:
    env = ArenaEnv()
    with pytest.raises(SblError, match="call reset"):
        env.step(0)
    env.reset(seed=0)
    env.step(np.int64(1))
    env.close()
    with pytest.raises(SblError, match="closed"):
        env.step(0)
    with pytest.raises(SblError, match="closed"):
        env.reset(seed=0)
