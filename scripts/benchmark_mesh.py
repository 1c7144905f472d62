"""Mesh-path benchmarks: the export round trip, nav-grid build time, raster speed, memory.

    python -m scripts.benchmark_mesh roundtrip --episodes 50 --work runs/mesh_rt
    python -m scripts.benchmark_mesh roundtrip --episodes 50 --geometry plan --work runs/mesh_plan
    python -m scripts.benchmark_mesh roundtrip --episodes 50 --no-navmesh --work runs/mesh_drawn
    python -m scripts.benchmark_mesh navgrid --subdivide 4 --episode-index 1 --work runs/mesh_big
    python -m scripts.benchmark_mesh views --resolution 224 --work runs/mesh_rt
    python -m scripts.benchmark_mesh twostorey --work runs/two_storey

``roundtrip`` exports the first N val_unseen episodes (vlnce-export-scenes), runs the env's
shortest-path oracle through the procedural path and through the mesh path (dataset file +
scenes_dir, rendering on) and compares NE / SPL / nDTW per episode (exact DTW on both sides,
against the same dense reference); ``--geometry plan`` exports the houses as their occupancy
grids see them, which isolates the mesh path from the drawn-vs-plan geometry. The export writes
a navigation mesh beside each house, which the mesh path's walkable grid is built from;
``--no-navmesh`` leaves it out, so the grid comes from the drawn mesh (what a scene without one
gets). ``navgrid`` always measures the grid of the subdivided drawn mesh. Each command prints
one JSON line, peak memory included.
"""

from __future__ import annotations

import argparse
import json
import resource
import sys
import time
from pathlib import Path

import numpy as np

DATASET = "datasets/R2R_VLNCE_v1-3_preprocessed/val_unseen/val_unseen.json.gz"


def _peak_mb() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _oracle_episode(env, index: int) -> dict:
    obs, info = env.reset(options={"episode_index": index})
    done = False
    while not done:
        obs, _, term, trunc, info = env.step(info["oracle_action"])
        done = term or trunc
    return info["vln"]


def roundtrip(args) -> dict:
    """Oracle on both paths over the same exported episodes."""
    import gymnasium as gym

    import vlnce_gym  # noqa: F401
    from vlnce_gym.export_scenes import export

    work = Path(args.work)
    t = time.perf_counter()
    res = export("val_unseen", args.episodes, work, geometry=args.geometry,
                 navmesh=not args.no_navmesh)
    export_s = time.perf_counter() - t
    kw = {
        "render": not args.no_render,
        "dtw": "exact",
        "sensor": {"width": args.resolution, "height": args.resolution, "shader": "raster"},
        "teacher": True,
    }
    proc = gym.make("VLNCE-Waypoint-v0", split="val_unseen", **kw)
    mesh = gym.make(
        "VLNCE-Waypoint-v0", dataset_path=res["episodes"], scenes_dir=res["scenes_dir"], **kw
    )
    rows = []
    t = time.perf_counter()
    for i in range(res["count"]):
        a, b = _oracle_episode(proc, i), _oracle_episode(mesh, i)
        rows.append({k: (float(a[k]), float(b[k])) for k in ("sr", "ne", "spl", "ndtw")})
    run_s = time.perf_counter() - t
    out = {
        "episodes": len(rows),
        "geometry": args.geometry,
        "navmesh": not args.no_navmesh,
        "export_s": round(export_s, 1),
        "run_s": round(run_s, 1),
        "sr_procedural": float(np.mean([r["sr"][0] for r in rows])),
        "sr_mesh": float(np.mean([r["sr"][1] for r in rows])),
    }
    for k in ("ne", "spl", "ndtw"):
        d = np.array([abs(r[k][0] - r[k][1]) for r in rows])
        out[f"{k}_mean_procedural"] = round(float(np.mean([r[k][0] for r in rows])), 3)
        out[f"{k}_mean_mesh"] = round(float(np.mean([r[k][1] for r in rows])), 3)
        out[f"{k}_within_0.02"] = round(float((d <= 0.02).mean()), 3)
        out[f"{k}_absdiff_median"] = round(float(np.median(d)), 3)
        out[f"{k}_absdiff_max"] = round(float(d.max()), 3)
    out["all_three_within_0.02"] = round(
        float(
            np.mean(
                [all(abs(r[k][0] - r[k][1]) <= 0.02 for k in ("ne", "spl", "ndtw")) for r in rows]
            )
        ),
        3,
    )
    (work / "roundtrip.json").write_text(json.dumps({"summary": out, "episodes": rows}, indent=1))
    return out


