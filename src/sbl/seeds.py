"""Random streams derived from a run's seed: one function decides them all.

A run draws its environment, its agent, its starts and its scripted actions from separate
streams, each derived from the run's seed and the name of its purpose, so that changing one part
never shifts another's random numbers. :func:`sequence` is the derivation; :func:`derive` gives
it as one integer seed (what an environment's ``reset``, an agent or ``numpy.random.default_rng``
takes).

A purpose is keyed by the CRC-32 of its name, except the few listed in :data:`LEGACY_KEYS`,
which keep the small numbers they were drawn with before this module existed (so their runs
stay what they were).

>>> derive(0, "env") == derive(0, "env") != derive(0, "agent")
True
>>> sequence(3, "visible starts").entropy, sequence(3, "visible starts").spawn_key
([3, 7], ())
"""

from __future__ import annotations

import zlib

import numpy as np

from sbl.errors import ConfigError

__all__ = ["LEGACY_KEYS", "derive", "sequence"]

LEGACY_KEYS: dict[str, int] = {
    "visible starts": 7,
    "hidden starts": 11,
}
"""Purposes whose key is a fixed small number (``sbl run``'s start poses), not a CRC-32."""


def _key(purpose: str) -> int:
    legacy = LEGACY_KEYS.get(purpose)
    return zlib.crc32(purpose.encode("utf-8")) if legacy is None else legacy


def sequence(seed: int, purpose: str) -> np.random.SeedSequence:
    """The seed sequence of ``purpose`` (``"env"``, ``"agent"``, ``"starts"``…) in run ``seed``.

    Raises:
        ConfigError: ``seed`` is negative.
    """
    if seed < 0:
        raise ConfigError(f"seed {seed}: a run's seed is 0 or more")
    return np.random.SeedSequence([seed, _key(purpose)])


def derive(seed: int, purpose: str) -> int:
    """An independent integer seed for ``purpose`` in run ``seed`` (see :func:`sequence`).

    Raises:
        ConfigError: ``seed`` is negative.
    """
    return int(sequence(seed, purpose).generate_state(1)[0])
