"""The SBL agent: the learning cycle of Fig. 2 with planning and hidden-goal memory.

Build it with :func:`build_agent` (a preset of :data:`PRESETS` and overrides by concern); its
parts (planner, goal source, explorer) are chosen by name from :data:`PLANNERS`,
:data:`GOAL_SOURCES` and :data:`EXPLORERS`, where new ones are registered.
"""

from sbl.agent.agent import PredictorFactory, SblAgent
from sbl.agent.build import build_agent, preset
from sbl.agent.config import (
    ARENA_AGENT,
    GENERAL_AGENT,
    PRESETS,
    AgentConfig,
    ExplorerSettings,
    GoalSettings,
    PlannerSettings,
    with_overrides,
)
from sbl.agent.goals import GoalMemory, GoalScene
from sbl.agent.parts import (
    EXPLORERS,
    GOAL_SOURCES,
    PLANNERS,
    AgentContext,
    Explorer,
    GoalSource,
    Planner,
    register_explorer,
    register_goal_source,
    register_planner,
)

__all__ = [
    "ARENA_AGENT",
    "EXPLORERS",
    "GENERAL_AGENT",
    "GOAL_SOURCES",
    "PLANNERS",
    "PRESETS",
    "AgentConfig",
    "AgentContext",
    "Explorer",
    "ExplorerSettings",
    "GoalMemory",
    "GoalScene",
    "GoalSettings",
    "GoalSource",
    "Planner",
    "PlannerSettings",
    "PredictorFactory",
    "SblAgent",
    "build_agent",
    "preset",
    "register_explorer",
    "register_goal_source",
    "register_planner",
    "with_overrides",
]
