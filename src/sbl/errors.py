"""The one error hierarchy of ``sbl``: every failure a user can cause is an :class:`SblError`."""

from __future__ import annotations

__all__ = [
    "ConfigError",
    "EnvError",
    "LogError",
    "ModelError",
    "SblError",
    "SblWarning",
    "SceneError",
]


class SblError(Exception):
    """Root of every error ``sbl`` raises on purpose; its message says what and where."""


class SceneError(SblError, ValueError):
    """A scene or percept is malformed (wrong type, NaN, negative size, unknown attribute)."""


class ConfigError(SblError, ValueError):
    """A configuration value is unknown, of the wrong type or out of range."""


class ModelError(ConfigError):
    """A saved model or agent state cannot be read (bad version, unknown operator, truncated).

    A :class:`ConfigError` too: what is saved configures the learner or agent rebuilt from it, so
    a bad one is refused as a bad config is, in one line naming the file and the key.
    """


class LogError(SblError, ValueError):
    """A recorded run (JSON lines) is malformed."""


class EnvError(SblError, RuntimeError):
    """An environment failed: it raised in a call, broke the Gymnasium API or its own spaces.

    Its message names the environment, the call and the step.
    """


class SblWarning(UserWarning):
    """Something ``sbl`` accepted but the user should know (a model's actions the agent lacks)."""
