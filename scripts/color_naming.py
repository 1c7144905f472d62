"""How well does Cog-GA's describer name colours in rendered views? And a palette fitted to renders.

    python -m scripts.color_naming --split val_unseen --houses 10 --poses 6            # accuracy
    python -m scripts.color_naming --fit --split train --houses 30 --poses 6          # fit + write

Every floor region (one room's floor seen in one view) and every furniture region (one piece seen
in one view, at least ``--min-pixels`` pixels) of panoramas from sampled free poses is labelled
with the house's own colour word: each pixel is placed in the world from its depth and the
view's heading, then matched to the room it lies in (floor) or the nearest piece of its semantic
category (furniture). The describer's namer then names the region's mean colour, and accuracy is
the share it gets right, with the palette of material colours (what the scene asks SAPIEN to
draw) and, when fitted, with a palette of mean rendered colours per word learned on the train
split (what the renderer actually draws under the house's lights). ``--fit`` writes that palette
to agents/cog_ga/data/rendered_colors.json, which the describer then uses.
"""

from __future__ import annotations

import argparse
import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

PALETTE_PATH = Path(__file__).resolve().parents[1] / "agents" / "cog_ga" / "data" / "rendered_colors.json"


def pixel_world_xy(depth: np.ndarray, pose: np.ndarray, view_yaw: float, hfov_deg: float) -> np.ndarray:
    """(H, W, 2) world x, y of each pixel of one view from its forward depth (metres)."""
    h, w = depth.shape
    tan = np.tan(np.deg2rad(hfov_deg) / 2)
    right = ((np.arange(w) + 0.5) / w * 2 - 1) * tan            # x / depth, + to the right
    fwd = np.array([np.cos(view_yaw), np.sin(view_yaw)])
    rgt = np.array([np.sin(view_yaw), -np.cos(view_yaw)])
    d = depth[..., None]
    return pose[:2] + d * fwd + (d * right[None, :, None]) * rgt


def labelled_regions(house, obs: dict, pose: np.ndarray, hfov_deg: float = 90.0,
                     min_pixels: int = 20) -> list[tuple[str, str, np.ndarray]]:
    """(kind, true colour word, mean sRGB in [0, 1]) for each floor and furniture region."""
    from vlnce_gym.scene.objects import CATEGORIES

    floor_id = CATEGORIES.index("floor")
    by_cat: dict[str, list] = defaultdict(list)
    for o in house.objects:
        by_cat[o.category].append(o)
    views = obs["rgb"].shape[0]
    out = []
    for j in range(views):
        depth, sem = obs["depth"][j, ..., 0], obs["semantic"][j]
        rgb = obs["rgb"][j].astype(np.float64) / 255.0
        xy = pixel_world_xy(depth, pose, float(pose[2]) + 2 * np.pi * j / views, hfov_deg)
        hit = depth > 0
        groups: dict[tuple, list] = defaultdict(list)
        ys, xs = np.nonzero(hit & (sem == floor_id))
        px, py = xy[ys, xs, 0], xy[ys, xs, 1]
        free = np.ones(len(ys), dtype=bool)
        for room in house.layout.rooms:  # the first room holding a point, as layout.room_at
            inside = free & (room.x0 <= px) & (px <= room.x1) & (room.y0 <= py) & (py <= room.y1)
            free &= ~inside
            groups[("floor", room.room_id, room.floor_color)] += list(rgb[ys[inside], xs[inside]])
        for cid in np.unique(sem[hit]):
            name = CATEGORIES[int(cid)] if 0 <= cid < len(CATEGORIES) else ""
            if name not in by_cat or name == "door":
                continue
            ys, xs = np.nonzero(hit & (sem == cid))
            pieces = by_cat[name]
            centres = np.array([p.position for p in pieces])
            nearest = np.argmin(np.linalg.norm(xy[ys, xs][:, None] - centres[None], axis=-1), axis=1)
            for k in np.unique(nearest):
                sel = nearest == k
                piece = pieces[int(k)]
                groups[("object", piece.object_id, piece.furniture.color_name)] += list(rgb[ys[sel], xs[sel]])
        for (kind, _, word), pix in groups.items():
            if len(pix) >= min_pixels:
                out.append((kind, word, np.mean(pix, axis=0)))
    return out


