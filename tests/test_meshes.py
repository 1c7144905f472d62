"""Tests of primitive triangle meshes and per-colour batching (vlnce_gym.scene.meshes)."""

from __future__ import annotations

import numpy as np
import pytest

from vlnce_gym.scene.meshes import MeshBatch, box_mesh, cylinder_mesh, rotate_z

BOXES = [((0.5, 0.5, 0.5), (0.0, 0.0, 0.0)), ((1.0, 0.2, 0.35), (2.0, -1.0, 0.35)),
         ((0.05, 0.8, 1.2), (-3.0, 4.0, 1.2))]


def check_mesh(v: np.ndarray, t: np.ndarray, n: np.ndarray, centre: np.ndarray) -> None:
    """Assert unit outward normals and counter-clockwise (outward) winding on every triangle."""
    assert np.linalg.norm(n, axis=1) == pytest.approx(np.ones(len(n)))
    assert t.min() >= 0 and t.max() < len(v)
    for tri in t:
        a, b, c = v[tri]
        face_normal = np.cross(b - a, c - a)
        assert np.linalg.norm(face_normal) > 1e-12  # not degenerate
        centroid = (a + b + c) / 3
        for k in tri:
            assert np.dot(centroid - centre, n[k]) > 0, "normal points inward"
            assert np.dot(face_normal, n[k]) > 0, "winding disagrees with the normal"


@pytest.mark.parametrize("half,centre", BOXES)
def test_box_counts(half, centre) -> None:
    """A box has 24 vertices (4 per face), 12 triangles and 24 normals."""
    v, t, n = box_mesh(np.array(half), np.array(centre))
    assert v.shape == (24, 3) and t.shape == (12, 3) and n.shape == (24, 3)


@pytest.mark.parametrize("half,centre", BOXES)
def test_box_normals_and_winding(half, centre) -> None:
    """Box normals are unit and outward, and every triangle winds counter-clockwise outside."""
    v, t, n = box_mesh(np.array(half), np.array(centre))
    check_mesh(v, t, n, np.array(centre))


@pytest.mark.parametrize("half,centre", BOXES)
def test_box_vertices_on_corners(half, centre) -> None:
    """Every box vertex is a corner centre +- half, and all 8 corners are used."""
    v, _, n = box_mesh(np.array(half), np.array(centre))
    assert np.abs(v - centre) == pytest.approx(np.tile(half, (24, 1)))
    assert len({tuple(np.round(p, 9)) for p in v}) == 8
    # Each axis-aligned normal appears on exactly 4 vertices.
    for axis in range(3):
        for sign in (1.0, -1.0):
            e = np.zeros(3)
            e[axis] = sign
            assert (np.abs(n - e).sum(axis=1) < 1e-12).sum() == 4


def test_box_triangle_area() -> None:
    """The triangles of a 2 x 1 x 0.5 m box cover its surface area, 7 m^2."""
    v, t, _ = box_mesh(np.array([1.0, 0.5, 0.25]), np.zeros(3))
    area = 0.5 * np.linalg.norm(np.cross(v[t[:, 1]] - v[t[:, 0]], v[t[:, 2]] - v[t[:, 0]]), axis=1)
    assert area.sum() == pytest.approx(2 * (2 * 1 + 2 * 0.5 + 1 * 0.5))


@pytest.mark.parametrize("sides", [6, 14, 20])
def test_cylinder_counts(sides: int) -> None:
    """A cylinder has 4 vertices per side quad plus two fans of sides + 1 vertices."""
    v, t, n = cylinder_mesh(0.3, 0.5, np.zeros(3), sides=sides)
    assert v.shape == (4 * sides + 2 * (sides + 1), 3)
    assert t.shape == (2 * sides + 2 * sides, 3)
    assert n.shape == v.shape


@pytest.mark.parametrize("centre", [(0.0, 0.0, 0.0), (1.5, -2.0, 0.4)])
def test_cylinder_normals_and_winding(centre) -> None:
    """Cylinder normals are unit and outward and triangles wind consistently with them."""
    c = np.array(centre)
    v, t, n = cylinder_mesh(0.25, 0.4, c)
    check_mesh(v, t, n, c)


def test_cylinder_geometry() -> None:
    """Side vertices lie on the radius; cap vertices lie at +- half height."""
    c = np.array([1.0, 2.0, 0.5])
    v, _, n = cylinder_mesh(0.3, 0.5, c, sides=14)
    side = v[: 4 * 14] - c
    assert np.hypot(side[:, 0], side[:, 1]) == pytest.approx(np.full(56, 0.3))
    assert set(np.round(np.abs(v[:, 2] - c[2]), 9)) == {0.5}
    assert n[: 4 * 14, 2] == pytest.approx(np.zeros(56))


def test_rotate_z_hand_values() -> None:
    """A quarter turn maps +x to +y and +y to -x, leaving z."""
    p = np.array([[1.0, 0.0, 0.3], [0.0, 2.0, -1.0]])
    assert rotate_z(p, np.pi / 2) == pytest.approx(np.array([[0.0, 1.0, 0.3], [-2.0, 0.0, -1.0]]))


def test_batch_groups_by_colour() -> None:
    """Boxes of one colour merge into one mesh with re-based indices; other colours stay apart."""
    batch = MeshBatch()
    red, blue = (0.8, 0.1, 0.1), (0.1, 0.2, 0.9)
    batch.add_box((0.5, 0.5, 0.5), (0.0, 0.0, 0.5), red)
    batch.add_box((0.2, 0.2, 0.2), (2.0, 0.0, 0.2), blue)
    batch.add_box((0.1, 0.1, 0.1), (0.0, 3.0, 0.1), (0.8001, 0.1, 0.1))  # rounds to red
    meshes = {color: (v, t, n) for color, v, t, n in batch.meshes()}
    assert set(meshes) == {red, blue}
    v, t, n = meshes[red]
    assert v.shape == (48, 3) and t.shape == (24, 3) and n.shape == (48, 3)
    assert v.dtype == np.float32 and t.dtype == np.uint32 and n.dtype == np.float32
    assert t[:12].max() < 24 and t[12:].min() >= 24 and t.max() == 47
    assert v[24:].mean(axis=0) == pytest.approx([0.0, 3.0, 0.1], abs=1e-6)
    assert meshes[blue][0].shape == (24, 3)


def test_batch_yaw_and_offset() -> None:
    """add applies yaw then offset, rotates normals, and keeps outward winding."""
    batch = MeshBatch()
    batch.add_box((1.0, 0.2, 0.3), (1.0, 0.0, 0.3), (0.5, 0.5, 0.5),
                  yaw=np.pi / 2, offset=(5, 5, 0))
    (_, v, t, n), = list(batch.meshes())
    centre = np.array([5.0, 6.0, 0.3])  # (1, 0) turned a quarter is (0, 1)
    assert v.mean(axis=0) == pytest.approx(centre, abs=1e-5)
    assert v[:, 0].max() - v[:, 0].min() == pytest.approx(0.4, abs=1e-5)  # the thin side is now x
    check_mesh(v.astype(np.float64), t.astype(np.int64), n.astype(np.float64), centre)


def test_empty_batch_yields_nothing() -> None:
    """An empty batch yields no meshes."""
    assert list(MeshBatch().meshes()) == []
