"""Render one episode with an agent: the start panorama strip and the top-down map at the end.

    python -m scripts.render_episode --episode 0 --agent oracle --out runs/demo
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import numpy as np


def panorama_strip(rgb: np.ndarray, candidates: np.ndarray | None = None) -> np.ndarray:
    """Views side by side, left-most = behind-left ... so the front view sits in the middle.

    Views are ordered counter-clockwise; for reading left-to-right like a person turning right,
    the strip shows views in clockwise order with the front view centred. Candidate headings are
    marked with orange ticks under the strip.
    """
    v, h, w, _ = rgb.shape
    order = [(-(k - v // 2)) % v for k in range(v)]  # relative headings +180 .. -150 degrees
    strip = np.concatenate([rgb[j] for j in order], axis=1)
    bar = np.full((max(6, h // 8), strip.shape[1], 3), 255, np.uint8)
    if candidates is not None:
        for heading, _, valid in candidates:
            if valid > 0.5:
                # heading +pi at the left edge, -pi at the right edge
                x = int(((np.pi - heading) / (2 * np.pi) - 0.5 / v) % 1.0 * strip.shape[1])
                bar[:, max(0, x - 2):x + 3] = (230, 140, 0)
    return np.concatenate([strip, bar], axis=0)


def main(argv: list[str] | None = None) -> int:
    """Run the episode and write panorama.png and topdown.png."""
    import gymnasium as gym
    import imageio.v3 as iio

    import vlnce_gym  # noqa: F401
    from agents.base import make_agent
    from agents.runner import run_episode

    p = argparse.ArgumentParser()
    p.add_argument("--split", default="val_unseen")
    p.add_argument("--episode", type=int, default=0)
    p.add_argument("--agent", default="oracle")
    p.add_argument("--resolution", type=int, default=224)
    p.add_argument("--out", default="runs/demo")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    env = gym.make("VLNCE-Waypoint-v0", split=args.split, render_mode="rgb_array",
                   sensor={"width": args.resolution, "height": args.resolution})
    obs, info = env.reset(options={"episode_index": args.episode})
    iio.imwrite(out / "panorama.png", panorama_strip(obs["rgb"], obs["candidates"]))
    record = run_episode(env, make_agent(args.agent), args.episode)
    iio.imwrite(out / "topdown.png", env.render())
    print(f"instruction: {info['instruction']}")
    print(f"{args.agent}: SR={record['sr']:.0f} NE={record['ne']:.2f} m SPL={record['spl']:.2f}; "
          f"wrote {out / 'panorama.png'} and {out / 'topdown.png'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
