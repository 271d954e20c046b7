"""The SBL agent: the learning cycle of Fig. 2 with planning and hidden-goal memory."""

from sbl.agent.agent import ARENA_AGENT, AgentConfig, SblAgent
from sbl.agent.goals import GoalMemory, GoalScene

__all__ = ["ARENA_AGENT", "AgentConfig", "GoalMemory", "GoalScene", "SblAgent"]
