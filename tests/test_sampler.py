"""Tests of episode sampling (vlnce_gym.episodes.sampler) on the val_unseen split."""

from __future__ import annotations

import numpy as np
import pytest

from vlnce_gym.episodes.sampler import main_free_space, sample_episode
from vlnce_gym.episodes.splits import EpisodeSource, HouseCache
from vlnce_gym.navigation.geodesic import GeodesicField, path_length
from vlnce_gym.scene.house import generate_house

N_EPISODES = 30


@pytest.fixture(scope="module")
def source() -> EpisodeSource:
    """The val_unseen split with a cache large enough for all its houses."""
    return EpisodeSource("val_unseen", houses=HouseCache(size=12))


@pytest.fixture(scope="module")
def episodes(source) -> list:
    """The first 30 val_unseen episodes."""
    return [source[i] for i in range(N_EPISODES)]


def test_deterministic_across_sources(episodes) -> None:
    """Episodes 0, 7 and 29 are identical when drawn from a second, fresh source."""
    fresh = EpisodeSource("val_unseen")
    for i in (29, 0, 7):  # out of order on purpose
        assert fresh[i].to_dict() == episodes[i].to_dict()


def test_geodesic_in_range(episodes) -> None:
    """Every geodesic distance lies in [5, 20] m and the mean is R2R-like (7-13 m)."""
    g = np.array([e.geodesic_distance for e in episodes])
    assert ((g >= 5.0) & (g <= 20.0)).all(), g
    assert 7.0 <= g.mean() <= 13.0


def test_room_changes(episodes) -> None:
    """Every episode crosses 1-4 room changes (len(rooms) - 1)."""
    for e in episodes:
        rooms = e.info["rooms"]
        assert 1 <= len(rooms) - 1 <= 4, rooms


def test_reference_path_ends(episodes) -> None:
    """The reference path starts at the start position and ends at the goal."""
    for e in episodes:
        path = np.asarray(e.reference_path)
        assert path[0] == pytest.approx(np.asarray(e.start_position))
        assert path[-1] == pytest.approx(e.goal_position)
        steps = np.linalg.norm(np.diff(path[:, :2], axis=0), axis=1)
        assert steps.max() <= 0.25 + 1e-6


def test_reference_path_segments_free(source, episodes) -> None:
    """Every reference point is free and every consecutive segment is free (no wall crossing)."""
    bad = []
    for e in episodes:
        grid = source.house_of(e).grid()
        path = np.asarray(e.reference_path)[:, :2]
        assert grid.is_free(path).all(), e.episode_id
        bad += [(e.episode_id, k) for k in range(len(path) - 1)
                if not grid.segment_free(path[k], path[k + 1])]
    assert not bad, f"(episode, segment) through obstacles: {bad[:10]} ({len(bad)} in all)"


def test_reference_length_not_below_geodesic(episodes) -> None:
    """The reference path is at least the straight-line distance and near the geodesic."""
    for e in episodes:
        path = np.asarray(e.reference_path)
        euclid = float(np.linalg.norm(path[-1] - path[0]))
        length = path_length(path)
        assert length >= euclid - 1e-9
        assert length == pytest.approx(e.info["reference_length"])
        assert 0.9 * e.geodesic_distance <= length <= 1.05 * e.geodesic_distance


def test_goal_reachable_and_geodesic_consistent(source, episodes) -> None:
    """A fresh GeodesicField from the goal reaches the start at the recorded distance."""
    for e in episodes:
        grid = source.house_of(e).grid()
        field = GeodesicField(grid, e.goal_position[:2])
        start = np.asarray(e.start_position)[:2]
        assert field.reachable(start)
        assert float(field.distance(start)) == pytest.approx(e.geodesic_distance, rel=1e-6)
        assert e.geodesic_distance >= np.linalg.norm(start - e.goal_position[:2]) * 0.97


def test_start_and_goal_rooms(source, episodes) -> None:
    """Start and goal are in different rooms; the goal is in its landmark's room near it."""
    for e in episodes:
        house = source.house_of(e)
        grid = house.grid()
        start, goal = np.asarray(e.start_position)[:2], e.goal_position[:2]
        obj = house.objects[e.info["goal_object"]["object_id"]]
        assert obj.category == e.info["goal_object"]["category"] != "rug"
        assert int(grid.room_of(goal)) == obj.room_id
        assert int(grid.room_of(start)) != obj.room_id
        assert e.info["rooms"][-1] == house.rooms[obj.room_id].room_type
        assert e.info["rooms"][0] == house.rooms[int(grid.room_of(start))].room_type
        x0, y0, x1, y1 = obj.footprint
        gap = np.hypot(max(x0 - goal[0], goal[0] - x1, 0.0), max(y0 - goal[1], goal[1] - y1, 0.0))
        assert 0.2 - 0.04 <= gap <= 1.0 + 0.04  # 0.2-1.0 m from the footprint (cell centres)


def test_start_rotation_and_goal_radius(episodes) -> None:
    """Start rotations are unit yaw quaternions; goals have a 3 m success radius on the floor."""
    for e in episodes:
        q = np.asarray(e.start_rotation)
        assert np.linalg.norm(q) == pytest.approx(1.0)
        assert q[0] == 0.0 and q[1] == 0.0
        assert e.goals[0]["radius"] == 3.0
        assert e.start_position[2] == 0.0 and e.goals[0]["position"][2] == 0.0


def test_episodes_in_main_free_space(source, episodes) -> None:
    """Starts and goals lie in the largest connected free region of their house."""
    for e in episodes:
        house = source.house_of(e)
        main = main_free_space(house, 0.18)
        grid = house.grid()
        for p in (np.asarray(e.start_position)[:2], e.goal_position[:2]):
            r, c = grid.to_cells(p)
            assert main[r, c]


def test_sample_episode_direct_and_seeded() -> None:
    """sample_episode with equal generators gives equal episodes, with the id and scene given."""
    house = generate_house(10_005)
    a = sample_episode(house, np.random.default_rng(5), 77)
    b = sample_episode(house, np.random.default_rng(5), 77)
    c = sample_episode(house, np.random.default_rng(6), 77)
    assert a.to_dict() == b.to_dict()
    assert a.to_dict() != c.to_dict()
    assert a.episode_id == 77 and a.trajectory_id == 77 and a.scene_id == "procedural-v3/house_10005"
    v1 = sample_episode(house, np.random.default_rng(5), 77, version=1)
    assert v1.scene_id == "procedural/house_10005"
    assert v1.reference_path == a.reference_path and v1.instruction_text != a.instruction_text


def test_sample_episode_no_tries_raises() -> None:
    """With zero tries no episode can be found and RuntimeError names the house."""
    with pytest.raises(RuntimeError, match="house_10005"):
        sample_episode(generate_house(10_005), np.random.default_rng(0), 0, tries=0)
