"""The error of a bag that cannot be learned from."""

from __future__ import annotations

from sbl.errors import SblError

__all__ = ["BagError"]


class BagError(SblError, ValueError):
    """A ROS bag is unreadable, or holds no topic, message or timing ``sbl learn`` can use.

    Its message is one line that names the bag and, where there is one, the topic.
    """
