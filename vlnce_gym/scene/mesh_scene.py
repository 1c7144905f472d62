"""Scenes from mesh files: Matterport3D ``mp3d/<scan>/<scan>.glb`` or any .glb/.gltf/.obj/.ply.

A :class:`MeshScene` stands where a procedural :class:`~vlnce_gym.scene.house.House` stands in
the env: it has a ``scene_id``, a ``layout`` (no rooms or walls; doors from the scene's object
list when it has one) and ``grid(agent_radius)``, an occupancy grid built from the mesh's
walkable height grid (:mod:`vlnce_gym.navigation.heightgrid`, cached on disk). Meshes are read
with trimesh and turned z-up: Matterport3D meshes (``mp3d/`` scenes), .ply and .obj are z-up
already; other .glb/.gltf files follow glTF's y-up convention (``scene_up`` overrides).

The grid is built from a *navigation mesh* beside the scene file when there is one, as habitat
keeps a ``.navmesh`` beside each scene's ``.glb``: ``<stem>.navmesh.glb`` (or ``.gltf``, ``.obj``,
``.ply``) beside ``<stem>.glb``, read in the scene's frame (the same up axis). Our exports write
one (the house as its occupancy grid sees it); other scenes (a Matterport3D copy, your own GLB)
get their grid from the rendered mesh itself unless one is put beside them. The scene's
``nav_path`` says which file the grid came from; the rendered and semantic meshes are unchanged.
"""

from __future__ import annotations

import json
import os
import warnings
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from scipy import ndimage

from vlnce_gym.navigation.grid import DEFAULT_RESOLUTION, OccupancyGrid
from vlnce_gym.navigation.heightgrid import (
    AGENT_HEIGHT,
    MAX_CLIMB,
    cached_height_field,
    project,
    select_components,
)
from vlnce_gym.scene.layout import Door, HouseLayout

MESH_SUFFIXES = (".glb", ".gltf", ".obj", ".ply")
NAVMESH_TAG = ".navmesh"  # <stem>.navmesh.glb (any of MESH_SUFFIXES) beside <stem>.glb
HABITAT_PREFIX = "data/scene_datasets/"
SNAP_DISTANCE = 0.3  # a start/goal this close to free space is moved onto it; farther is refused
HEIGHT_TOLERANCE = 0.5  # metres between an episode point's height and the floor under it


class SceneNotFoundError(FileNotFoundError):
    """A scene file named by an episode is not where it was looked for."""


def is_mesh_scene(scene_id: str) -> bool:
    """Whether a scene id names a mesh file (rather than a procedural house)."""
    return scene_id.lower().endswith(MESH_SUFFIXES)


def resolve_scene_path(scene_id: str, scenes_dir: str | Path | None) -> Path:
    """The file of a scene id: absolute, or under ``scenes_dir`` (``data/scene_datasets``).

    Raises:
        SceneNotFoundError: With the paths searched and how to point at the right folder.
    """
    rel = scene_id[len(HABITAT_PREFIX) :] if scene_id.startswith(HABITAT_PREFIX) else scene_id
    tried = []
    if os.path.isabs(scene_id):
        tried.append(Path(scene_id))
    if scenes_dir is not None:
        tried += [Path(scenes_dir) / rel, Path(scenes_dir) / scene_id]
    for p in tried:
        if p.is_file():
            return p
    if not tried:
        raise SceneNotFoundError(
            f"scene {scene_id!r} is a mesh file but no scenes_dir was given; pass scenes_dir= "
            "(--scenes-dir) pointing at the folder holding 'mp3d/<scan>/<scan>.glb' "
            "(habitat's data/scene_datasets)."
        )
    raise SceneNotFoundError(
        f"scene file for {scene_id!r} not found; looked for "
        f"{', '.join(map(str, dict.fromkeys(tried)))}. "
        "Check scenes_dir (--scenes-dir): it must hold 'mp3d/<scan>/<scan>.glb'."
    )


def up_axis(path: Path, scene_up: str = "auto") -> str:
    """'z' or 'y': the up axis of a mesh file (see the module docstring)."""
    if scene_up not in ("auto", "y", "z"):
        raise ValueError(f"scene_up must be 'auto', 'y' or 'z', got {scene_up!r}.")
    if scene_up != "auto":
        return scene_up
    if "mp3d" in [part.lower() for part in path.parts] or path.suffix.lower() in (".ply", ".obj"):
        return "z"
    return "y"


def find_navmesh(path: Path) -> Path | None:
    """The navigation mesh beside a scene file (``<stem>.navmesh.glb``, ...), or None."""
    for suffix in MESH_SUFFIXES:
        nav = path.with_name(path.stem + NAVMESH_TAG + suffix)
        if nav.is_file():
            return nav
    return None


