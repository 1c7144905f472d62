"""Learned waypoint predictor: the depth panorama through :class:`WaypointNet`, then NMS.

It reads only ``query.depth`` (never the grid or the layout), so it needs the env to render
(``render=True``) with the depth sensor on (``sensor={"depth": True}``, the default).

With ``depth_check`` (the default) the heatmap is also zeroed beyond the free run that the
depth panorama shows along each heading (:mod:`vlnce_gym.waypoints.clearance`), the same
obstacle mask the training targets carry, computed from depth instead of the map.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vlnce_gym.waypoints.base import WaypointQuery, pack_candidates, register_predictor
from vlnce_gym.waypoints.nms import DISTANCES, heading_of_bin, nms

DEFAULT_CHECKPOINT = Path(__file__).resolve().parent / "checkpoints" / "learned.pt"


@register_predictor("learned")
class LearnedWaypointPredictor:
    """Candidates from a trained heatmap network (see the module docstring)."""

    def __init__(self, checkpoint: str | Path | None = None, window: tuple[int, int] = (9, 12),
                 threshold: float = 0.02, min_distance: float = 0.5, depth_check: bool = True,
                 clearance: float = 0.18) -> None:
        """Checkpoint (the shipped one when None), NMS window and threshold, shortest candidate,
        whether to mask the heatmap by depth free runs and the disc radius used for them."""
        self.checkpoint = Path(checkpoint) if checkpoint else DEFAULT_CHECKPOINT
        if not self.checkpoint.is_file():
            raise FileNotFoundError(
                f"waypoint checkpoint {self.checkpoint} not found; train one with "
                "`python -m scripts.train_waypoints --out <path>` or reinstall vlnce_gym to get the shipped one.")
        self.window = tuple(window)
        self.threshold = threshold
        self.min_distance = min_distance
        self.depth_check = depth_check
        self.clearance = clearance
        self._model = None
        self.meta: dict = {}

    @property
    def model(self):
        """The network, loaded on first use."""
        if self._model is None:
            from vlnce_gym.waypoints.model import load_checkpoint

            self._model, self.meta = load_checkpoint(self.checkpoint)
        return self._model

    def heatmaps(self, depth: np.ndarray) -> np.ndarray:
        """(B, 120, 12) heatmaps from depth panoramas (B, 12, H, W[, 1]) in metres."""
        import torch

        with torch.inference_mode():
            heat = self.model(torch.as_tensor(np.asarray(depth, dtype=np.float32))).numpy()
        heat[:, :, DISTANCES < self.min_distance] = 0.0
        return heat

    def heatmap(self, query: WaypointQuery) -> np.ndarray:
        """The (120, 12) predicted heatmap for one pose."""
        if query.depth is None:
            raise ValueError(
                "the learned waypoint predictor needs the depth panorama, but the env gave none: "
                "create the env with render=True and sensor depth enabled, or use waypoint_predictor='oracle'.")
        depth = np.asarray(query.depth)
        heat = self.heatmaps(depth[None])[0]
        if self.depth_check:
            from vlnce_gym.waypoints.clearance import depth_free_runs, depth_points, mask_heatmap

            heat = mask_heatmap(heat, depth_free_runs(depth_points(depth), self.clearance))
        return heat

    def candidates_from_heatmap(self, heat: np.ndarray, k: int) -> np.ndarray:
        """(k, 3) candidates from one heatmap by NMS."""
        peaks = nms(heat, k, self.window, self.threshold)
        return pack_candidates([(float(heading_of_bin(i)), float(DISTANCES[j])) for i, j, _ in peaks], k)

    def predict(self, query: WaypointQuery, k: int) -> np.ndarray:
        """Up to k candidates, strongest first."""
        return self.candidates_from_heatmap(self.heatmap(query), k)
