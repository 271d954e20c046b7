"""Planning over learned rules: numeric scene prediction, goal distance and lookahead search."""

from sbl.planner.distance import FeatureScales, scene_distance
from sbl.planner.prediction import PredictiveModel, RuleLike, ScenePredictor, predict_scene
from sbl.planner.search import Plan, PlannerConfig, goal_distance, plan

__all__ = [
    "FeatureScales",
    "Plan",
    "PlannerConfig",
    "PredictiveModel",
    "RuleLike",
    "ScenePredictor",
    "goal_distance",
    "plan",
    "predict_scene",
    "scene_distance",
]
