"""Procedural houses written as Matterport3D-style scene folders (GLB + semantic PLY + .house).

``export_house(house, scan_dir)`` writes, for scan name ``<scan>``:

- ``<scan>.glb``: one mesh node per (part, colour) with a PBR base colour, z-up like
  Matterport3D's own meshes (habitat's mp3d dataset config turns them y-up);
- ``<scan>_semantic.ply``: the same triangles with per-face ``object_id`` and ``category_id``;
- ``<scan>.house``: the object list (``C`` category and ``O`` object lines of Matterport3D's
  format, with mpcat40 indices) that :mod:`vlnce_gym.scene.semantics` reads back;
- ``<scan>_objects.json``: our own list (category, position, doors with their wall axis);
- ``<scan>.navmesh.glb``: the navigation mesh, the house as its occupancy grid sees it (the
  ``"plan"`` geometry below, one mesh node, no materials). Like habitat's ``.navmesh`` beside a
  scene's ``.glb``, it is what the walkable grid is built from
  (:class:`~vlnce_gym.scene.mesh_scene.MeshScene` reads it when it is there); the ``.glb`` is
  what is rendered and the semantic files are what is labelled. ``navmesh=False`` leaves it out
  (the grid is then built from the ``.glb``).

``subdivide`` splits every triangle of the ``.glb`` and the semantic mesh into 4**subdivide
(mesh-size benchmarks); the navigation mesh is never subdivided.

``geometry="plan"`` writes the house as its occupancy grid sees it instead of as it is drawn:
each blocking piece is one box over its footprint (as tall as the piece), wall hangings and door
jambs are left out. The mesh path must then reproduce the procedural path exactly, which checks
the mesh path itself; the drawn geometry (``"visual"``, the default) differs from the plan's
rectangles where pieces are round, hung on walls or not box-shaped (which is why the
navigation mesh is drawn from the plan).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from vlnce_gym.scene.builder import CEILING_COLOR, _door_batch, _furniture_batch, _walls_batch
from vlnce_gym.scene.house import House
from vlnce_gym.scene.layout import FLOOR_COLORS, WALL_HEIGHT
from vlnce_gym.scene.mesh_scene import NAVMESH_TAG
from vlnce_gym.scene.meshes import MeshBatch
from vlnce_gym.scene.semantics import MPCAT40, OURS_TO_MPCAT40, write_house_file, write_semantic_ply


GEOMETRIES = ("visual", "plan")
PLAN_COLOR = (0.6, 0.6, 0.6)
NAVMESH_SUFFIX = NAVMESH_TAG + ".glb"  # <scan>.navmesh.glb beside <scan>.glb


def _plan_batch(obj) -> MeshBatch:
    """One box over a piece's footprint, as tall as the piece."""
    x0, y0, x1, y1 = obj.footprint
    h = obj.furniture.height
    b = MeshBatch()
    b.add_box(
        [(x1 - x0) / 2, (y1 - y0) / 2, h / 2], [(x0 + x1) / 2, (y0 + y1) / 2, h / 2], PLAN_COLOR
    )
    return b


def house_parts(house: House, geometry: str = "visual"):
    """(name, category, object_id, MeshBatch) of every piece of a house, object ids from 1.

    ``geometry="plan"``: blocking pieces as footprint boxes, no wall hangings or door jambs.
    """
    if geometry not in GEOMETRIES:
        raise ValueError(f"geometry must be one of {', '.join(GEOMETRIES)}, got {geometry!r}.")
    plan = geometry == "plan"
    parts = [("walls", "wall", _walls_batch(house))]
    if not plan:
        parts.append(("doors", "door", _door_batch(house)))
    for room in house.rooms:
        b = MeshBatch()
        b.add_box(
            [(room.x1 - room.x0) / 2, (room.y1 - room.y0) / 2, 0.02],
            [*room.center, -0.02],
            FLOOR_COLORS[room.floor_color],
        )
        parts.append((f"floor_{room.room_id}", "floor", b))
    x0, y0, x1, y1 = house.layout.bounds
    ceiling = MeshBatch()
    ceiling.add_box(
        [(x1 - x0) / 2 + 0.2, (y1 - y0) / 2 + 0.2, 0.03],
        [(x0 + x1) / 2, (y0 + y1) / 2, WALL_HEIGHT + 0.03],
        CEILING_COLOR,
    )
    parts.append(("ceiling", "ceiling", ceiling))
    for obj in house.objects:
        if plan and obj.furniture.mount == "wall_hung":
            continue
        batch = _plan_batch(obj) if plan and obj.blocks else _furniture_batch(obj)
        parts.append((f"{obj.category}_{obj.object_id}", obj.category, batch))
    return [(name, cat, i + 1, batch) for i, (name, cat, batch) in enumerate(parts)]


