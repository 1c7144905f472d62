"""Top-down map of a house with the reference path, the agent's path and its candidates."""

from __future__ import annotations

import cv2
import numpy as np

from vlnce_gym.scene.layout import FLOOR_COLORS

PX_PER_M = 40


def _px(xy, origin, h) -> tuple[int, int]:
    return (int((xy[0] - origin[0]) * PX_PER_M), int(h - (xy[1] - origin[1]) * PX_PER_M))


def draw_topdown(house, episode, trajectory: np.ndarray, pose: np.ndarray,
                 candidates: np.ndarray | None = None, agent_radius: float = 0.18) -> np.ndarray:
    """RGB uint8 image: rooms (labelled), furniture, doors, reference (green), agent path (blue)."""
    x0, y0, x1, y1 = house.layout.bounds
    origin = (x0 - 0.5, y0 - 0.5)
    w, h = int((x1 - x0 + 1) * PX_PER_M), int((y1 - y0 + 1) * PX_PER_M)
    img = np.full((h, w, 3), 255, np.uint8)
    for r in house.rooms:
        col = tuple(int(255 * (0.55 + 0.45 * c)) for c in FLOOR_COLORS[r.floor_color])
        cv2.rectangle(img, _px((r.x0, r.y1), origin, h), _px((r.x1, r.y0), origin, h), col, -1)
    for o in house.objects:
        fx0, fy0, fx1, fy1 = o.footprint
        col = (150, 150, 150) if o.blocks else (215, 215, 200)
        cv2.rectangle(img, _px((fx0, fy1), origin, h), _px((fx1, fy0), origin, h), col, -1)
    for wall in house.layout.walls:
        cv2.line(img, _px((wall.x0, wall.y0), origin, h), _px((wall.x1, wall.y1), origin, h), (40, 40, 40), 4)
    for r in house.rooms:
        label = r.room_type
        p = _px((r.x0 + 0.15, (r.y0 + r.y1) / 2), origin, h)
        cv2.putText(img, label, p, cv2.FONT_HERSHEY_SIMPLEX, 0.4, (20, 20, 20), 1, cv2.LINE_AA)
    ref = np.asarray(episode.reference_path)[:, :2]
    cv2.polylines(img, [np.array([_px(p, origin, h) for p in ref], np.int32)], False, (40, 170, 40), 3)
    if len(trajectory) > 1:
        pts = np.array([_px(p, origin, h) for p in trajectory[:, :2]], np.int32)
        cv2.polylines(img, [pts], False, (40, 80, 220), 2)
    goal = episode.goal_position[:2]
    cv2.circle(img, _px(goal, origin, h), int(3.0 * PX_PER_M), (40, 170, 40), 1)
    cv2.drawMarker(img, _px(goal, origin, h), (0, 130, 0), cv2.MARKER_STAR, 14, 2)
    here = _px(pose[:2], origin, h)
    if candidates is not None:
        for heading, dist, valid in candidates:
            if valid > 0.5:
                a = pose[2] + heading
                end = _px(pose[:2] + dist * np.array([np.cos(a), np.sin(a)]), origin, h)
                cv2.line(img, here, end, (230, 140, 0), 1)
                cv2.circle(img, end, 4, (230, 140, 0), -1)
    cv2.circle(img, here, max(3, int(agent_radius * PX_PER_M)), (220, 40, 40), -1)
    tip = _px(pose[:2] + 0.4 * np.array([np.cos(pose[2]), np.sin(pose[2])]), origin, h)
    cv2.line(img, here, tip, (120, 0, 0), 2)
    return img
