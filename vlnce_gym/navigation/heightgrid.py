"""Walkable surfaces of a triangle mesh as a multi-level height grid, like habitat's navmesh.

The mesh (z-up) is sampled: walkable-sloped faces at the cell centres they cover, steep faces
on a lattice finer than a cell, shifted half a cell into the solid, at the cell centres within
their span (:func:`steep_cells`). A cell holds a
*node* at height ``h`` where an upward-facing surface (slope under ``max_slope`` degrees) lies
and no geometry occupies the band ``(h + max_climb, h + agent_height)`` above it (headroom).
Nodes of one cell closer than ``max_climb`` merge into the highest. Two nodes of neighbouring
cells are joined when their heights differ by at most ``max_climb`` (habitat's navmesh default:
0.2 m), so stairs join floors while table tops and beds stay islands. The result is cached on
disk per scene (:func:`cached_height_field`).

:func:`project` flattens the nodes of the chosen components to one height per cell, which the
2-D navigation (occupancy grid, geodesics, actuator) uses; :class:`LevelGraph` keeps every level
for geodesics across floors.
"""

from __future__ import annotations

import hashlib
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components, dijkstra

from vlnce_gym.navigation.grid import DEFAULT_RESOLUTION

AGENT_HEIGHT = 1.5  # habitat navmesh defaults
MAX_CLIMB = 0.2
MAX_SLOPE_DEG = 45.0
CEILING_LOOKUP = 5.0  # metres above the head searched for a ceiling (indoor surfaces have one)
_CACHE_VERSION = 4
_SPAN = 1.0e4  # key = cell * _SPAN + (z - zmin); heights span less than this
_NEIGHBOURS = ((0, 1), (1, 0), (1, 1), (1, -1))  # half of the 8-neighbourhood (edges undirected)


@dataclass
class HeightField:
    """Walkable nodes of a mesh.

    Attributes:
        origin: World (x, y) of the corner of cell (0, 0).
        resolution: Cell size (m).
        shape: (rows, cols); row indexes y, col indexes x.
        node_cell: (N,) flat cell index of each node, sorted by cell then height.
        node_height: (N,) floor height (z, m) of each node.
        covered: (N,) whether some geometry lies above the node's head (a ceiling).
        edges: (E, 2) node pairs of neighbouring cells within ``max_climb`` of each other.
    """

    origin: tuple[float, float]
    resolution: float
    shape: tuple[int, int]
    node_cell: np.ndarray
    node_height: np.ndarray
    covered: np.ndarray
    edges: np.ndarray

    @property
    def num_nodes(self) -> int:
        """Number of walkable nodes."""
        return int(len(self.node_cell))

    def components(self) -> np.ndarray:
        """Connected-component label of each node."""
        n = self.num_nodes
        g = csr_matrix((np.ones(len(self.edges)), (self.edges[:, 0], self.edges[:, 1])), (n, n))
        return connected_components(g, directed=False)[1]

    def node_at(self, xyz, tolerance: float = 0.5) -> int:
        """The node under a world point (x, y, z) within ``tolerance`` in height; -1 if none."""
        x, y, z = (float(v) for v in xyz)
        r = int(math.floor((y - self.origin[1]) / self.resolution))
        c = int(math.floor((x - self.origin[0]) / self.resolution))
        if not (0 <= r < self.shape[0] and 0 <= c < self.shape[1]):
            return -1
        cell = r * self.shape[1] + c
        lo, hi = np.searchsorted(self.node_cell, [cell, cell + 1])
        if lo == hi:
            return -1
        k = lo + int(np.argmin(np.abs(self.node_height[lo:hi] - z)))
        return k if abs(float(self.node_height[k]) - z) <= tolerance else -1


