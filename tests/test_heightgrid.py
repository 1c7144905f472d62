"""Walkable height grids from triangle meshes (vlnce_gym.navigation.heightgrid)."""

from __future__ import annotations

import numpy as np
import pytest

from vlnce_gym.navigation.heightgrid import (
    LevelGraph,
    build_height_field,
    cached_height_field,
    project,
    select_components,
)


def box(x0, y0, z0, x1, y1, z1):
    """(vertices, faces) of an axis-aligned box with outward normals."""
    v = np.array([[x, y, z] for x in (x0, x1) for y in (y0, y1) for z in (z0, z1)], float)
    q = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    f = [t for a, b, c, d in q for t in ((a, b, c), (a, c, d))]
    return v, np.array(f)


def merge(*meshes):
    """One mesh of several."""
    vs, fs, n = [], [], 0
    for v, f in meshes:
        vs.append(v)
        fs.append(f + n)
        n += len(v)
    return np.concatenate(vs), np.concatenate(fs)


def stairs(x0, x1, y0, y1, z0, rise, steps):
    """Solid steps climbing along +x from height z0."""
    run = (x1 - x0) / steps
    return merge(
        *[box(x0 + k * run, y0, z0 - 0.05, x1, y1, z0 + (k + 1) * rise) for k in range(steps)]
    )


def height_at(hf, mask, x, y):
    """(walkable, floor height) of the cell under (x, y) in the projection of ``mask``."""
    walk, h, _ = project(hf, mask)
    r, c = int((y - hf.origin[1]) / hf.resolution), int((x - hf.origin[0]) / hf.resolution)
    return walk[r, c], h[r, c]


def test_floor_box_and_table_top() -> None:
    """A box blocks the floor; a bare table top leaves no headroom and is an island.

    The box is 0.5 m tall; the table top, 0.75 m up, is too high to climb onto.
    """
    floor = box(0, 0, -0.05, 4, 4, 0)
    hf = build_height_field(
        *merge(floor, box(1, 1, 0, 1.5, 1.5, 0.5), box(2.5, 2.5, 0.7, 3.5, 3.5, 0.75))
    )
    mask = select_components(hf)
    assert height_at(hf, mask, 0.5, 0.5) == (True, pytest.approx(0.0, abs=1e-3))
    assert not height_at(hf, mask, 1.25, 1.25)[0]
    assert not height_at(hf, mask, 3.0, 3.0)[0]
    labels = hf.components()
    assert labels[hf.node_at((3.0, 3.0, 0.75))] != labels[hf.node_at((0.5, 0.5, 0.0))]


def test_tall_box_blocks_the_cells_whose_centres_it_covers() -> None:
    """A box taller than the headroom band, its sides 1.1 cm past rows of cell centres.

    Only its side faces lie in the band (0.2, 1.5) m, so they alone block: the blocked cells are
    those whose centres lie inside the box, as the procedural grid rasterises a footprint (the
    samples at the ends of the front and back faces used to block a column beside the box).
    """
    x0, y0, x1, y1 = 1.136, 1.07, 2.114, 1.427
    hf = build_height_field(*merge(box(0, 0, -0.05, 4, 4, 0), box(x0, y0, 0, x1, y1, 1.9)))
    walk, _, _ = project(hf, select_components(hf, [(0.5, 0.5, 0.0)]))  # not the box's inside
    rows, cols = np.indices(walk.shape)
    cx = hf.origin[0] + (cols + 0.5) * hf.resolution
    cy = hf.origin[1] + (rows + 0.5) * hf.resolution
    near = (cx > 0.5) & (cx < 3.5) & (cy > 0.5) & (cy < 3.5)
    inside = (cx >= x0) & (cx <= x1) & (cy >= y0) & (cy <= y1)
    assert inside.sum() == 19 * 8
    assert np.array_equal(~walk[near], inside[near])


def test_stairs_join_floors_only_under_max_climb() -> None:
    """0.15 m steps join the floor to a 1.2 m landing; 0.3 m steps do not."""
    floor = box(0, 0, -0.05, 3, 2, 0)
    for rise, joined in ((0.15, True), (0.3, False)):
        n = int(round(1.2 / rise))
        landing = box(6, 0, 1.2 - 0.05, 8, 2, 1.2)
        hf = build_height_field(*merge(floor, stairs(3, 6, 0, 2, 0.0, rise, n), landing))
        labels = hf.components()
        a, b = hf.node_at((1.0, 1.0, 0.0)), hf.node_at((7.0, 1.0, 1.2))
        assert a >= 0 and b >= 0
        assert bool(labels[a] == labels[b]) is joined, rise


def test_ceiling_rule_picks_the_floor_not_the_roof() -> None:
    """Without anchors the chosen component is the one under a ceiling, not the larger roof."""
    mesh = merge(box(0, 0, -0.05, 4, 4, 0), box(-1, -1, 2.5, 5, 5, 2.6))
    hf = build_height_field(*mesh)
    walk, h, _ = project(hf, select_components(hf))
    assert np.nanmax(h[walk]) < 0.01
    walk, h, _ = project(hf, select_components(hf, anchors=[(0.0, 0.0, 2.6)]))
    assert np.nanmin(h[walk]) > 2.5


def test_two_storey_geodesic_crosses_floors() -> None:
    """A geodesic to the point 2.7 m above climbs the stairs; without stairs it is infinite.

    The second storey lies over part of the ground floor and is reached by 18 steps of 0.15 m.
    """
    ground = box(0, 0, -0.05, 8, 3, 0)
    upper = box(0, 3, 2.65, 8, 6, 2.7)  # upper hallway beside the stairs
    over = box(0, 0, 2.65, 3, 3, 2.7)  # upper room right over the ground floor's west end
    flight = stairs(3, 8, 0, 3, 0.0, 0.15, 18)
    hf = build_height_field(*merge(ground, over, upper, flight))
    g = LevelGraph(hf, agent_radius=0.1)
    d = g.distance((1.5, 1.5, 0.0), (1.5, 1.5, 2.7))
    assert 5.0 + 2.7 < d < 25.0
    _, _, overlap = project(hf, select_components(hf, anchors=[(1.5, 1.5, 0.0)]))
    assert overlap > 100  # two levels over the same cells, joined into one component
    hf2 = build_height_field(*merge(ground, over))
    assert np.isinf(LevelGraph(hf2, 0.1).distance((1.5, 1.5, 0.0), (1.5, 1.5, 2.7)))
    with pytest.raises(ValueError, match="not on the walkable surface"):
        g.distance((1.5, 1.5, 1.2), (1.5, 1.5, 2.7))


def test_cache_builds_once_and_follows_the_file(tmp_path) -> None:
    """A second call reads the cache without loading the mesh; touching the file rebuilds."""
    scene = tmp_path / "s.obj"
    scene.write_text("x")
    calls = []

    def load():
        calls.append(1)
        return box(0, 0, -0.05, 2, 2, 0)

    a = cached_height_field(scene, tmp_path / "cache", load)
    b = cached_height_field(scene, tmp_path / "cache", load)
    assert len(calls) == 1 and np.array_equal(a.node_height, b.node_height)
    scene.write_text("xy")
    cached_height_field(scene, tmp_path / "cache", load)
    assert len(calls) == 2
