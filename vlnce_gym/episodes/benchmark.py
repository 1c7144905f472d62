"""The frozen benchmark: shipped split files, their checksums, and episode / house hashes.

The benchmark is generator version 3 (:data:`FROZEN_VERSION`, what a bare split name means).
``data/procedural-v3/`` holds its evaluation splits as R2R-VLNCE json.gz files (floats rounded to
0.1 mm) with ``MANIFEST.json``: each file's SHA-256 and a short hash of every episode of every
split (train included). ``data/procedural-v2/`` holds version 2's files the same way; its
manifest (:data:`HASHES_VERSION`) also keeps the hashes of every house (the same under every
version) and of version 1's episodes. Tests regenerate a few houses and episodes and compare them
with these hashes, so a change to the scene or instruction generator cannot silently change the
benchmark.

    python -m scripts.freeze_benchmark --version 3   # rewrites v3's files and manifest (a new version!)
    python -m scripts.freeze_benchmark --version 2 --v1-hashes v1_hashes.json
"""

from __future__ import annotations

import hashlib
import json
from pathlib import Path

from vlnce_gym.episodes.language import CURRENT_VERSION
from vlnce_gym.episodes.schema import Episode, read_episodes
from vlnce_gym.scene.house import House

DATA_DIR = Path(__file__).parent / "data"
FROZEN_VERSION = CURRENT_VERSION  # the benchmark: what bare split names mean
HASHES_VERSION = 2  # its manifest also holds the house hashes and v1's episode hashes
SHIPPED_VERSIONS = (2, 3)  # generator versions whose evaluation splits ship as files
FROZEN_DIR = DATA_DIR / f"procedural-v{FROZEN_VERSION}"
MANIFEST = FROZEN_DIR / "MANIFEST.json"
SHIPPED_SPLITS = ("val_seen", "val_unseen", "test")
DECIMALS = 4


def rounded(value):
    """A JSON-safe copy with floats rounded to :data:`DECIMALS` (tuples become lists)."""
    if isinstance(value, float):
        return round(value, DECIMALS) + 0.0  # + 0.0 turns -0.0 into 0.0
    if isinstance(value, dict):
        return {str(k): rounded(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [rounded(v) for v in value]
    if hasattr(value, "item") and not isinstance(value, (str, bytes)):
        return rounded(value.item())  # numpy scalars
    return value


def digest(value) -> str:
    """16 hex digits of the SHA-256 of the rounded, key-sorted JSON of ``value``."""
    text = json.dumps(rounded(value), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()[:16]


def episode_hash(episode: Episode) -> str:
    """Hash of an episode: route, instruction, ids and info (see :func:`digest`)."""
    return digest(episode.to_dict())


def house_hash(house: House) -> str:
    """Hash of a house's geometry: rooms, doors and every placed piece (pose, size, colour)."""
    rooms = [[r.room_type, r.x0, r.y0, r.x1, r.y1, r.floor_color] for r in house.rooms]
    doors = [[list(d.rooms), list(d.center), d.axis, d.width] for d in house.layout.doors]
    objects = [[o.category, o.room_id, list(o.position), o.yaw, list(o.footprint), o.color_name,
                o.furniture.height, len(o.furniture.parts)] for o in house.objects]
    return digest({"rooms": rooms, "doors": doors, "objects": objects})


def file_sha256(path: str | Path) -> str:
    """SHA-256 of a file's bytes."""
    return hashlib.sha256(Path(path).read_bytes()).hexdigest()


def shipped_dir(version: int = FROZEN_VERSION) -> Path:
    """The folder of a generator version's shipped splits ('.../data/procedural-v3').

    Raises:
        ValueError: The version ships no split files.
    """
    if version not in SHIPPED_VERSIONS:
        raise ValueError(f"generator version {version!r} ships no split files; shipped: {SHIPPED_VERSIONS}.")
    return DATA_DIR / f"procedural-v{version}"


def load_manifest(version: int = FROZEN_VERSION) -> dict:
    """The manifest of the frozen benchmark (or of another shipped version's files).

    Raises:
        FileNotFoundError: The manifest is missing (regenerate with scripts/freeze_benchmark.py).
    """
    manifest = shipped_dir(version) / "MANIFEST.json"
    if not manifest.exists():
        raise FileNotFoundError(f"{manifest} is missing; write it with "
                                f"`python -m scripts.freeze_benchmark --version {version}`.")
    return json.loads(manifest.read_text())


def frozen_split_path(split: str, version: int = FROZEN_VERSION) -> Path:
    """The shipped json.gz file of an evaluation split ('val_unseen' -> .../val_unseen.json.gz)."""
    if split not in SHIPPED_SPLITS:
        raise ValueError(f"no shipped file for split {split!r}; shipped: {SHIPPED_SPLITS} "
                         "(train is generated on demand and checked by its hashes).")
    return shipped_dir(version) / f"{split}.json.gz"


def verify_frozen_split(split: str, version: int = FROZEN_VERSION) -> list[Episode]:
    """Read a shipped split after checking its SHA-256 against the manifest of its version.

    Raises:
        ValueError: The file's checksum differs from the manifest's (the file was changed).
    """
    path = frozen_split_path(split, version)
    expected = load_manifest(version)["files"][path.name]["sha256"]
    got = file_sha256(path)
    if got != expected:
        raise ValueError(f"{path} has SHA-256 {got[:12]}..., the manifest says {expected[:12]}...; "
                         "the frozen file was changed: restore it from the repository.")
    return read_episodes(path)