def _subdivide(v: np.ndarray, t: np.ndarray, times: int):
    for _ in range(times):
        a, b, c = t[:, 0], t[:, 1], t[:, 2]
        mids = [(v[a] + v[b]) / 2, (v[b] + v[c]) / 2, (v[c] + v[a]) / 2]
        n, m = len(v), len(t)
        v = np.concatenate([v, *mids])
        ab, bc, ca = n + np.arange(m), n + m + np.arange(m), n + 2 * m + np.arange(m)
        t = np.concatenate(
            [np.stack(x, 1) for x in ((a, ab, ca), (ab, b, bc), (ca, bc, c), (ab, bc, ca))]
        )
    return v, t


def write_navmesh(house: House, path: str | Path) -> Path:
    """Write a house's navigation mesh (its ``"plan"`` geometry as one z-up mesh) to a GLB."""
    import trimesh

    verts, tris, base = [], [], 0
    for _name, _cat, _oid, batch in house_parts(house, "plan"):
        for _color, v, t, _n in batch.meshes():
            verts.append(np.asarray(v, np.float64))
            tris.append(np.asarray(t, np.int64) + base)
            base += len(v)
    mesh = trimesh.Trimesh(np.concatenate(verts), np.concatenate(tris), process=False)
    scene = trimesh.Scene()
    scene.add_geometry(mesh, geom_name="navmesh", node_name="navmesh")
    path = Path(path)
    path.write_bytes(scene.export(file_type="glb"))
    return path


def export_house(
    house: House,
    scan_dir: str | Path,
    scan: str | None = None,
    subdivide: int = 0,
    geometry: str = "visual",
    navmesh: bool = True,
) -> Path:
    """Write a house's scene folder (see the module docstring); returns the GLB path."""
    import trimesh
    from trimesh.visual import TextureVisuals
    from trimesh.visual.material import PBRMaterial

    scan = scan or Path(scan_dir).name
    scan_dir = Path(scan_dir)
    scan_dir.mkdir(parents=True, exist_ok=True)
    scene = trimesh.Scene()
    sem_v, sem_t, sem_obj, sem_col = [], [], [], []
    base = 0
    objects = []
    for name, category, oid, batch in house_parts(house, geometry):
        for k, (color, v, t, _n) in enumerate(batch.meshes()):
            v, t = _subdivide(v.astype(np.float64), t.astype(np.int64), subdivide)
            mesh = trimesh.Trimesh(v, t, process=False)
            rgba = [int(round(255 * c)) for c in color] + [255]
            mesh.visual = TextureVisuals(
                material=PBRMaterial(baseColorFactor=rgba, roughnessFactor=0.8, metallicFactor=0.0)
            )
            scene.add_geometry(mesh, geom_name=f"{name}_{k}", node_name=f"{name}_{k}")
            sem_v.append(v)
            sem_t.append(t + base)
            base += len(v)
            sem_obj.append(np.full(len(t), oid))
            sem_col.append(np.tile(rgba[:3], (len(v), 1)))
        objects.append({"object_id": oid, "name": name, "category": category})
    glb = scan_dir / f"{scan}.glb"
    glb.write_bytes(scene.export(file_type="glb"))
    faces_obj = np.concatenate(sem_obj)
    cat_of = {
        o["object_id"]: MPCAT40.index(OURS_TO_MPCAT40.get(o["category"], "misc")) for o in objects
    }
    write_semantic_ply(
        scan_dir / f"{scan}_semantic.ply",
        np.concatenate(sem_v),
        np.concatenate(sem_t),
        faces_obj,
        np.vectorize(cat_of.get)(faces_obj),
        np.concatenate(sem_col),
    )
    verts = np.concatenate(sem_v)
    tris = np.concatenate(sem_t)
    for o in objects:  # oriented boxes (axis aligned here) of each object's triangles
        pts = verts[np.unique(tris[faces_obj == o["object_id"]])]
        o["center"] = ((pts.min(0) + pts.max(0)) / 2).tolist()
        o["half_extents"] = ((pts.max(0) - pts.min(0)) / 2).tolist()
    write_house_file(scan_dir / f"{scan}.house", objects)
    doors = [
        {"center": list(d.center), "axis": d.axis, "width": d.width} for d in house.layout.doors
    ]
    rooms = [
        {"room_id": r.room_id, "room_type": r.room_type, "polygon": [list(p) for p in r.polygon]}
        for r in house.rooms
    ]
    (scan_dir / f"{scan}_objects.json").write_text(
        json.dumps({"source": house.scene_id, "objects": objects, "doors": doors, "rooms": rooms})
    )
    nav = scan_dir / f"{scan}{NAVMESH_SUFFIX}"
    if navmesh:
        write_navmesh(house, nav)
    elif nav.exists():  # a re-export without one must not leave an old one to be read
        nav.unlink()
    return glb