def sample_surface(
    vertices: np.ndarray,
    faces: np.ndarray,
    spacing: float,
    chunk: int = 2_000_000,
    shift: float = 0.0,
):
    """Points on every triangle at most ``spacing`` apart along its two shorter edges.

    A triangle with corner ``a`` opposite its longest edge and edges ``e1``, ``e2`` from it gets
    the points ``a + i/n1 e1 + j/n2 e2`` (``i/n1 + j/n2 <= 1``, ``n = ceil(|e| / spacing)``), so a
    long sliver costs its length, not its length squared. Each point is moved ``shift`` metres
    against the horizontal part of its face's normal (into the solid): with half a cell, a
    vertical face marks the cells whose centres lie just behind it (:func:`steep_cells` keeps
    those within the face's span), and a one-sided scan wall still marks a continuous row.

    Returns:
        (points (P, 3), face (P,): the index in ``faces`` of each point's triangle).
    """
    tri = vertices[faces].astype(np.float64)  # (T, 3, 3)
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    ok = np.flatnonzero(np.linalg.norm(normal, axis=1) > 1e-12)
    tri, normal = tri[ok], normal[ok]
    horiz = np.linalg.norm(normal[:, :2], axis=1)
    nudge = np.zeros_like(normal)
    steep = horiz > 1e-9
    nudge[steep, :2] = -shift * normal[steep, :2] / horiz[steep, None]
    opposite = np.linalg.norm(
        tri[:, [1, 2, 0]] - tri[:, [2, 0, 1]], axis=2
    )  # edge opposite corner k
    k0 = np.argmax(opposite, axis=1)
    t = np.arange(len(tri))
    a, b, c = tri[t, k0], tri[t, (k0 + 1) % 3], tri[t, (k0 + 2) % 3]
    e1, e2 = b - a, c - a
    n1 = np.maximum(1, np.ceil(np.linalg.norm(e1, axis=1) / spacing)).astype(np.int64)
    n2 = np.maximum(1, np.ceil(np.linalg.norm(e2, axis=1) / spacing)).astype(np.int64)
    counts = (n1 + 1) * (n2 + 1)
    pts, owners = [], []
    bounds = np.searchsorted(np.cumsum(counts), np.arange(chunk, counts.sum() + chunk, chunk))
    lo = 0
    for hi in np.unique(np.append(bounds, len(tri))):
        hi = max(int(hi), lo + 1)
        sel = np.arange(lo, min(hi, len(tri)))
        lo = hi
        if not len(sel):
            continue
        cnt = counts[sel]
        owner = np.repeat(np.arange(len(sel)), cnt)
        idx = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        m1, m2 = n1[sel][owner], n2[sel][owner]
        i, j = idx // (m2 + 1), idx % (m2 + 1)
        keep = i * m2 + j * m1 <= m1 * m2
        owner, i, j, m1, m2 = owner[keep], i[keep], j[keep], m1[keep], m2[keep]
        g = sel[owner]
        p = a[g] + (i / m1)[:, None] * e1[g] + (j / m2)[:, None] * e2[g] + nudge[g]
        pts.append(p)
        owners.append(ok[g])
    if not pts:
        return np.zeros((0, 3)), np.zeros(0, dtype=np.int64)
    return np.concatenate(pts), np.concatenate(owners)


def sample_centres(
    vertices: np.ndarray,
    faces: np.ndarray,
    origin,
    resolution: float,
    shape: tuple[int, int],
    chunk: int = 2_000_000,
):
    """The cell centres each triangle covers in plan view, with the triangle's height there.

    Returns:
        (flat cell index (P,), z (P,)).
    """
    tri = vertices[faces].astype(np.float64)
    h, w = shape
    gx = (tri[:, :, 0] - origin[0]) / resolution - 0.5  # cell-centre coordinates
    gy = (tri[:, :, 1] - origin[1]) / resolution - 0.5
    c0 = np.clip(np.ceil(gx.min(1) - 1e-9), 0, w - 1).astype(np.int64)
    c1 = np.clip(np.floor(gx.max(1) + 1e-9), -1, w - 1).astype(np.int64)
    r0 = np.clip(np.ceil(gy.min(1) - 1e-9), 0, h - 1).astype(np.int64)
    r1 = np.clip(np.floor(gy.max(1) + 1e-9), -1, h - 1).astype(np.int64)
    nc, nr = np.maximum(c1 - c0 + 1, 0), np.maximum(r1 - r0 + 1, 0)
    counts = nc * nr
    cells, zs = [], []
    ends = np.cumsum(counts)
    lo = 0
    while lo < len(tri):
        hi = max(lo + 1, int(np.searchsorted(ends, (ends[lo - 1] if lo else 0) + chunk)))
        sel = np.arange(lo, min(hi, len(tri)))
        lo = hi
        cnt = counts[sel]
        if cnt.sum() == 0:
            continue
        owner = np.repeat(np.arange(len(sel)), cnt)
        idx = np.arange(cnt.sum()) - np.repeat(np.cumsum(cnt) - cnt, cnt)
        g = sel[owner]
        col = c0[g] + idx % nc[g]
        row = r0[g] + idx // nc[g]
        px, py = col.astype(np.float64), row.astype(np.float64)
        x0, y0 = gx[g, 0], gy[g, 0]
        e1x, e1y = gx[g, 1] - x0, gy[g, 1] - y0
        e2x, e2y = gx[g, 2] - x0, gy[g, 2] - y0
        det = e1x * e2y - e2x * e1y
        ok = np.abs(det) > 1e-12
        det = np.where(ok, det, 1.0)
        u = ((px - x0) * e2y - e2x * (py - y0)) / det
        v = (e1x * (py - y0) - (px - x0) * e1y) / det
        inside = ok & (u >= -1e-9) & (v >= -1e-9) & (u + v <= 1 + 1e-9)
        z = tri[g, 0, 2] + u * (tri[g, 1, 2] - tri[g, 0, 2]) + v * (tri[g, 2, 2] - tri[g, 0, 2])
        cells.append((row * w + col)[inside])
        zs.append(z[inside])
    if not cells:
        return np.zeros(0, np.int64), np.zeros(0)
    return np.concatenate(cells), np.concatenate(zs)


