"""Tests of the occupancy grid (vlnce_gym.navigation.grid) on hand-made and generated houses."""

from __future__ import annotations

import numpy as np
import pytest

from vlnce_gym.navigation.grid import OccupancyGrid, build_grid
from vlnce_gym.scene.house import generate_house
from vlnce_gym.scene.layout import Door, HouseLayout, Room, Wall

RES = 0.05


def two_room_layout() -> HouseLayout:
    """A 7 x 3 m house: room 0 is x in [0, 4], room 1 x in [4, 7], a door at (4, 1.5)."""
    rooms = (Room(0, "kitchen", 0.0, 0.0, 4.0, 3.0, "grey"),
             Room(1, "bedroom", 4.0, 0.0, 7.0, 3.0, "blue"))
    doors = (Door(0, (0, 1), (4.0, 1.5), "y"),)
    walls = (Wall(0.0, 0.0, 7.0, 0.0), Wall(0.0, 3.0, 7.0, 3.0), Wall(0.0, 0.0, 0.0, 3.0),
             Wall(7.0, 0.0, 7.0, 3.0), Wall(4.0, 0.0, 4.0, 1.0), Wall(4.0, 2.0, 4.0, 3.0))
    return HouseLayout(0, rooms, doors, walls, (0.0, 0.0, 7.0, 3.0))


@pytest.fixture(scope="module")
def grid() -> OccupancyGrid:
    """Grid of the two-room house for the default 0.18 m agent."""
    return build_grid(two_room_layout(), [], 0.18)


def open_grid(h: int = 40, w: int = 40, res: float = 0.1) -> OccupancyGrid:
    """An all-free grid with origin (0, 0) built directly from arrays."""
    free = np.ones((h, w), dtype=bool)
    return OccupancyGrid((0.0, 0.0), res, ~free, free, np.zeros((h, w), dtype=np.int16))


def test_grid_shape_and_origin(grid) -> None:
    """The grid pads the 7 x 3 m house by 0.5 m: 160 x 80 cells from (-0.5, -0.5)."""
    assert grid.origin == (-0.5, -0.5)
    assert grid.shape == (80, 160)
    assert grid.resolution == RES


def test_to_cells_hand_values(grid) -> None:
    """World points map to (row, col) = (floor((y + 0.5) / 0.05), floor((x + 0.5) / 0.05))."""
    pts = np.array([[0.0, 0.0], [1.01, 2.26], [-0.5, -0.5], [6.99, 2.99]])
    assert grid.to_cells(pts).tolist() == [[10, 10], [55, 30], [0, 0], [69, 149]]


def test_to_cells_clips_off_grid(grid) -> None:
    """Points off the grid clip to the border cells."""
    assert grid.to_cells(np.array([-5.0, 100.0])).tolist() == [79, 0]


def test_cell_world_round_trip(grid) -> None:
    """to_cells(to_world(c)) == c, and a point is within half a cell of its cell's centre."""
    rng = np.random.default_rng(0)
    cells = np.stack([rng.integers(0, 80, 500), rng.integers(0, 160, 500)], axis=1)
    assert (grid.to_cells(grid.to_world(cells)) == cells).all()
    pts = rng.uniform([-0.5, -0.5], [7.49, 3.49], size=(500, 2))
    back = grid.to_world(grid.to_cells(pts))
    assert np.abs(back - pts).max() <= RES / 2 + 1e-9


def test_to_world_hand_values(grid) -> None:
    """Cell (0, 0) is centred at (-0.475, -0.475); cell (10, 30) at (1.025, 0.025)."""
    assert grid.to_world(np.array([[0, 0], [10, 30]])) == pytest.approx(
        np.array([[-0.475, -0.475], [1.025, 0.025]]))


def test_walls_are_obstacles(grid) -> None:
    """Points along every wall centreline are obstacles and not free."""
    for w in two_room_layout().walls:
        t = np.linspace(0.0, 1.0, 30)[:, None]
        pts = np.array([w.x0, w.y0]) + t * np.array([w.x1 - w.x0, w.y1 - w.y0])
        c = grid.to_cells(pts)
        assert grid.obstacles[c[:, 0], c[:, 1]].all()
        assert not grid.is_free(pts).any()


def test_outside_house_not_free(grid) -> None:
    """Cells in the padding outside the walls and points off the grid are not free."""
    outside = np.array([[-0.3, 1.5], [7.3, 1.0], [3.0, -0.3], [3.0, 3.4],
                        [20.0, 1.0], [-3.0, -3.0]])
    assert not grid.is_free(outside).any()
    c = grid.to_cells(outside[:4])
    assert grid.obstacles[c[:, 0], c[:, 1]].all()


def test_room_interiors_free(grid) -> None:
    """Points well inside both rooms and the doorway are free."""
    pts = np.array([[2.0, 1.5], [1.0, 0.6], [5.5, 1.5], [6.3, 2.4], [4.0, 1.5]])
    assert grid.is_free(pts).all()


@pytest.mark.parametrize("radius", [0.1, 0.18, 0.3])
def test_inflation_by_agent_radius(radius: float) -> None:
    """A point nearer than the agent radius to a wall face is not free; one beyond it is."""
    g = build_grid(two_room_layout(), [], radius)
    face = 0.05  # the west wall (x = 0) is 0.1 m thick
    near = np.array([[face + radius - 2 * RES, 1.5], [face + 0.02, 1.5]])
    far = np.array([[face + radius + 2 * RES, 1.5], [face + radius + 0.5, 1.5]])
    assert not g.is_free(near).any()
    assert g.is_free(far).all()
    # The same holds against the south wall (y = 0).
    assert not g.is_free(np.array([2.0, face + radius - 2 * RES]))
    assert g.is_free(np.array([2.0, face + radius + 2 * RES]))


