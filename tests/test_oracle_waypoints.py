"""Tests of the oracle waypoint predictor (vlnce_gym.waypoints.oracle) in generated houses."""

from __future__ import annotations

import numpy as np
import pytest

from vlnce_gym.navigation.grid import OccupancyGrid
from vlnce_gym.scene.house import House, generate_house
from vlnce_gym.scene.layout import HouseLayout
from vlnce_gym.waypoints import PREDICTORS, WaypointQuery, make_predictor
from vlnce_gym.waypoints.nms import DISTANCES, NUM_HEADINGS, heading_of_bin
from vlnce_gym.waypoints.oracle import THROUGH_DOOR, OracleWaypointPredictor, free_space_heatmap

K = 5


@pytest.fixture(scope="module")
def house() -> House:
    """The first val_unseen house."""
    return generate_house(10_000)


def random_poses(house: House, n: int, seed: int) -> np.ndarray:
    """n (x, y, yaw) poses on random free cells."""
    grid = house.grid()
    rng = np.random.default_rng(seed)
    cells = np.argwhere(grid.free)
    xy = grid.to_world(cells[rng.choice(len(cells), n, replace=False)])
    return np.column_stack([xy, rng.uniform(-np.pi, np.pi, n)])


def end_points(pose: np.ndarray, cands: np.ndarray) -> np.ndarray:
    """World end points of candidate rows (heading relative to the pose's yaw)."""
    a = pose[2] + cands[:, 0]
    return pose[:2] + cands[:, 1:2] * np.stack([np.cos(a), np.sin(a)], axis=1)


@pytest.fixture(scope="module")
def predictions(house) -> list[tuple[np.ndarray, np.ndarray]]:
    """(pose, candidates) for 150 random free poses."""
    pred = make_predictor("oracle")
    return [(p, pred.predict(WaypointQuery(p, house.grid(), house.layout), K))
            for p in random_poses(house, 150, 0)]


def test_registered() -> None:
    """The oracle is registered under 'oracle' and unknown names raise ValueError."""
    assert PREDICTORS["oracle"] is OracleWaypointPredictor
    with pytest.raises(ValueError, match="oracle"):
        make_predictor("learned-nonexistent")


def test_shape_and_valid_first(predictions) -> None:
    """Output is (K, 3) float32; the valid flag is 0/1 with valid rows first, invalid rows zero."""
    for _, c in predictions:
        assert c.shape == (K, 3) and c.dtype == np.float32
        valid = c[:, 2]
        assert set(np.unique(valid)) <= {0.0, 1.0}
        n = int(valid.sum())
        assert (valid[:n] == 1).all() and (valid[n:] == 0).all()
        assert (c[n:] == 0).all()


def test_at_least_one_candidate(predictions) -> None:
    """Every free pose gets at least one valid candidate."""
    assert all(c[:, 2].sum() >= 1 for _, c in predictions)


def test_k_limits_count(house) -> None:
    """Asking for k candidates returns k rows and at most k valid ones."""
    pred = make_predictor("oracle")
    pose = random_poses(house, 1, 5)[0]
    q = WaypointQuery(pose, house.grid(), house.layout)
    for k in (1, 2, 8, 16):
        c = pred.predict(q, k)
        assert c.shape == (k, 3) and c[:, 2].sum() <= k
    assert pred.predict(q, 1)[0].tolist() == pred.predict(q, 8)[0].tolist()  # strongest first


def test_heading_and_distance_ranges(predictions) -> None:
    """Valid headings lie in [-pi, pi) on the 3-degree grid; distances in [0.5, 3.0] on the bins."""
    for _, c in predictions:
        v = c[c[:, 2] == 1]
        assert ((v[:, 0] >= -np.pi - 1e-6) & (v[:, 0] < np.pi)).all()
        assert ((v[:, 1] >= 0.25) & (v[:, 1] <= 3.0 + 1e-6)).all()
        assert (v[:, 1] >= 0.5 - 1e-6).all()  # min_distance of the default oracle
        assert np.abs(v[:, 1, None] - DISTANCES[None, :]).min(axis=1).max() < 1e-6
        bins = v[:, 0] / (2 * np.pi / NUM_HEADINGS)
        assert np.abs(bins - np.round(bins)).max() < 1e-3


def test_candidates_are_spread(predictions) -> None:
    """Two valid candidates never share a heading bin and distance bin."""
    for _, c in predictions:
        v = c[c[:, 2] == 1][:, :2]
        assert len({(round(float(h), 4), round(float(d), 4)) for h, d in v}) == len(v)


