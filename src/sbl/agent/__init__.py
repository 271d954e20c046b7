"""The SBL agent: the learning cycle of Fig. 2 with planning and hidden-goal memory."""

from sbl.agent.agent import AgentConfig, SblAgent
from sbl.agent.goals import GoalMemory, GoalScene

__all__ = ["AgentConfig", "GoalMemory", "GoalScene", "SblAgent"]
