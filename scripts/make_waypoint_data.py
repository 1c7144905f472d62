"""Render depth panoramas at sampled free poses and save ground-truth waypoint targets.

One ``.npz`` shard per house under ``--out`` (an interrupted run resumes: finished houses are
skipped). Each shard holds ``depth`` (N, 12, S, S) float16 metres (rendered at ``--render`` px,
area-downsampled to ``--size``), ``runs`` (N, 120) free runs, ``peaks`` (N, 12, 3) oracle peaks
(heading bin, distance bin, score), ``poses`` (N, 3) and ``seed``.

Example::

    nice -n 10 .venv/bin/python -m scripts.make_waypoint_data --split train --poses 80 \
        --out runs/waypoint_data/train
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np
from tqdm import tqdm

from vlnce_gym.episodes.splits import get_split
from vlnce_gym.scene.house import generate_house
from vlnce_gym.waypoints.base import WaypointQuery
from vlnce_gym.waypoints.model import downsample_depth
from vlnce_gym.waypoints.oracle import OracleWaypointPredictor
from vlnce_gym.waypoints.targets import MAX_PEAKS, free_runs, ground_truth_peaks, sample_poses

# The previous house's rig (and its scene) stays alive while the next is built, so SAPIEN keeps
# its shared render resources (re-creating them cost ~10 s on lavapipe until the rig supplied
# the BRDF table SAPIEN used to compute).
_ALIVE: list = []


def make_shard(seed: int, n: int, render_px: int, size: int, salt: int) -> dict[str, np.ndarray]:
    """Render and label ``n`` poses in house ``seed``."""
    from vlnce_gym.sensors.panorama import depth_rig

    house = generate_house(seed)
    rng = np.random.default_rng([seed, salt])
    poses = sample_poses(house, n, rng)
    rig = depth_rig(house, render_px)
    _ALIVE[:] = [rig]
    grid, oracle = house.grid(0.18), OracleWaypointPredictor()
    depth = np.zeros((n, 12, size, size), dtype=np.float16)
    runs = np.zeros((n, 120), dtype=np.float32)
    peaks = np.zeros((n, MAX_PEAKS, 3), dtype=np.float32)
    for k, pose in enumerate(poses):
        d = rig.capture(pose)["depth"]
        depth[k] = downsample_depth(d[None], size)[0].numpy().astype(np.float16)
        q = WaypointQuery(pose, grid, house.layout, d)
        runs[k] = free_runs(q)
        peaks[k] = ground_truth_peaks(q, MAX_PEAKS, oracle)
    return {
        "depth": depth,
        "runs": runs,
        "peaks": peaks,
        "poses": poses.astype(np.float32),
        "seed": np.array(seed),
    }


def main(argv: list[str] | None = None) -> None:
    """CLI entry point."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument(
        "--split", default="train", help="split whose houses to use (train, val_unseen, ...)"
    )
    p.add_argument("--houses", type=int, default=0, help="use only the first N houses (0 = all)")
    p.add_argument("--poses", type=int, default=80, help="poses per house")
    p.add_argument("--render", type=int, default=64, help="render resolution (px per view)")
    p.add_argument("--size", type=int, default=32, help="stored depth resolution (px per view)")
    p.add_argument("--salt", type=int, default=7, help="pose sampling salt")
    p.add_argument("--out", default="runs/waypoint_data/train")
    args = p.parse_args(argv)
    if args.render % args.size:
        raise SystemExit(f"--render ({args.render}) must be a multiple of --size ({args.size}).")
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    seeds = get_split(args.split).house_seeds
    seeds = seeds[: args.houses] if args.houses else seeds
    t0 = time.time()
    for seed in tqdm(seeds, desc=f"houses ({args.split})"):
        path = out / f"house_{seed:05d}.npz"
        if path.exists():
            continue
        shard = make_shard(seed, args.poses, args.render, args.size, args.salt)
        tmp = path.with_suffix(".tmp.npz")
        np.savez_compressed(tmp, **shard)
        tmp.rename(path)
    print(f"done: {len(seeds)} houses in {out} ({time.time() - t0:.0f} s)")


if __name__ == "__main__":
    main()
