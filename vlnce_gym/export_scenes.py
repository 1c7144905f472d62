"""`vlnce-export-scenes`: procedural houses as Matterport3D-style scenes + R2R-VLNCE episodes.

    vlnce-export-scenes --split val_unseen --episodes 50 --out data

writes habitat's layout under ``--out``:
``scene_datasets/mp3d/<scan>/<scan>.glb`` (+ ``_semantic.ply``, ``.house``, ``_objects.json``
and the navigation mesh ``<scan>.navmesh.glb`` the walkable grid is built from) and
``datasets/R2R_VLNCE_v1-3_preprocessed/<split>/<split>.json.gz`` (+ ``<split>_gt.json.gz``)
in habitat's y-up frame, with scene ids ``mp3d/<scan>/<scan>.glb``. Run them here with
``dataset_path=.../<split>.json.gz, scenes_dir=<out>/scene_datasets`` (or in habitat-sim).
"""

from __future__ import annotations

import argparse
import dataclasses
import sys
from pathlib import Path

DATASET_DIR = "datasets/R2R_VLNCE_v1-3_preprocessed"


def scan_name(seed: int) -> str:
    """The scan folder name of a procedural house."""
    return f"house{seed:05d}"


def export(
    split: str,
    episodes: int | None,
    out: str | Path,
    subdivide: int = 0,
    geometry: str = "visual",
    navmesh: bool = True,
) -> dict:
    """Export the first ``episodes`` episodes of a split and their houses; returns the paths.

    ``geometry``: "visual" (as drawn) or "plan" (as the occupancy grid sees the house; see
    :mod:`vlnce_gym.scene.export`). ``navmesh=False``: no ``<scan>.navmesh.glb`` beside each
    house (its walkable grid is then built from the drawn ``.glb``).
    """
    from tqdm import tqdm

    from vlnce_gym.episodes.instructions import VOCAB
    from vlnce_gym.episodes.r2r import write_dataset
    from vlnce_gym.episodes.splits import EpisodeSource
    from vlnce_gym.scene.export import GEOMETRIES, export_house
    from vlnce_gym.scene.house import seed_from_scene_id

    if geometry not in GEOMETRIES:
        raise ValueError(f"geometry must be one of {', '.join(GEOMETRIES)}, got {geometry!r}.")
    out = Path(out)
    source = EpisodeSource(split)
    n = min(episodes or len(source), len(source))
    eps, done = [], set()
    for i in tqdm(range(n), desc=f"export {split}", unit="ep"):
        e = source[i]
        seed = seed_from_scene_id(e.scene_id)
        scan = scan_name(seed)
        if seed not in done:
            export_house(
                source.houses.get(seed),
                out / "scene_datasets" / "mp3d" / scan,
                scan,
                subdivide,
                geometry,
                navmesh,
            )
            done.add(seed)
        eps.append(
            dataclasses.replace(
                e, scene_id=f"mp3d/{scan}/{scan}.glb", info=dict(e.info, source_scene_id=e.scene_id)
            )
        )
    path = out / DATASET_DIR / split / f"{split}.json.gz"
    gt = write_dataset(path, eps, VOCAB)
    return {
        "episodes": str(path),
        "gt": str(gt),
        "scenes_dir": str(out / "scene_datasets"),
        "houses": len(done),
        "count": len(eps),
    }


def main(argv: list[str] | None = None) -> int:
    """Parse arguments and export."""
    from vlnce_gym.episodes.splits import SPLITS

    p = argparse.ArgumentParser(prog="vlnce-export-scenes", description=__doc__.splitlines()[0])
    p.add_argument("--split", default="val_unseen", choices=sorted(SPLITS))
    p.add_argument("--episodes", type=int, default=None, help="first N episodes (default: all)")
    p.add_argument("--out", required=True, help="output folder (habitat's data/ layout inside)")
    p.add_argument(
        "--subdivide",
        type=int,
        default=0,
        help="split each triangle into 4**N (bigger meshes for benchmarks)",
    )
    p.add_argument(
        "--geometry",
        default="visual",
        choices=("visual", "plan"),
        help="visual: as drawn; plan: as the occupancy grid sees it (footprint boxes, no wall "
        "hangings or door jambs), to check that the mesh path reproduces the procedural one",
    )
    p.add_argument(
        "--no-navmesh",
        action="store_true",
        help="write no <scan>.navmesh.glb: the walkable grid is then built from the drawn .glb",
    )
    args = p.parse_args(argv)
    if args.subdivide < 0 or (args.episodes is not None and args.episodes < 1):
        p.error("--subdivide must be >= 0 and --episodes >= 1.")
    res = export(
        args.split, args.episodes, args.out, args.subdivide, args.geometry, not args.no_navmesh
    )
    print(f"wrote {res['count']} episodes in {res['houses']} houses")
    for k in ("episodes", "gt", "scenes_dir"):
        print(f"  {k:10s} {res[k]}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