def steep_cells(
    vertices: np.ndarray,
    faces: np.ndarray,
    origin,
    resolution: float,
    shape: tuple[int, int],
):
    """The cells whose centres lie just behind steep triangles, with the height of each sample.

    Points on each triangle (:func:`sample_surface`, under a cell apart) are moved half a cell
    into the solid; a point marks its cell when the cell centre lies within the triangle's span
    across its normal (the point's own cell can hold a centre beside the triangle's end). So a
    face marks the first row of centres behind it and no centre past its sides: a box marks the
    cells whose centres it covers, as :func:`~vlnce_gym.navigation.grid.build_grid` rasterises a
    rectangle.

    Returns:
        (flat cell index (P,), z (P,)).
    """
    h, w = shape
    pts, owner = sample_surface(vertices, faces, resolution / math.sqrt(2), shift=resolution / 2)
    col = np.clip(np.floor((pts[:, 0] - origin[0]) / resolution), 0, w - 1).astype(np.int64)
    row = np.clip(np.floor((pts[:, 1] - origin[1]) / resolution), 0, h - 1).astype(np.int64)
    tri = vertices[faces].astype(np.float64)
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])[:, :2]
    length = np.linalg.norm(normal, axis=1)
    along = np.stack([-normal[:, 1], normal[:, 0]], axis=1) / np.maximum(length, 1e-30)[:, None]
    span = np.einsum("tkd,td->tk", tri[:, :, :2], along)  # each corner's place across the normal
    lo, hi = span.min(axis=1) - 1e-6, span.max(axis=1) + 1e-6
    centre = np.stack(
        [origin[0] + (col + 0.5) * resolution, origin[1] + (row + 0.5) * resolution], axis=1
    )
    t = np.einsum("pd,pd->p", centre, along[owner])
    keep = (length[owner] <= 1e-9) | ((t >= lo[owner]) & (t <= hi[owner]))
    return (row * w + col)[keep], pts[keep, 2]


