"""Write a generator version's frozen evaluation split files and MANIFEST.json (see vlnce_gym.episodes.benchmark).

    nice -n 10 python -m scripts.freeze_benchmark --version 3    (the benchmark, data/procedural-v3/, ~3 min)
    nice -n 10 python -m scripts.freeze_benchmark --version 2 --v1-hashes v1_hashes.json   (~10 min)

Run it only when a new generator version is released: the manifest is what the benchmark test
compares regenerated houses and episodes with. Version 2's manifest also holds the house hashes
and version 1's episode hashes; any other version's holds its own file checksums and episode
hashes only.
"""

from __future__ import annotations

import argparse
import gzip
import json
import sys
import time
from pathlib import Path


def write_deterministic(path, episodes) -> None:
    """R2R-VLNCE json.gz with rounded floats and a zero gzip timestamp (same bytes every run)."""
    from vlnce_gym.episodes.benchmark import rounded

    doc = {"episodes": [rounded(e.to_dict()) for e in episodes]}
    data = json.dumps(doc, separators=(",", ":")).encode("utf-8")
    path.parent.mkdir(parents=True, exist_ok=True)
    with open(path, "wb") as raw, gzip.GzipFile(fileobj=raw, mode="wb", mtime=0,
                                                filename="") as f:
        f.write(data)


def main(argv: list[str] | None = None) -> int:
    """Write the files and the manifest; exit code 0."""
    from vlnce_gym.episodes.benchmark import (
        FROZEN_VERSION,
        HASHES_VERSION,
        SHIPPED_SPLITS,
        SHIPPED_VERSIONS,
        episode_hash,
        file_sha256,
        frozen_split_path,
        house_hash,
        shipped_dir,
    )
    from vlnce_gym.episodes.splits import SPLITS, EpisodeSource
    from vlnce_gym.scene.house import generate_house

    p = argparse.ArgumentParser(prog="freeze_benchmark", description=__doc__.splitlines()[0])
    p.add_argument("--train-episodes", type=int, default=300,
                   help="train episodes whose hashes are stored (train ships no file)")
    p.add_argument("--v1-hashes", default=None,
                   help="JSON of v1 episode and house hashes computed by the v1 release's code "
                        "(kept as they are); without it v1 hashes come from this code")
    p.add_argument("--version", type=int, default=FROZEN_VERSION, choices=SHIPPED_VERSIONS,
                   help="generator version whose splits to write (3: the benchmark; 2: with house and v1 hashes)")
    args = p.parse_args(argv)
    version = args.version
    manifest_path = shipped_dir(version) / "MANIFEST.json"
    manifest: dict = {"generator_version": version, "hash": "sha256[:16] of key-sorted JSON, "
                      "floats rounded to 4 decimals", "files": {}, "episodes": {}, "houses": {}}
    t0 = time.time()
    if args.v1_hashes and version == HASHES_VERSION:
        reference = json.loads(Path(args.v1_hashes).read_text())
        manifest["houses"] = reference.pop("houses")
        manifest["episodes"].update(reference)
        manifest["v1_hashes_from"] = "the v1 release's code (commit 983b03b)"
    for split in SPLITS:
        src = EpisodeSource(split, version=version)
        n = len(src) if split in SHIPPED_SPLITS else min(len(src), args.train_episodes)
        episodes = [src[i] for i in range(n)]
        manifest["episodes"][f"{split}@v{version}"] = [episode_hash(e) for e in episodes]
        if split in SHIPPED_SPLITS:
            path = frozen_split_path(split, version)
            write_deterministic(path, episodes)
            manifest["files"][path.name] = {"sha256": file_sha256(path), "split": split,
                                            "episodes": len(episodes)}
        print(f"{split}@v{version}: {n} episodes ({time.time() - t0:.0f} s)", flush=True)
    if not args.v1_hashes and version == HASHES_VERSION:
        for split in SPLITS:
            src = EpisodeSource(split, version=1)
            manifest["episodes"][f"{split}@v1"] = [episode_hash(src[i]) for i in range(60)]
        seeds = sorted({s for spec in SPLITS.values() for s in spec.house_seeds})
        manifest["houses"] = {str(s): house_hash(generate_house(s)) for s in seeds}
    if version != HASHES_VERSION:
        del manifest["houses"]  # the houses are every version's: v2's manifest hashes them
    manifest_path.write_text(json.dumps(manifest, indent=0) + "\n")
    print(f"wrote {manifest_path} and {len(manifest['files'])} split files in {time.time() - t0:.0f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
