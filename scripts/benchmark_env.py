"""Env benchmark: raw renderer views/s vs env steps/s on one house, and reset times.

    python scripts/benchmark_env.py --resolution 224 --steps 40
    LP_NUM_THREADS=1 python scripts/benchmark_env.py --resolution 224   # lavapipe on one thread

Prints medians over repeats and the ratio (env steps/s x views) / (raw views/s): near 1 means
everything except rendering (waypoints, actuator, bookkeeping) costs little; also the first
reset (process start-up: device, first scene, first render) and later resets.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time

import numpy as np


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and print a JSON summary."""
    import gymnasium as gym

    import vlnce_gym  # noqa: F401

    p = argparse.ArgumentParser()
    p.add_argument("--resolution", type=int, default=224)
    p.add_argument("--steps", type=int, default=30)
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--shader", default="raster")
    args = p.parse_args(argv)

    env = gym.make("VLNCE-Waypoint-v0", split="val_unseen", max_steps=10_000,
                   sensor={"width": args.resolution, "height": args.resolution, "shader": args.shader})
    raw = env.unwrapped
    houses = len(raw.episodes.spec.house_seeds)
    t = time.perf_counter()
    env.reset(options={"episode_index": 0})  # render device, house 0, first render
    first_reset = time.perf_counter() - t
    rig, pose = raw._rig, raw.pose.copy()
    views = len(rig.cameras)

    raw_rates, env_rates = [], []
    for _ in range(args.repeats):
        t = time.perf_counter()
        for k in range(args.steps):
            rig.capture(pose + np.array([0.0, 0.0, 0.1 * k]))
        raw_rates.append(args.steps * views / (time.perf_counter() - t))
        obs, _ = env.reset(options={"episode_index": 0})
        t = time.perf_counter()
        n = 0
        rng = np.random.default_rng(0)
        while n < args.steps:
            valid = np.flatnonzero(obs["action_mask"][1:]) + 1
            obs, _, term, trunc, _ = env.step(int(rng.choice(valid)) if len(valid) else 0)
            n += 1
            if term or trunc:
                obs, _ = env.reset(options={"episode_index": 0})
        env_rates.append(n / (time.perf_counter() - t))

    same, new = [], []
    for k in range(1, args.repeats + 2):
        t = time.perf_counter()
        env.reset(options={"episode_index": k * houses})  # house 0 again
        same.append(time.perf_counter() - t)
        t = time.perf_counter()
        env.reset(options={"episode_index": k})  # another house: scene rebuilt
        new.append(time.perf_counter() - t)
        env.reset(options={"episode_index": 0})
    raw_v, env_s = statistics.median(raw_rates), statistics.median(env_rates)
    out = {
        "resolution": args.resolution, "shader": raw._rig.shader, "views_per_panorama": views,
        "shapes_in_house": raw._built.num_shapes,
        "lavapipe_threads": os.environ.get("LP_NUM_THREADS", "default (one per core)"),
        "first_reset_s": round(first_reset, 3),
        "panorama_ms": round(1000 * views / raw_v, 1),
        "raw_views_per_s": round(raw_v, 1), "env_steps_per_s": round(env_s, 2),
        "ratio_env_views_over_raw": round(env_s * views / raw_v, 3),
        "reset_same_house_s": round(statistics.median(same), 3),
        "reset_new_house_s": round(statistics.median(new), 3),
    }
    print(json.dumps(out, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