def build_height_field(
    vertices: np.ndarray,
    faces: np.ndarray,
    resolution: float = DEFAULT_RESOLUTION,
    agent_height: float = AGENT_HEIGHT,
    max_climb: float = MAX_CLIMB,
    max_slope_deg: float = MAX_SLOPE_DEG,
    pad: float = 0.5,
) -> HeightField:
    """Walkable nodes of a z-up triangle mesh (see the module docstring)."""
    vertices = np.asarray(vertices, dtype=np.float64)
    faces = np.asarray(faces, dtype=np.int64)
    if len(faces) == 0:
        raise ValueError("the mesh has no triangles; a scene needs floors to walk on.")
    lo = vertices.min(axis=0)
    hi = vertices.max(axis=0)
    origin = (
        math.floor((lo[0] - pad) / resolution) * resolution,
        math.floor((lo[1] - pad) / resolution) * resolution,
    )
    w = int(math.ceil((hi[0] + pad - origin[0]) / resolution))
    h = int(math.ceil((hi[1] + pad - origin[1]) / resolution))
    tri = vertices[faces]
    normal = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    norm = np.maximum(np.linalg.norm(normal, axis=1), 1e-30)
    flat = np.abs(normal[:, 2]) / norm >= math.cos(math.radians(max_slope_deg))
    # Walkable-sloped faces: the cell centres they cover; steep faces: points half a cell behind.
    wcell, wz = sample_centres(vertices, faces[flat], origin, resolution, (h, w))
    scell, sz = steep_cells(vertices, faces[~flat], origin, resolution, (h, w))
    cell = np.concatenate([wcell, scell])
    allz = np.concatenate([wz, sz])
    walk = np.concatenate([np.ones(len(wcell), bool), np.zeros(len(scell), bool)])
    zmin = float(lo[2]) - 1.0
    key = np.sort(cell * _SPAN + (allz - zmin))
    # Candidate floors: the highest walkable point of each (cell, 5 cm height bin).
    wc, wz = cell[walk], allz[walk]
    order = np.lexsort((wz, np.floor(wz / 0.05), wc))
    wc, wz = wc[order], wz[order]
    zb = np.floor(wz / 0.05)
    last = np.ones(len(wc), dtype=bool)
    last[:-1] = (wc[1:] != wc[:-1]) | (zb[1:] != zb[:-1])
    cc, ch = wc[last], wz[last]
    # Merge candidates of one cell within max_climb of each other into the highest.
    keep = np.ones(len(cc), dtype=bool)
    keep[:-1] = (cc[1:] != cc[:-1]) | (ch[1:] - ch[:-1] > max_climb)
    cc, ch = cc[keep], ch[keep]
    base = cc * _SPAN + (ch - zmin)
    blocked = (
        np.searchsorted(key, base + agent_height, "left")
        - np.searchsorted(key, base + max_climb, "right")
    ) > 0
    cc, ch, base = cc[~blocked], ch[~blocked], base[~blocked]
    covered = (
        np.searchsorted(key, base + agent_height + CEILING_LOOKUP, "right")
        - np.searchsorted(key, base + agent_height, "left")
    ) > 0
    edges = []
    rows, cols = cc // w, cc % w
    for dr, dc in _NEIGHBOURS:
        ok = (rows + dr < h) & (cols + dc >= 0) & (cols + dc < w)
        src = np.flatnonzero(ok)
        target = (cc[src] + dr * w + dc) * _SPAN + (ch[src] - zmin)
        j = np.searchsorted(base, target - max_climb, "left")
        j_ok = j < len(base)
        j = np.minimum(j, len(base) - 1)
        hit = j_ok & (np.abs(base[j] - target) <= max_climb)
        edges.append(np.stack([src[hit], j[hit]], axis=1))
    return HeightField(
        origin,
        resolution,
        (h, w),
        cc.astype(np.int64),
        ch.astype(np.float32),
        covered,
        np.concatenate(edges).astype(np.int64),
    )


def cache_key(path: str | Path, tag: str = "", **params) -> str:
    """Digest of a mesh file (path, size, modification time), a tag and the grid parameters.

    ``tag`` says how the file is read (e.g. its up axis).
    """
    p = Path(path).resolve()
    st = p.stat()
    text = f"{_CACHE_VERSION}|{p}|{st.st_size}|{st.st_mtime_ns}|{tag}|{sorted(params.items())}"
    return hashlib.sha1(text.encode()).hexdigest()[:16]


def save_height_field(path: Path, hf: HeightField) -> None:
    """Write a height field as .npz (atomically)."""
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(path.name + ".tmp.npz")
    np.savez(
        tmp,
        origin=np.asarray(hf.origin),
        resolution=hf.resolution,
        shape=np.asarray(hf.shape),
        node_cell=hf.node_cell,
        node_height=hf.node_height,
        covered=hf.covered,
        edges=hf.edges,
    )
    tmp.replace(path)


def load_height_field(path: Path) -> HeightField:
    """Read a height field written by :func:`save_height_field`."""
    with np.load(path) as d:
        return HeightField(
            tuple(d["origin"].tolist()),
            float(d["resolution"]),
            tuple(int(v) for v in d["shape"]),
            d["node_cell"],
            d["node_height"],
            d["covered"],
            d["edges"],
        )


