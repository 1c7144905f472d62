"""Tests of the waypoint actuator (vlnce_gym.navigation.actuator)."""

from __future__ import annotations

import numpy as np
import pytest

from vlnce_gym.navigation.actuator import move_to_waypoint, wrap_angle
from vlnce_gym.navigation.grid import OccupancyGrid
from vlnce_gym.scene.house import generate_house


def walled_grid() -> OccupancyGrid:
    """4 x 4 m open grid (0.1 m cells) with a full-height wall in cells x in [2.0, 2.1)."""
    free = np.ones((40, 40), dtype=bool)
    free[:, 20] = False
    return OccupancyGrid((0.0, 0.0), 0.1, ~free, free, np.zeros((40, 40), dtype=np.int16))


def test_walk_into_wall_stops_before_it() -> None:
    """Walking east from x = 0.5 toward the wall at x = 2.0 stops at x = 1.75, collided."""
    g = walled_grid()
    res = move_to_waypoint(g, np.array([0.5, 0.5, 0.0]), 0.0, 3.0)
    assert res.collided
    assert res.poses[:, 0] == pytest.approx([0.75, 1.0, 1.25, 1.5, 1.75])
    assert res.poses[:, 1] == pytest.approx(np.full(5, 0.5))
    assert g.is_free(res.poses[:, :2]).all()


def test_blocked_first_increment_keeps_turned_pose() -> None:
    """With the wall 0.1 m ahead the agent only turns: one pose at the start, collided."""
    g = walled_grid()
    res = move_to_waypoint(g, np.array([1.9, 1.0, np.pi / 2]), -np.pi / 2, 1.0)
    assert res.collided
    assert res.poses.shape == (1, 3)
    assert res.poses[0] == pytest.approx([1.9, 1.0, 0.0])


def test_open_move_reaches_exact_distance() -> None:
    """A free 1 m move north ends exactly 1 m away in four 0.25 m increments."""
    g = walled_grid()
    res = move_to_waypoint(g, np.array([0.5, 0.5, 0.0]), np.pi / 2, 1.0)
    assert not res.collided
    assert res.poses.shape == (4, 3)
    assert res.poses[-1] == pytest.approx([0.5, 1.5, np.pi / 2])
    steps = np.linalg.norm(np.diff(np.vstack([[0.5, 0.5], res.poses[:, :2]]), axis=0), axis=1)
    assert steps == pytest.approx(np.full(4, 0.25))


def test_last_increment_is_shorter() -> None:
    """A 0.6 m move takes increments of 0.25, 0.25 and 0.1 m."""
    g = walled_grid()
    res = move_to_waypoint(g, np.array([0.5, 0.5, 0.0]), np.pi / 4, 0.6)
    assert not res.collided
    steps = np.linalg.norm(np.diff(np.vstack([[0.5, 0.5], res.poses[:, :2]]), axis=0), axis=1)
    assert steps == pytest.approx([0.25, 0.25, 0.1])
    assert res.poses[-1, :2] == pytest.approx(0.5 + 0.6 / np.sqrt(2) * np.ones(2))


def test_custom_step() -> None:
    """step=0.5 walks a 1 m move in two 0.5 m increments."""
    res = move_to_waypoint(walled_grid(), np.array([0.5, 3.5, 0.0]), 0.0, 1.0, step=0.5)
    assert res.poses[:, 0] == pytest.approx([1.0, 1.5])


def test_zero_distance_only_turns() -> None:
    """A zero-distance move returns the turned pose at the start, no collision."""
    res = move_to_waypoint(walled_grid(), np.array([1.0, 1.0, 0.5]), 1.0, 0.0)
    assert not res.collided
    assert res.poses.tolist() == [[1.0, 1.0, 1.5]]


def test_turn_wraps_heading() -> None:
    """Turning 1 rad from yaw 3 rad gives yaw 4 - 2 pi, and the walk follows that heading."""
    res = move_to_waypoint(walled_grid(), np.array([1.0, 3.0, 3.0]), 1.0, 0.25)
    yaw = 4.0 - 2 * np.pi
    assert res.poses[-1, 2] == pytest.approx(yaw)
    assert res.poses[-1, :2] == pytest.approx([1.0 + 0.25 * np.cos(yaw), 3.0 + 0.25 * np.sin(yaw)])


def test_never_enters_obstacles_in_house() -> None:
    """From random free poses in a real house every reached pose and increment is free."""
    h = generate_house(10_000)
    g = h.grid()
    rng = np.random.default_rng(3)
    cells = np.argwhere(g.free)
    collisions = 0
    for c in cells[rng.choice(len(cells), 150, replace=False)]:
        xy = g.to_world(c)
        res = move_to_waypoint(g, np.array([xy[0], xy[1], 0.0]), rng.uniform(-np.pi, np.pi), 3.0)
        collisions += res.collided
        assert g.is_free(res.poses[:, :2]).all()
        pts = np.vstack([xy, res.poses[:, :2]])
        for a, b in zip(pts[:-1], pts[1:]):
            assert g.segment_free(a, b)
        walked = np.linalg.norm(np.diff(pts, axis=0), axis=1).sum()
        if not res.collided:
            assert walked == pytest.approx(3.0)
        else:
            assert walked < 3.0
    assert collisions > 10  # 3 m moves in a furnished house often hit something


def test_wrap_angle_hand_values() -> None:
    """wrap_angle maps to [-pi, pi): pi -> -pi, 3pi/2 -> -pi/2, -7pi/2 -> pi/2."""
    got = wrap_angle(np.array([0.0, np.pi, -np.pi, 1.5 * np.pi, -3.5 * np.pi, 2 * np.pi, 0.3]))
    assert got == pytest.approx([0.0, -np.pi, -np.pi, -0.5 * np.pi, 0.5 * np.pi, 0.0, 0.3])
    assert float(wrap_angle(7.0)) == pytest.approx(7.0 - 2 * np.pi)


def test_wrap_angle_range_and_equivalence() -> None:
    """Wrapped angles lie in [-pi, pi) and differ from the input by whole turns."""
    a = np.random.default_rng(0).uniform(-50, 50, 1000)
    w = wrap_angle(a)
    assert (w >= -np.pi).all() and (w < np.pi).all()
    turns = (a - w) / (2 * np.pi)
    assert turns == pytest.approx(np.round(turns), abs=1e-9)