def navgrid(args) -> dict:
    """First build (no cache) and cached load of a subdivided exported house's nav grid."""
    from vlnce_gym.export_scenes import scan_name
    from vlnce_gym.episodes.splits import EpisodeSource
    from vlnce_gym.scene.export import export_house
    from vlnce_gym.scene.house import seed_from_scene_id
    from vlnce_gym.scene.mesh_scene import MeshScene, load_triangles

    work = Path(args.work)
    src = EpisodeSource("val_unseen")
    first = src[args.episode_index]
    seed = seed_from_scene_id(first.scene_id)
    scan = scan_name(seed)
    glb = export_house(
        src.houses.get(seed), work / "mp3d" / scan, scan, args.subdivide, navmesh=False
    )
    cache = work / "cache"
    for f in cache.glob("*.npz"):
        f.unlink()
    t = time.perf_counter()
    v, f = load_triangles(glb, "z")
    load_s = time.perf_counter() - t
    anchors = [first.start_position]
    t = time.perf_counter()
    grid = MeshScene(
        f"mp3d/{scan}/{scan}.glb", glb, "z", nav_cache_dir=str(cache), anchors=anchors
    ).grid()
    first_s = time.perf_counter() - t
    t = time.perf_counter()
    grid2 = MeshScene(
        f"mp3d/{scan}/{scan}.glb", glb, "z", nav_cache_dir=str(cache), anchors=anchors
    ).grid()
    cached_s = time.perf_counter() - t
    return {
        "triangles": int(len(f)),
        "glb_mb": round(glb.stat().st_size / 2**20, 1),
        "mesh_load_s": round(load_s, 2),
        "first_build_s": round(first_s, 2),
        "cached_s": round(cached_s, 3),
        "free_cells": int(grid.free.sum()),
        "same_grid": bool((grid.free == grid2.free).all()),
    }


def views(args) -> dict:
    """Raster views/s of the 12-view rig in the first exported scene and its procedural twin."""
    from vlnce_gym.episodes.r2r import read_dataset
    from vlnce_gym.scene.builder import build_scene
    from vlnce_gym.scene.house import generate_house
    from vlnce_gym.scene.mesh_builder import build_mesh_scene
    from vlnce_gym.scene.mesh_scene import MeshScene, resolve_scene_path, up_axis
    from vlnce_gym.sensors.panorama import PanoramaRig

    work = Path(args.work)
    ep = read_dataset(work / DATASET).episodes[args.episode_index]
    path = resolve_scene_path(ep.scene_id, work / "scene_datasets")
    if args.glb:
        path = Path(args.glb)
    mesh = MeshScene(
        ep.scene_id,
        path,
        up_axis(path),
        anchors=[ep.start_position],
        nav_cache_dir=str(work / "cache"),
    )
    house = generate_house(int(ep.info["source_scene_id"].rsplit("_", 1)[1]))
    pose = np.array([*ep.start_position[:2], ep.start_yaw])
    out = {"resolution": args.resolution}
    for name, built in (
        ("mesh", build_mesh_scene(mesh, "raster", semantic=not args.no_semantic)),
        ("procedural", build_scene(house, "raster")),
    ):
        rig = PanoramaRig(built, args.resolution, args.resolution, 12, shader="raster")
        rig.capture(pose)
        rates = []
        for _ in range(args.repeats):
            t = time.perf_counter()
            for k in range(args.steps):
                rig.capture(pose + [0.0, 0.0, 0.1 * k])
            rates.append(12 * args.steps / (time.perf_counter() - t))
        out[f"{name}_views_per_s"] = round(float(np.median(rates)), 1)
        out[f"{name}_shapes"] = int(built.num_shapes)
    return out


def twostorey(args) -> dict:
    """Cross-floor episodes in a two-storey scene with stairs, run by the oracle."""
    import gymnasium as gym

    import vlnce_gym  # noqa: F401
    from vlnce_gym.scene.two_storey import write_two_storey

    res = write_two_storey(Path(args.work), args.episodes)
    env = gym.make(
        "VLNCE-Waypoint-v0",
        dataset_path=res["episodes"],
        scenes_dir=res["scenes_dir"],
        teacher=True,
        render=not args.no_render,
        max_steps=25,
        sensor={"width": args.resolution, "height": args.resolution, "shader": "raster"},
    )
    rows = [_oracle_episode(env, i) for i in range(res["count"])]
    return {
        "episodes": len(rows),
        "sr": float(np.mean([r["sr"] for r in rows])),
        "spl": round(float(np.mean([r["spl"] for r in rows])), 3),
        "climb_m": res["climb_m"],
        "geodesic_3d_mean": res["geodesic_3d_mean"],
    }


def main(argv: list[str] | None = None) -> int:
    """Run one benchmark and print its JSON line."""
    p = argparse.ArgumentParser(prog="benchmark_mesh", description=__doc__.splitlines()[0])
    p.add_argument("what", choices=("roundtrip", "navgrid", "views", "twostorey"))
    p.add_argument("--work", required=True, help="work folder")
    p.add_argument("--episodes", type=int, default=50)
    p.add_argument("--resolution", type=int, default=64)
    p.add_argument("--subdivide", type=int, default=4)
    p.add_argument(
        "--episode-index", type=int, default=1, help="navgrid: the house of this episode"
    )
    p.add_argument("--steps", type=int, default=10)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--glb", default=None, help="views: render this mesh file instead")
    p.add_argument("--no-render", action="store_true")
    p.add_argument(
        "--geometry",
        default="visual",
        choices=("visual", "plan"),
        help="roundtrip: export as drawn, or as the occupancy grid sees the house",
    )
    p.add_argument(
        "--no-navmesh",
        action="store_true",
        help="roundtrip: export no navigation mesh (the grid is built from the drawn mesh)",
    )
    p.add_argument("--no-semantic", action="store_true", help="views: SAPIEN's file loader path")
    args = p.parse_args(argv)
    out = {"roundtrip": roundtrip, "navgrid": navgrid, "views": views, "twostorey": twostorey}[
        args.what
    ](args)
    out["peak_rss_mb"] = round(_peak_mb(), 0)
    print(json.dumps(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