def test_door_width_limits_agent_radius() -> None:
    """The 0.9 m clear opening (1 m door minus half wall ends) passes r = 0.4 but not r = 0.5."""
    door = np.array([4.0, 1.5])
    assert build_grid(two_room_layout(), [], 0.4).is_free(door)
    assert not build_grid(two_room_layout(), [], 0.5).is_free(door)


def test_footprints_are_inflated_obstacles() -> None:
    """A blocking footprint is an obstacle, inflated by the agent radius."""
    g = build_grid(two_room_layout(), [(1.0, 1.0, 2.0, 2.0)], 0.18)
    c = g.to_cells(np.array([1.5, 1.5]))
    assert g.obstacles[c[0], c[1]]
    assert not g.is_free(np.array([1.5, 0.9]))  # 0.1 m from the footprint
    assert g.is_free(np.array([1.5, 0.7]))  # 0.3 m from it


def test_bad_parameters_rejected() -> None:
    """A negative radius or a non-positive resolution raises ValueError."""
    with pytest.raises(ValueError):
        build_grid(two_room_layout(), [], -0.1)
    with pytest.raises(ValueError):
        build_grid(two_room_layout(), [], 0.18, resolution=0.0)


def test_room_of_hand_layout(grid) -> None:
    """room_of gives 0 in the west room, 1 in the east room and -1 outside."""
    pts = np.array([[2.0, 1.5], [0.3, 2.7], [5.5, 1.5], [6.8, 0.2], [-0.3, 1.5], [7.4, 3.4]])
    assert grid.room_of(pts).tolist() == [0, 0, 1, 1, -1, -1]


def test_room_of_generated_house() -> None:
    """In generated houses room_of names the right room at each (free) room centre."""
    checked = 0
    for seed in (10_000, 10_003, 20_001):
        h = generate_house(seed)
        g = h.grid()
        for r in h.rooms:
            c = np.array(r.center)
            assert int(g.room_of(c)) == r.room_id
            if g.is_free(c):
                checked += 1
    assert checked >= 6


def test_free_run_hand_grid() -> None:
    """free_run stops at a wall at x = 2.0 m, at the grid edge, and at max_dist."""
    g = open_grid()
    g.free[:, 20] = False  # cells x in [2.0, 2.1)
    g.obstacles[:, 20] = True
    start = np.array([0.55, 0.55])
    runs = g.free_run(start, np.array([0.0, np.pi / 2, np.pi, np.pi / 4]), 3.0)
    step = g.resolution / 2
    expected = [1.45, 3.0, 0.55, 1.45 * np.sqrt(2)]  # to the wall, max_dist, west edge, diagonal
    for got, want in zip(runs, expected):
        assert want - step - 1e-9 <= got <= want + 1e-9


def test_free_run_obstacle_next_to_start() -> None:
    """An obstacle cell right beside the start gives a zero run toward it only."""
    g = open_grid()
    g.free[5, 6] = False  # the cell east of (0.55, 0.55)
    runs = g.free_run(np.array([0.55, 0.55]), np.array([0.0, np.pi / 2, np.pi]), 2.0)
    assert runs[0] == 0.0
    assert runs[1] == pytest.approx(2.0) and runs[2] == pytest.approx(0.5, abs=0.05 + 1e-9)


def test_segment_free_hand_layout(grid) -> None:
    """A segment through the middle wall is blocked; one through the doorway is free."""
    assert not grid.segment_free(np.array([2.0, 0.5]), np.array([6.0, 0.5]))
    assert not grid.segment_free(np.array([2.0, 2.5]), np.array([6.0, 2.5]))
    assert grid.segment_free(np.array([2.0, 1.5]), np.array([6.0, 1.5]))
    assert grid.segment_free(np.array([1.0, 1.0]), np.array([3.0, 2.5]))
    assert not grid.segment_free(np.array([1.0, 1.0]), np.array([1.0, 3.5]))  # leaves the house


def test_segment_free_thin_obstacle() -> None:
    """A one-cell-wide obstacle line is never skipped by segment_free."""
    g = open_grid()
    g.free[:, 20] = False
    rng = np.random.default_rng(1)
    for _ in range(50):
        a = np.array([rng.uniform(0.2, 1.9), rng.uniform(0.2, 3.8)])
        b = np.array([rng.uniform(2.2, 3.8), rng.uniform(0.2, 3.8)])
        assert not g.segment_free(a, b)
        assert g.segment_free(a, np.array([1.95, a[1]]))


def test_segment_free_catches_clipped_corner() -> None:
    """A segment crossing the corner of an obstacle cell is not free (no sampling gaps)."""
    free = np.zeros((120, 120), dtype=bool)
    free[:, :20] = True  # corridor x < 1.0 ...
    free[100:, :] = True  # ... turning east at y >= 5.0
    # so the corner cell x in [1.0, 1.05), y in [4.95, 5.0) is blocked
    g = OccupancyGrid((0.0, 0.0), RES, ~free, free, np.zeros(free.shape, dtype=np.int16))
    a, b = np.array([0.975, 4.975]), np.array([1.125, 5.075])
    crossing = a + (b - a) * (1.0 - a[0]) / (b[0] - a[0])  # where it meets x = 1.0: y = 4.9917
    assert 4.95 < crossing[1] < 5.0 and not g.is_free(crossing + [0.001, 0.0])
    assert g.segment_free(a, crossing - [0.001, 0.0])
    assert not g.segment_free(a, b)
