"""The old home of :class:`~sbl.arena.world.World`: kept so that its imports keep working."""

from sbl.arena.world import MAX_TRACE_POSES, World, action_index

__all__ = ["MAX_TRACE_POSES", "World", "action_index"]
