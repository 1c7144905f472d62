"""Tests of generator v2's shipped files (data/procedural-v2/): checksums, house and v1/v2 hashes.

The benchmark itself (v3, what bare split names mean) is tested in test_benchmark_v3.py.
"""

from __future__ import annotations

import shutil

import pytest

from vlnce_gym.episodes import benchmark
from vlnce_gym.episodes.splits import EpisodeSource
from vlnce_gym.scene.house import generate_house


@pytest.fixture(scope="module")
def manifest() -> dict:
    """The v2 manifest (it also holds the house hashes and v1's episode hashes)."""
    return benchmark.load_manifest(benchmark.HASHES_VERSION)


def test_shipped_files_match_their_checksums(manifest) -> None:
    """Each shipped v2 split file has the manifest's SHA-256, episode count and episode hashes."""
    assert manifest["generator_version"] == benchmark.HASHES_VERSION == 2
    assert sorted(f["split"] for f in manifest["files"].values()) == sorted(benchmark.SHIPPED_SPLITS)
    for split in benchmark.SHIPPED_SPLITS:
        path = benchmark.frozen_split_path(split, 2)
        assert path.parent.name == "procedural-v2" and path.stat().st_size < 2_000_000
        episodes = benchmark.verify_frozen_split(split, 2)
        assert len(episodes) == manifest["files"][path.name]["episodes"] == len(EpisodeSource(f"{split}@v2"))
        assert [benchmark.episode_hash(e) for e in episodes] == manifest["episodes"][f"{split}@v2"]
        assert all(e.scene_id.startswith("procedural-v2/house_") for e in episodes)


def test_regenerated_houses_match_stored_hashes(manifest) -> None:
    """Three houses (train, val_unseen, test) regenerate to the stored geometry hashes."""
    for seed in (0, 10_000, 20_017):
        assert benchmark.house_hash(generate_house(seed)) == manifest["houses"][str(seed)]


@pytest.mark.parametrize("split, indices", [
    ("val_unseen@v2", (0, 13, 329)), ("test@v2", (0, 200)), ("train@v2", (0, 299)),
    ("val_unseen@v1", (0, 59)), ("test@v1", (3,)), ("train@v1", (0,)),
])
def test_regenerated_episodes_match_stored_hashes(manifest, split, indices) -> None:
    """Episodes regenerate to their stored hashes; the v1 ones were hashed by the v1 release's code."""
    src = EpisodeSource(split)
    for i in indices:
        assert benchmark.episode_hash(src[i]) == manifest["episodes"][split][i], (split, i)


def test_changed_file_is_refused(tmp_path, monkeypatch) -> None:
    """A shipped file whose bytes changed fails verification with a sentence saying so."""
    copy = tmp_path / "val_unseen.json.gz"
    shutil.copy(benchmark.frozen_split_path("val_unseen"), copy)
    copy.write_bytes(copy.read_bytes()[:-8] + b"\0" * 8)
    monkeypatch.setattr(benchmark, "frozen_split_path", lambda split, version: copy)
    with pytest.raises(ValueError, match="frozen file was changed"):
        benchmark.verify_frozen_split("val_unseen")


def test_digest_rounding_and_unknown_split() -> None:
    """Digests ignore float noise below 0.1 mm and -0.0; train ships no file."""
    assert benchmark.digest({"a": [1.00000001, -0.0]}) == benchmark.digest({"a": [1.0, 0.0]})
    assert benchmark.digest({"a": 1.0}) != benchmark.digest({"a": 1.001})
    with pytest.raises(ValueError, match="train"):
        benchmark.frozen_split_path("train")
