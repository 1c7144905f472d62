"""`vlnce-make-dataset`: write a split's episodes as R2R-VLNCE json.gz and print its statistics.

    vlnce-make-dataset --split val_unseen --out data/val_unseen.json.gz
"""

from __future__ import annotations

import argparse
import sys
from collections import Counter

import numpy as np
from tqdm import tqdm


def statistics(episodes) -> dict:
    """Episodes, houses, mean geodesic, mean words, rooms crossed."""
    geo = np.array([e.geodesic_distance for e in episodes])
    words = np.array([len(e.instruction_text.split()) for e in episodes])
    rooms = np.array([len(e.info.get("rooms", [])) for e in episodes])
    return {
        "episodes": len(episodes),
        "houses": len({e.scene_id for e in episodes}),
        "geodesic_mean": float(geo.mean()), "geodesic_min": float(geo.min()), "geodesic_max": float(geo.max()),
        "words_mean": float(words.mean()), "words_min": int(words.min()), "words_max": int(words.max()),
        "rooms_mean": float(rooms.mean()),
        "rooms_histogram": dict(sorted(Counter(rooms.tolist()).items())),
    }


def main(argv: list[str] | None = None) -> int:
    """Generate, write and summarise."""
    from vlnce_gym.episodes.instructions import VOCAB
    from vlnce_gym.episodes.language import CURRENT_VERSION, GENERATOR_VERSIONS
    from vlnce_gym.episodes.schema import write_episodes
    from vlnce_gym.episodes.splits import SPLITS, EpisodeSource

    p = argparse.ArgumentParser(prog="vlnce-make-dataset", description=__doc__.splitlines()[0])
    p.add_argument("--split", default="val_unseen", choices=sorted(SPLITS))
    p.add_argument("--out", required=True, help="output .json.gz path")
    p.add_argument("--episodes", type=int, default=None, help="first N episodes (default: all)")
    p.add_argument("--version", type=int, default=CURRENT_VERSION, choices=GENERATOR_VERSIONS,
                   help="instruction generator version (1: templates, 2: R2R-like English, 3: v2 with far more words)")
    args = p.parse_args(argv)
    source = EpisodeSource(args.split, version=args.version)
    n = min(args.episodes or len(source), len(source))
    episodes = [source[i] for i in tqdm(range(n), desc=args.split, unit="ep")]
    write_episodes(args.out, episodes, VOCAB if args.version == 1 else None)
    stats = statistics(episodes)
    print(f"wrote {args.out}")
    for k, v in stats.items():
        print(f"  {k:16s} {v:.2f}" if isinstance(v, float) else f"  {k:16s} {v}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
