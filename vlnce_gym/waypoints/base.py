"""The waypoint predictor interface and a registry of implementations chosen by name."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Protocol

import numpy as np

from vlnce_gym.navigation.grid import OccupancyGrid
from vlnce_gym.scene.layout import HouseLayout


@dataclass(frozen=True)
class WaypointQuery:
    """What a predictor may look at for one pose.

    ``grid`` and ``layout`` are ground truth: only the oracle predictor reads them; a learned
    predictor uses ``depth`` (the panorama, (V, H, W, 1) metres) alone.
    """

    pose: np.ndarray  # (x, y, yaw)
    grid: OccupancyGrid
    layout: HouseLayout
    depth: np.ndarray | None = None


class WaypointPredictor(Protocol):
    """Predicts up to K candidate waypoints around the agent."""

    def predict(self, query: WaypointQuery, k: int) -> np.ndarray:
        """(k, 3) float32 rows of (relative heading rad, distance m, valid 0/1); invalid rows last."""
        ...


PREDICTORS: dict[str, Callable[..., WaypointPredictor]] = {}


def register_predictor(name: str):
    """Class decorator adding a predictor to :data:`PREDICTORS` under ``name``."""

    def deco(cls):
        PREDICTORS[name] = cls
        return cls

    return deco


def make_predictor(name: str, **kwargs) -> WaypointPredictor:
    """Build a registered predictor by name."""
    if name not in PREDICTORS:
        raise ValueError(f"unknown waypoint predictor {name!r}; choose one of {sorted(PREDICTORS)}.")
    return PREDICTORS[name](**kwargs)


def pack_candidates(peaks: list[tuple[float, float]], k: int) -> np.ndarray:
    """(k, 3) candidate array from (heading, distance) pairs, padding with invalid rows."""
    out = np.zeros((k, 3), dtype=np.float32)
    for i, (heading, dist) in enumerate(peaks[:k]):
        out[i] = (heading, dist, 1.0)
    return out