def load_triangles(path: Path, up: str) -> tuple[np.ndarray, np.ndarray]:
    """(vertices (V, 3) z-up, triangles (F, 3)) of every mesh in a file, node transforms applied."""
    import trimesh

    try:
        loaded = trimesh.load(str(path), force="scene", process=False)
    except Exception as err:  # noqa: BLE001 - trimesh raises many types for a bad file
        raise ValueError(f"cannot read mesh {path} ({type(err).__name__}: {err}).") from None
    meshes = [g for g in loaded.dump() if hasattr(g, "faces") and len(g.faces)]
    if not meshes:
        raise ValueError(f"mesh {path} holds no triangles.")
    v = np.concatenate([np.asarray(m.vertices, np.float64) for m in meshes])
    offsets = np.cumsum([0] + [len(m.vertices) for m in meshes[:-1]])
    f = np.concatenate(
        [np.asarray(m.faces, np.int64) + o for m, o in zip(meshes, offsets, strict=True)]
    )
    if up == "y":
        v = np.stack([v[:, 0], -v[:, 2], v[:, 1]], axis=1)
    return v, f


def _cache_dir(path: Path, nav_cache_dir: str | None) -> Path:
    if nav_cache_dir:
        return Path(nav_cache_dir)
    local = path.parent / ".vlnce_cache"
    if os.access(path.parent, os.W_OK):
        return local
    return Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "vlnce_gym" / "nav"


@dataclass
class MeshGrid(OccupancyGrid):
    """An occupancy grid from a mesh, with the floor height (z) of every walkable cell."""

    floor_height: np.ndarray | None = None
    overlap_cells: int = 0

    def height_at(self, xy) -> float:
        """Floor height under a world point (the nearest walkable cell's when off it)."""
        r, c = self.to_cells(np.asarray(xy, dtype=np.float64)[:2])
        h = float(self.floor_height[r, c])
        return h if np.isfinite(h) else float(np.nanmedian(self.floor_height))