def cached_height_field(
    mesh_path: str | Path, cache_dir: str | Path, load_mesh, tag: str = "", **params
) -> HeightField:
    """The height field of a mesh file, from ``cache_dir`` when built before with these params.

    Args:
        mesh_path: The mesh file the field is built from (a scene's navigation mesh or the
            scene file itself); its path, size and mtime are part of the cache key, so a grid
            built from another file, or from this one before it changed, is never reused.
        cache_dir: Folder of ``<name>-<key>.npz`` files.
        load_mesh: Callable returning (vertices, faces) z-up, called only on a cache miss.
        tag: More text for the key (how the file is read, e.g. its up axis).
        **params: Keywords of :func:`build_height_field`.
    """
    key = cache_key(mesh_path, tag, **params)
    file = Path(cache_dir) / f"{Path(mesh_path).stem}-{key}.npz"
    if file.exists():
        try:
            return load_height_field(file)
        except (OSError, ValueError, KeyError):
            pass  # a damaged cache entry is rebuilt
    hf = build_height_field(*load_mesh(), **params)
    try:
        save_height_field(file, hf)
    except OSError:
        pass  # a read-only cache only costs the rebuild next time
    return hf


def select_components(hf: HeightField, anchors=None, tolerance: float = 0.5) -> np.ndarray:
    """Boolean mask of the nodes to navigate on.

    With ``anchors`` (world points, e.g. episode starts) the components holding them; else the
    largest component whose nodes are mostly under a ceiling (indoor floors, not the roof).
    """
    labels = hf.components()
    if anchors is not None and len(anchors):
        chosen = {int(labels[k]) for k in (hf.node_at(a, tolerance) for a in anchors) if k >= 0}
        if chosen:
            return np.isin(labels, sorted(chosen))
    counts = np.bincount(labels)
    cover = np.bincount(labels, weights=hf.covered.astype(np.float64)) / np.maximum(counts, 1)
    score = np.where(cover >= 0.5, counts, counts * 1e-6)
    return labels == int(np.argmax(score))


def project(hf: HeightField, mask: np.ndarray):
    """One floor per cell from the selected nodes (the lowest where levels overlap).

    Returns:
        (walkable (rows, cols) bool, height (rows, cols) float32 with NaN elsewhere,
        overlapping cells count).
    """
    h, w = hf.shape
    walkable = np.zeros(h * w, dtype=bool)
    height = np.full(h * w, np.nan, dtype=np.float32)
    cells, heights = hf.node_cell[mask], hf.node_height[mask]
    first = np.ones(len(cells), dtype=bool)
    first[1:] = cells[1:] != cells[:-1]  # nodes are sorted by cell then height: lowest first
    walkable[cells[first]] = True
    height[cells[first]] = heights[first]
    return walkable.reshape(h, w), height.reshape(h, w), int((~first).sum())


class LevelGraph:
    """Geodesics over every level of a height field (stairs included), agent radius respected.

    A node is kept when its level continues ``ceil(radius / resolution)`` nodes in every
    direction (graph erosion); edges weigh the 3-D distance between node centres.
    """

    def __init__(self, hf: HeightField, agent_radius: float = 0.18) -> None:
        """Erode the nodes by the agent radius and build the weighted graph."""
        self.hf = hf
        n = hf.num_nodes
        a, b = hf.edges[:, 0], hf.edges[:, 1]
        alive = np.ones(n, dtype=bool)
        for _ in range(int(math.ceil(agent_radius / hf.resolution))):
            ok = alive[a] & alive[b]
            deg = np.bincount(a[ok], minlength=n) + np.bincount(b[ok], minlength=n)
            alive &= deg >= 8
        self.alive = alive
        w = hf.shape[1]
        ca, cb = hf.node_cell[a], hf.node_cell[b]
        dxy = hf.resolution * np.hypot(ca % w - cb % w, ca // w - cb // w)
        dz = hf.node_height[a].astype(np.float64) - hf.node_height[b]
        ok = alive[a] & alive[b]
        self.graph = csr_matrix((np.hypot(dxy, dz)[ok], (a[ok], b[ok])), (n, n))

    def distance(self, start_xyz, goal_xyz) -> float:
        """Geodesic length (m) between two points on the walkable surface; inf if disconnected.

        Raises:
            ValueError: A point is not on a (radius-eroded) walkable node.
        """
        ids = []
        for name, p in (("start", start_xyz), ("goal", goal_xyz)):
            k = self.hf.node_at(p)
            if k < 0 or not self.alive[k]:
                raise ValueError(f"{name} {list(map(float, p))} is not on the walkable surface.")
            ids.append(k)
        d = dijkstra(self.graph, directed=False, indices=ids[0])
        return float(d[ids[1]])
