"""Candidate waypoint predictors (the oracle registers itself on import)."""

from vlnce_gym.waypoints import oracle  # noqa: F401  (registers "oracle")
from vlnce_gym.waypoints.base import PREDICTORS, WaypointPredictor, WaypointQuery, make_predictor

__all__ = ["PREDICTORS", "WaypointPredictor", "WaypointQuery", "make_predictor"]
