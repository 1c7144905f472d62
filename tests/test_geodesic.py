"""Tests of geodesic fields and shortest paths (vlnce_gym.navigation.geodesic), hand-made grids."""

from __future__ import annotations

import numpy as np
import pytest

from vlnce_gym.navigation.geodesic import GeodesicField, path_length, resample, string_pull
from vlnce_gym.navigation.grid import OccupancyGrid

RES = 0.05


def make_grid(free: np.ndarray) -> OccupancyGrid:
    """An OccupancyGrid with origin (0, 0) and 5 cm cells from a free mask (rows = y)."""
    return OccupancyGrid((0.0, 0.0), RES, ~free, free, np.zeros(free.shape, dtype=np.int16))


def wall_with_gap() -> OccupancyGrid:
    """6 x 4 m open room; a wall x in [3.0, 3.1), y in [0, 3.0) leaves a 1 m gap at the top."""
    free = np.ones((80, 120), dtype=bool)
    free[:60, 60:62] = False
    return make_grid(free)


def l_corridor() -> OccupancyGrid:
    """An L-shaped 1 m corridor: x in [0, 1] for y in [0, 6], then y in [5, 6] for x in [0, 6]."""
    free = np.zeros((120, 120), dtype=bool)
    free[:, :20] = True
    free[100:, :] = True
    return make_grid(free)


def centre(grid: OccupancyGrid, x: float, y: float) -> np.ndarray:
    """Centre of the cell containing (x, y)."""
    return grid.to_world(grid.to_cells(np.array([x, y])))


def test_wall_gap_distance_matches_hand_path() -> None:
    """Around a wall the distance is the taut path over the wall's top corners (within 3%)."""
    g = wall_with_gap()
    start, goal = centre(g, 1.0, 1.0), centre(g, 5.0, 1.0)
    field = GeodesicField(g, goal)
    # Taut path: start -> (3.0, 3.0) -> (3.1, 3.0) -> goal.
    c1, c2 = np.array([3.0, 3.0]), np.array([3.1, 3.0])
    want = np.linalg.norm(c1 - start) + 0.1 + np.linalg.norm(goal - c2)
    got = float(field.distance(start))
    assert got == pytest.approx(want, rel=0.03)
    assert got > np.linalg.norm(goal - start) * 1.3  # far longer than straight through the wall


def test_l_corridor_distance_matches_hand_path() -> None:
    """Through an L corridor the distance is the path around the inner corner (1, 5) within 3%."""
    g = l_corridor()
    start, goal = centre(g, 0.5, 0.5), centre(g, 5.5, 5.5)
    field = GeodesicField(g, goal)
    corner = np.array([1.0, 5.0])
    want = np.linalg.norm(corner - start) + np.linalg.norm(goal - corner)
    assert float(field.distance(start)) == pytest.approx(want, rel=0.03)


@pytest.mark.parametrize("goal_xy", [(7.0, 1.0), (7.0, 2.5), (6.0, 4.0), (4.0, 7.0), (1.3, 7.0),
                                     (5.2, 6.1)])
def test_open_space_distance_near_euclidean(goal_xy) -> None:
    """In open space the geodesic distance is within 3% of the straight-line distance."""
    g = make_grid(np.ones((160, 160), dtype=bool))
    start, goal = centre(g, 1.0, 1.0), centre(g, *goal_xy)
    field = GeodesicField(g, goal)
    euclid = float(np.linalg.norm(goal - start))
    got = float(field.distance(start))
    assert euclid - 1e-9 <= got <= euclid * 1.03


def test_distance_at_goal_is_exact() -> None:
    """Next to the goal the distance is the exact straight-line distance (zero at the goal)."""
    g = make_grid(np.ones((40, 40), dtype=bool))
    goal = np.array([1.0, 1.0])
    field = GeodesicField(g, goal)
    assert float(field.distance(goal)) == pytest.approx(0.0)
    assert float(field.distance(goal + [0.03, 0.0])) == pytest.approx(0.03)


def test_distance_is_vectorised() -> None:
    """distance accepts a batch of points and returns one value each."""
    g = wall_with_gap()
    field = GeodesicField(g, centre(g, 5.0, 1.0))
    pts = np.array([[1.0, 1.0], [5.0, 2.0], [2.0, 3.5]])
    d = field.distance(pts)
    assert d.shape == (3,)
    assert (d > 0).all() and np.isfinite(d).all()
    assert d[0] > d[2] > d[1]


def test_unreachable_cells_are_inf() -> None:
    """Across a full-height wall cells are unreachable: inf distance, reachable() False."""
    free = np.ones((80, 120), dtype=bool)
    free[:, 60:62] = False
    g = make_grid(free)
    field = GeodesicField(g, np.array([5.0, 1.0]))
    assert np.isinf(field.distance(np.array([1.0, 1.0])))
    assert not field.reachable(np.array([1.0, 1.0]))
    assert field.reachable(np.array([4.0, 3.0]))
    assert np.isinf(field.field[~free]).all()
    with pytest.raises(ValueError, match="unreachable"):
        field.shortest_path(np.array([1.0, 1.0]))


