"""Random streams derived from a run's seed: one rule for ``sbl run`` and ``sbl experiment``.

The rule: run ``seed``'s world is reset with ``seed`` itself and its agent is built with ``seed``
itself (``sbl run --seed 3`` and seed 3 of an experiment give the world and the agent the same
numbers; the SBL agent's parts draw from streams spawned from it, never from the seed's own
stream, which the world draws from). Every other stream (the start poses, a layout, scripted
actions, the world after a fault) is derived from the run's seed and the name of its purpose, so
that changing one part never shifts another's random numbers: :func:`sequence` is the
derivation; :func:`derive` gives it as one integer seed (what an environment's ``reset`` or
``numpy.random.default_rng`` takes).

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

__all__ = ["LEGACY_KEYS", "MAX_SEED", "checked_seed", "derive", "sequence"]

MAX_SEED = 2**63 - 1
"""The largest seed ``sbl`` takes (``sbl run --seed``, an agent's, an arena's ``reset``)."""

LEGACY_KEYS: dict[str, int] = {
    "visible starts": 7,
    "hidden starts": 11,
}
"""Purposes whose key is a fixed small number (``sbl run``'s start poses), not a CRC-32."""


def checked_seed(seed: object, *, where: str) -> int:
    """``seed`` as an ``int`` if it is an integer from 0 to :data:`MAX_SEED`.

    >>> checked_seed(np.int64(3), where="SblAgent")
    3
    >>> checked_seed(-1, where="SblAgent")
    Traceback (most recent call last):
    sbl.errors.ConfigError: SblAgent: seed must be between 0 and 2**63 - 1, got -1

    Raises:
        TypeError: ``seed`` is not an integer (a bool, a float, a string), naming ``where``.
        ConfigError: ``seed`` is negative or beyond :data:`MAX_SEED`.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer):
        raise TypeError(f"{where}: seed must be an integer, got {type(seed).__name__}")
    value = int(seed)
    if not 0 <= value <= MAX_SEED:
        raise ConfigError(f"{where}: seed must be between 0 and 2**63 - 1, got {value}")
    return value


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
