"""Episode sampling in one house: a goal by a landmark, a start rooms away, the reference path."""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from vlnce_gym.episodes.instructions import encode, path_rooms
from vlnce_gym.episodes.language import CURRENT_VERSION, make_writer
from vlnce_gym.episodes.schema import Episode, yaw_to_quaternion
from vlnce_gym.navigation.geodesic import GeodesicField, path_length
from vlnce_gym.scene.house import House, scene_id_for

MIN_GEODESIC = 5.0
MAX_GEODESIC = 20.0
MIN_ROOM_CHANGES = 1
MAX_ROOM_CHANGES = 4
GOAL_RADIUS = 3.0
REFERENCE_SPACING = 0.25


def main_free_space(house: House, agent_radius: float) -> np.ndarray:
    """Free cells of the largest connected free region (where every door lies)."""
    grid = house.grid(agent_radius)
    cached = getattr(grid, "_main", None)
    if cached is None:
        labels, n = ndimage.label(grid.free)
        sizes = np.bincount(labels.ravel())
        sizes[0] = 0
        cached = labels == int(sizes.argmax())
        grid._main = cached  # type: ignore[attr-defined]
    return cached


def _goal_cells(house: House, main: np.ndarray, obj, agent_radius: float) -> np.ndarray:
    """Free cells in the landmark's room 0.2-1.0 m from its footprint."""
    grid = house.grid(agent_radius)
    cells = np.argwhere(main & (grid.room_ids == obj.room_id))
    if len(cells) == 0:
        return cells
    xy = grid.to_world(cells)
    x0, y0, x1, y1 = obj.footprint
    dx = np.maximum(np.maximum(x0 - xy[:, 0], xy[:, 0] - x1), 0)
    dy = np.maximum(np.maximum(y0 - xy[:, 1], xy[:, 1] - y1), 0)
    d = np.hypot(dx, dy)
    return cells[(d > 0.2) & (d < 1.0)]


def sample_episode(
    house: House,
    rng: np.random.Generator,
    episode_id: int,
    agent_radius: float = 0.18,
    tries: int = 60,
    version: int = CURRENT_VERSION,
) -> Episode:
    """Sample one episode in a house.

    The goal stands next to a landmark object; the start lies 5-20 m away by geodesic distance
    and 1-4 room changes away. The reference path is the taut shortest path resampled every
    0.25 m, and the instruction describes it. ``version`` picks the instruction generator (1:
    templates, 2: R2R-like English, 3: v2 with far more words); every draw that places the route
    comes before the writer's, so every version gives the same start, goal and path. The scene
    id names the version. Version 1 episodes carry token ids under the v1 word vocabulary;
    versions 2 and 3 leave ``instruction_tokens`` empty (tokenize with :mod:`vlnce_gym.tokenizer`).

    Raises:
        RuntimeError: No valid start/goal pair after ``tries`` attempts.
    """
    grid = house.grid(agent_radius)
    main = main_free_space(house, agent_radius)
    landmarks = [o for o in house.objects if o.category != "rug"]
    if not landmarks:
        raise RuntimeError(f"house {house.scene_id} has no landmark objects to stop by.")
    writer = make_writer(house, rng, version)  # validates the version before any draw
    for _ in range(tries):
        obj = landmarks[int(rng.integers(len(landmarks)))]
        goals = _goal_cells(house, main, obj, agent_radius)
        if len(goals) == 0:
            continue
        goal = grid.to_world(goals[int(rng.integers(len(goals)))])
        field = GeodesicField(grid, goal)
        ok = main & (field.field >= MIN_GEODESIC) & (field.field <= MAX_GEODESIC)
        ok &= (grid.room_ids >= 0) & (grid.room_ids != obj.room_id)
        starts = np.argwhere(ok)
        if len(starts) == 0:
            continue
        # Farther starts are likelier, which brings the mean geodesic near R2R-CE's ~10 m.
        weight = field.field[starts[:, 0], starts[:, 1]]
        start = grid.to_world(starts[int(rng.choice(len(starts), p=weight / weight.sum()))])
        path = field.shortest_path(start, REFERENCE_SPACING)
        rooms = path_rooms(grid.room_of(path))
        if not MIN_ROOM_CHANGES <= len(rooms) - 1 <= MAX_ROOM_CHANGES or rooms[-1].room_id != obj.room_id:
            continue
        yaw = float(rng.uniform(-np.pi, np.pi))
        written = writer.write_full(path, yaw, obj) if version >= 2 else None
        text, subs = (written.text, written.sub_instructions) if written else writer.write(path, yaw, obj)
        geodesic = float(field.distance(start))
        if not np.isfinite(geodesic):
            raise RuntimeError(f"unreachable goal sampled in {house.scene_id}; this is a bug.")
        return Episode(
            episode_id=int(episode_id),
            trajectory_id=int(episode_id),
            scene_id=scene_id_for(house.seed, version),
            start_position=[float(start[0]), float(start[1]), 0.0],
            start_rotation=yaw_to_quaternion(yaw),
            goals=[{"position": [float(goal[0]), float(goal[1]), 0.0], "radius": GOAL_RADIUS}],
            instruction={"instruction_text": text,
                         "instruction_tokens": encode(text) if version == 1 else []},
            reference_path=[[float(p[0]), float(p[1]), 0.0] for p in path],
            info={
                "geodesic_distance": geodesic,
                "reference_length": path_length(path),
                "sub_instructions": subs,
                **({"sub_paths": [list(r) for r in written.sub_paths]} if written else {}),
                "rooms": [house.rooms[r.room_id].room_type for r in rooms],
                "goal_object": {"object_id": obj.object_id, "category": obj.category},
            },
        )
    raise RuntimeError(f"no valid episode found in {house.scene_id} after {tries} tries.")