def test_goal_in_obstacle_rejected() -> None:
    """A goal on an obstacle cell or off the grid raises ValueError."""
    g = wall_with_gap()
    with pytest.raises(ValueError, match="free space"):
        GeodesicField(g, np.array([3.05, 1.0]))
    with pytest.raises(ValueError, match="free space"):
        GeodesicField(g, np.array([-1.0, 1.0]))


CASES = {
    "wall_with_gap": (wall_with_gap, (1.0, 1.0), (5.0, 1.0),
                      np.hypot(2.0, 2.0) + 0.1 + np.hypot(1.9, 2.0)),
    "l_corridor": (l_corridor, (0.5, 0.5), (5.5, 5.5), 2 * np.hypot(0.5, 4.5)),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_shortest_path_ends_and_spacing(case: str) -> None:
    """The path starts at start, ends at goal and its points are at most 0.25 m apart."""
    make, start, goal, _ = CASES[case]
    start, goal = np.array(start), np.array(goal)
    path = GeodesicField(make(), goal).shortest_path(start)
    assert path[0] == pytest.approx(start)
    assert path[-1] == pytest.approx(goal)
    spacing = np.linalg.norm(np.diff(path, axis=0), axis=1)
    assert spacing.max() <= 0.25 + 1e-6
    assert path_length(path) >= np.linalg.norm(goal - start)


@pytest.mark.parametrize("case", sorted(CASES))
def test_shortest_path_length_near_taut(case: str) -> None:
    """The path is no shorter than the hand-computed taut one (no wall cutting), <= 3% longer."""
    make, start, goal, taut = CASES[case]
    path = GeodesicField(make(), np.array(goal)).shortest_path(np.array(start))
    assert taut - 1e-6 <= path_length(path) <= taut * 1.03


@pytest.mark.parametrize("case", sorted(CASES))
def test_shortest_path_segments_free(case: str) -> None:
    """Every point and every 0.25 m segment of the shortest path is free in the grid."""
    make, start, goal, _ = CASES[case]
    g = make()
    path = GeodesicField(g, np.array(goal)).shortest_path(np.array(start))
    assert g.is_free(path).all()
    blocked = [(a.round(4).tolist(), b.round(4).tolist())
               for a, b in zip(path[:-1], path[1:]) if not g.segment_free(a, b)]
    assert not blocked, f"segments through obstacle cells: {blocked}"


def test_shortest_path_spacing_parameter() -> None:
    """A custom spacing gives segments no longer than it, and more points."""
    g = wall_with_gap()
    field = GeodesicField(g, np.array([5.0, 1.0]))
    coarse = field.shortest_path(np.array([1.0, 1.0]), spacing=0.5)
    fine = field.shortest_path(np.array([1.0, 1.0]), spacing=0.1)
    assert np.linalg.norm(np.diff(coarse, axis=0), axis=1).max() <= 0.5 + 1e-6
    assert np.linalg.norm(np.diff(fine, axis=0), axis=1).max() <= 0.1 + 1e-6
    assert len(fine) > 2 * len(coarse)


def test_cell_path_is_connected_and_free() -> None:
    """The raw grid path joins cell centres by at most a knight step and every point is free."""
    g = l_corridor()
    start, goal = np.array([0.5, 0.5]), np.array([5.5, 5.5])
    pts = GeodesicField(g, goal).cell_path(start)
    assert pts[0].tolist() == start.tolist() and pts[-1].tolist() == goal.tolist()
    assert g.is_free(pts).all()
    steps = np.linalg.norm(np.diff(pts[1:-1], axis=0), axis=1)  # the ends are the exact points
    assert steps.max() <= np.sqrt(5) * RES + 1e-9


def test_string_pull_straight_line() -> None:
    """In open space string pulling keeps only the two ends."""
    g = make_grid(np.ones((40, 40), dtype=bool))
    pts = np.array([[0.5, 0.5], [0.6, 0.7], [1.0, 1.1], [1.5, 1.2], [1.8, 1.8]])
    assert string_pull(g, pts).tolist() == [[0.5, 0.5], [1.8, 1.8]]


def test_resample_hand_values() -> None:
    """resample cuts a 3-4 L polyline (length 7) into 28 steps of 0.25 m and keeps both ends."""
    pts = np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]])
    out = resample(pts, 0.25)
    assert len(out) == 29
    assert out[0].tolist() == [0.0, 0.0] and out[-1].tolist() == [3.0, 4.0]
    assert np.linalg.norm(np.diff(out, axis=0), axis=1) == pytest.approx(np.full(28, 0.25))
    assert out[12].tolist() == pytest.approx([3.0, 0.0])
    assert resample(np.array([[1.0, 2.0], [1.0, 2.0]]), 0.25).tolist() == [[1.0, 2.0]]


def test_path_length_hand_values() -> None:
    """path_length sums segment lengths: 3 + 4 = 7, one point is 0."""
    assert path_length(np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]])) == pytest.approx(7.0)
    assert path_length(np.array([[1.0, 1.0]])) == 0.0
