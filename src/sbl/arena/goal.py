"""The old name of :mod:`sbl.arena.goal_view` (the visible goal's view): kept so imports work."""

from sbl.arena.goal_view import goal_heading, goal_pose

__all__ = ["goal_heading", "goal_pose"]