@dataclass
class MeshScene:
    """A scene read from a mesh file (see the module docstring)."""

    scene_id: str
    path: Path
    up: str = "z"
    agent_height: float = AGENT_HEIGHT
    max_climb: float = MAX_CLIMB
    nav_cache_dir: str | None = None
    anchors: list = field(default_factory=list)  # episode points choosing the walkable component
    layout: HouseLayout | None = None
    objects: list = field(default_factory=list)
    navmesh: bool = True  # build the grid from the navigation mesh beside the file, if any
    nav_path: Path | None = None  # the file the walkable grid is built from (set at init)
    _grids: dict = field(default_factory=dict, repr=False)
    _hf: object = field(default=None, repr=False)

    def __post_init__(self) -> None:
        """Pick the mesh the grid comes from; read the object list's doors into the layout."""
        self.path = Path(self.path)
        if self.nav_path is None:
            self.nav_path = (find_navmesh(self.path) if self.navmesh else None) or self.path
        if self.layout is None:
            self.layout = HouseLayout(-1, (), tuple(self._doors()), (), (0.0, 0.0, 0.0, 0.0))

    @property
    def uses_navmesh(self) -> bool:
        """Whether the walkable grid comes from a navigation mesh (not the rendered file)."""
        return self.nav_path != self.path

    @property
    def rooms(self) -> tuple:
        """Mesh scenes carry no room plan."""
        return ()

    def sidecar(self, suffix: str) -> Path:
        """A file beside the mesh: ``<stem><suffix>`` (e.g. ``_semantic.ply``, ``.house``)."""
        return self.path.with_name(self.path.stem + suffix)

    def _doors(self) -> list[Door]:
        own = self.sidecar("_objects.json")
        if own.is_file():
            doc = json.loads(own.read_text())
            return [
                Door(i, (-1, -1), tuple(d["center"]), d["axis"], float(d["width"]))
                for i, d in enumerate(doc.get("doors", []))
            ]
        house = self.sidecar(".house")
        if not house.is_file():
            return []
        from vlnce_gym.scene.semantics import read_house_file

        doors = []
        for o in read_house_file(house).values():
            if o["mpcat40"] == "door":
                (cx, cy, _), (rx, ry, _) = o["center"], o["half_extents"]
                doors.append(
                    Door(len(doors), (-1, -1), (cx, cy), "x" if rx >= ry else "y", 2 * max(rx, ry))
                )
        return doors

    def _nav_triangles(self) -> tuple[np.ndarray, np.ndarray]:
        try:
            return load_triangles(self.nav_path, self.up)
        except ValueError as err:
            if not self.uses_navmesh:
                raise
            raise ValueError(
                f"the navigation mesh beside scene {self.scene_id} is unusable: "
                f"{str(err).rstrip('.')}; fix or remove {self.nav_path.name} to build the grid "
                "from the scene's own mesh."
            ) from None

    def height_field(self):
        """The walkable height field of ``nav_path``, from the disk cache when built before."""
        if self._hf is None:
            self._hf = cached_height_field(
                self.nav_path,
                _cache_dir(self.path, self.nav_cache_dir),
                self._nav_triangles,
                tag=f"up={self.up}",
                resolution=DEFAULT_RESOLUTION,
                agent_height=self.agent_height,
                max_climb=self.max_climb,
            )
        return self._hf

    def grid(self, agent_radius: float = 0.18) -> MeshGrid:
        """Occupancy grid of the walkable floor (the components holding ``anchors``), cached."""
        key = round(agent_radius, 4)
        if key not in self._grids:
            hf = self.height_field()
            walkable, height, overlap = project(hf, select_components(hf, self.anchors or None))
            if overlap > 100:  # more than a few stair-edge cells: storeys stacked over each other
                warnings.warn(
                    f"scene {self.scene_id} has walkable floors stacked over {overlap} cells; "
                    "the env's 2-D navigation keeps the lowest floor there, so upper "
                    "storeys above it are not reachable.",
                    stacklevel=2,
                )
            clearance = ndimage.distance_transform_edt(walkable) * hf.resolution
            free = walkable & (clearance > agent_radius)
            self._grids[key] = MeshGrid(
                hf.origin,
                hf.resolution,
                ~walkable,
                free,
                np.full(hf.shape, -1, np.int16),
                height,
                overlap,
            )
            if self.layout.bounds == (0.0, 0.0, 0.0, 0.0):
                rows, cols = np.nonzero(walkable)
                x0, y0 = hf.origin
                r = hf.resolution
                b = (
                    (
                        x0 + cols.min() * r,
                        y0 + rows.min() * r,
                        x0 + (cols.max() + 1) * r,
                        y0 + (rows.max() + 1) * r,
                    )
                    if len(rows)
                    else (x0, y0, x0, y0)
                )
                self.layout = HouseLayout(-1, (), self.layout.doors, (), tuple(map(float, b)))
        return self._grids[key]

    def place(self, point, grid: MeshGrid, what: str, episode_id) -> np.ndarray:
        """A start/goal (x, y, z) on free space: itself, or the nearest free cell.

        The nearest free cell is taken when it lies within :data:`SNAP_DISTANCE`.

        Raises:
            ValueError: The point is off the walkable surface, naming the episode.
        """
        p = np.asarray(point, dtype=np.float64)
        if grid.is_free(p[:2]) and abs(grid.height_at(p[:2]) - p[2]) <= HEIGHT_TOLERANCE:
            return p[:2]
        dist, (ri, ci) = ndimage.distance_transform_edt(~grid.free, return_indices=True)
        r, c = grid.to_cells(p[:2])
        snapped = grid.to_world(np.array([ri[r, c], ci[r, c]]))
        if (
            dist[r, c] * grid.resolution <= SNAP_DISTANCE + grid.resolution
            and abs(grid.height_at(snapped) - p[2]) <= HEIGHT_TOLERANCE
        ):
            return snapped
        raise ValueError(
            f"episode {episode_id!r}: its {what} {p.round(3).tolist()} (z-up) is off the walkable "
            f"surface of {self.scene_id} (nearest free floor "
            f"{dist[r, c] * grid.resolution:.2f} m away, floor height there "
            f"{grid.height_at(p[:2]):.2f} m); check the episode file and the mesh's up axis "
            f"(read as {self.up}-up; set scene_up='y' or 'z' if that is wrong)."
        )


class MeshSceneCache:
    """Mesh scenes by id, each loaded once; every episode of a scene checked when it loads."""

    def __init__(
        self,
        scenes_dir: str | None,
        scene_up: str = "auto",
        nav_cache_dir: str | None = None,
        agent_height: float = AGENT_HEIGHT,
        max_climb: float = MAX_CLIMB,
    ) -> None:
        """Look scenes up under ``scenes_dir``."""
        self.scenes_dir, self.scene_up, self.nav_cache_dir = scenes_dir, scene_up, nav_cache_dir
        self.agent_height, self.max_climb = agent_height, max_climb
        self._scenes: dict[str, MeshScene] = {}

    def get(self, scene_id: str, episodes=(), agent_radius: float = 0.18) -> MeshScene:
        """The scene of an id; on first load its ``episodes`` are checked (start and goal)."""
        if scene_id not in self._scenes:
            path = resolve_scene_path(scene_id, self.scenes_dir)
            scene = MeshScene(
                scene_id,
                path,
                up_axis(path, self.scene_up),
                self.agent_height,
                self.max_climb,
                self.nav_cache_dir,
                anchors=[e.start_position for e in episodes],
            )
            grid = scene.grid(agent_radius)
            for e in episodes:
                scene.place(e.start_position, grid, "start", e.episode_id)
                scene.place(e.goal_position, grid, "goal", e.episode_id)
            self._scenes[scene_id] = scene
        return self._scenes[scene_id]