def collect(split: str, houses: int, poses: int, resolution: int, seed: int = 0,
            progress: bool = True) -> list[tuple[str, str, np.ndarray]]:
    """Regions from ``poses`` sampled poses in each of the split's first ``houses`` houses."""
    import gymnasium as gym
    from tqdm import tqdm

    import vlnce_gym  # noqa: F401
    from vlnce_gym.waypoints.targets import sample_poses

    env = gym.make("VLNCE-Waypoint-v0", split=split,
                   sensor={"width": resolution, "height": resolution}).unwrapped
    n_houses = len(env.episodes.spec.house_seeds)
    if houses > n_houses:
        raise ValueError(f"split {split!r} has {n_houses} houses; --houses {houses} is too many.")
    regions = []
    for h in tqdm(range(houses), desc=f"{split} houses", disable=not progress):
        env.reset(options={"episode_index": h})
        for pose in sample_poses(env.house, poses, np.random.default_rng([seed, h])):
            regions += labelled_regions(env.house, env._rig.capture(pose), pose,
                                        env.config.sensor.hfov)
    env.close()
    return regions


def fit_palette(regions) -> dict[str, dict[str, list[float]]]:
    """Mean rendered colour per (kind, word): {"floor": {word: rgb}, "object": {word: rgb}}."""
    acc: dict[str, dict[str, list]] = {"floor": defaultdict(list), "object": defaultdict(list)}
    for kind, word, rgb in regions:
        acc[kind][word].append(rgb)
    return {kind: {w: [round(float(v), 4) for v in np.mean(c, axis=0)] for w, c in sorted(d.items())}
            for kind, d in acc.items()}


def accuracy(regions, palettes: dict[str, dict]) -> dict[str, float]:
    """Share of regions the describer's namer names right with the given palette per kind."""
    from agents.cog_ga.describer import nearest_color

    right, total = defaultdict(int), defaultdict(int)
    for kind, word, rgb in regions:
        if word not in palettes[kind]:
            continue
        total[kind] += 1
        right[kind] += nearest_color(rgb, palettes[kind]) == word
    return {k: right[k] / total[k] for k in total} | {f"{k}_regions": total[k] for k in total}


def main(argv: list[str] | None = None) -> int:
    """Measure naming accuracy; with --fit, learn the rendered palette first and write it."""
    from vlnce_gym.scene.layout import FLOOR_COLORS
    from vlnce_gym.scene.objects import COLOR_NAMES

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--split", default="val_unseen")
    p.add_argument("--houses", type=int, default=10)
    p.add_argument("--poses", type=int, default=6, help="sampled poses per house")
    p.add_argument("--resolution", type=int, default=96)
    p.add_argument("--fit", action="store_true", help="fit the rendered palette on --split and write it")
    p.add_argument("--palette", default=str(PALETTE_PATH))
    p.add_argument("--quiet", action="store_true")
    args = p.parse_args(argv)
    try:
        regions = collect(args.split, args.houses, args.poses, args.resolution, progress=not args.quiet)
    except ValueError as err:
        print(f"color_naming: {err}", file=sys.stderr)
        return 2
    material = {"floor": FLOOR_COLORS, "object": COLOR_NAMES}
    report = {"split": args.split, "houses": args.houses, "poses_per_house": args.poses,
              "resolution": args.resolution, "material_palette": accuracy(regions, material)}
    path = Path(args.palette)
    if args.fit:
        fitted = fit_palette(regions)
        meta = {k: report[k] for k in ("split", "houses", "poses_per_house", "resolution")}
        lines = [f' "fitted_on": {json.dumps(meta)}'] + [
            f' "{kind}": {{\n' + ",\n".join(f'  "{w}": {json.dumps(v)}' for w, v in fitted[kind].items()) + "\n }"
            for kind in ("floor", "object")]
        path.write_text("{\n" + ",\n".join(lines) + "\n}\n")
        report["wrote"] = str(path)
    if path.exists():
        from agents.cog_ga.describer import color_palettes

        floor, obj = color_palettes(str(path))
        report["rendered_palette"] = accuracy(regions, {"floor": floor, "object": obj})
    print(json.dumps(report, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
