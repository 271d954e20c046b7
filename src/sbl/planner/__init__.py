"""Planning over learned rules: numeric scene prediction, goal distance and lookahead search.

The planner's contracts (what it needs of a model: :class:`~sbl.contracts.PredictiveModel`,
:class:`~sbl.contracts.ScenePredictor`, :class:`~sbl.contracts.AbstractModel`) live in
:mod:`sbl.contracts`; the names are re-exported here for convenience.
"""

from sbl.contracts import PredictiveModel, RuleLike, ScenePredictor
from sbl.planner.compiled import predict_scene
from sbl.planner.distance import FeatureScales, scene_distance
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