def test_candidate_segments_free(house, predictions) -> None:
    """Every valid candidate's straight segment from the agent is free in the grid."""
    grid = house.grid()
    bad = []
    for pose, c in predictions:
        v = c[c[:, 2] == 1]
        for row, end in zip(v, end_points(pose, v)):
            if not grid.segment_free(pose[:2], end):
                bad.append((pose.round(3).tolist(), float(row[0]), float(row[1])))
    assert not bad, f"(pose, heading, distance) through obstacles: {bad[:5]} ({len(bad)} in all)"


def _door_poses(house: House, grid: OccupancyGrid, layout: HouseLayout):
    """(pose, door, side, through point) for spots 1-2 m in front of a door with sight of it."""
    out = []
    rng = np.random.default_rng(2)
    for d in layout.doors:
        c = np.asarray(d.center)
        normal = np.array([0.0, 1.0]) if d.axis == "x" else np.array([1.0, 0.0])
        for side in (1.0, -1.0):
            for back in (1.0, 1.5, 2.0):
                here = c - side * back * normal
                through = c + side * THROUGH_DOOR * normal
                if grid.is_free(here) and grid.segment_free(here, through):
                    out.append((np.array([*here, rng.uniform(-np.pi, np.pi)]), d, side, through))
    return out


def test_door_in_sight_gets_a_candidate() -> None:
    """Standing 1-2 m before a visible door, some candidate ends within 1 m past it or beyond it."""
    pred = make_predictor("oracle")
    checked, missed = 0, []
    for seed in (10_000, 10_001, 10_002):
        h = generate_house(seed)
        grid = h.grid()
        for pose, d, side, through in _door_poses(h, grid, h.layout):
            here_room = int(grid.room_of(pose[:2]))
            other = d.rooms[1] if here_room == d.rooms[0] else d.rooms[0]
            c = pred.predict(WaypointQuery(pose, grid, h.layout), K)
            ends = end_points(pose, c[c[:, 2] == 1])
            near = np.linalg.norm(ends - through, axis=1) <= 1.0
            beyond = grid.room_of(ends) == other
            checked += 1
            if not (near | beyond).any():
                missed.append((seed, d.door_id, pose.round(2).tolist()))
    assert checked >= 40
    assert not missed, f"(house, door, pose) without a door candidate: {missed}"


def test_free_space_heatmap_respects_free_run(house) -> None:
    """Free-space scores lie in [0, 1] and are zero beyond each heading's free run."""
    grid = house.grid()
    for pose in random_poses(house, 20, 9):
        heat = free_space_heatmap(WaypointQuery(pose, grid, house.layout))
        assert heat.shape == (NUM_HEADINGS, len(DISTANCES))
        assert (heat >= 0).all() and (heat <= 1 + 1e-9).all()
        run = grid.free_run(pose[:2], pose[2] + heading_of_bin(np.arange(NUM_HEADINGS)), 3.0)
        beyond = DISTANCES[None, :] > run[:, None] + 1e-6
        assert (heat[beyond] == 0).all()


def test_heatmap_zero_below_min_distance_without_doors(house) -> None:
    """With no door in reach the oracle heatmap is zero below min_distance (0.5 m)."""
    layout = HouseLayout(house.layout.seed, house.layout.rooms, (), house.layout.walls,
                         house.layout.bounds)
    pred = OracleWaypointPredictor()
    for pose in random_poses(house, 10, 4):
        heat = pred.heatmap(WaypointQuery(pose, house.grid(), layout))
        assert (heat[:, DISTANCES < 0.5] == 0).all()
        assert heat.max() <= 1 + 1e-9


def test_door_bonus_raises_heatmap(house) -> None:
    """In front of a visible door the heatmap exceeds the free-space maximum of 1."""
    grid = house.grid()
    pose = _door_poses(house, grid, house.layout)[0][0]
    assert OracleWaypointPredictor().heatmap(WaypointQuery(pose, grid, house.layout)).max() > 1.0


def test_open_room_candidates_point_to_open_space() -> None:
    """In an empty 6 x 6 m room from the centre, candidates reach at least 2 m."""
    from vlnce_gym.navigation.grid import build_grid
    from vlnce_gym.scene.layout import Room, Wall

    rooms = (Room(0, "hallway", 0.0, 0.0, 6.0, 6.0, "grey"),)
    walls = (Wall(0.0, 0.0, 6.0, 0.0), Wall(0.0, 6.0, 6.0, 6.0), Wall(0.0, 0.0, 0.0, 6.0),
             Wall(6.0, 0.0, 6.0, 6.0))
    layout = HouseLayout(0, rooms, (), walls, (0.0, 0.0, 6.0, 6.0))
    grid = build_grid(layout, [], 0.18)
    pose = np.array([3.0, 3.0, 0.0])
    c = make_predictor("oracle").predict(WaypointQuery(pose, grid, layout), K)
    v = c[c[:, 2] == 1]
    assert len(v) == K
    assert (v[:, 1] >= 2.0).all()
    for end in end_points(pose, v):
        assert grid.segment_free(pose[:2], end)
