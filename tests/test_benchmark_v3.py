"""Tests of the benchmark, generator v3's shipped split files (data/procedural-v3/): checksums, hashes, v2's routes."""

from __future__ import annotations

import pytest

from vlnce_gym.episodes import benchmark
from vlnce_gym.episodes.splits import EpisodeSource


@pytest.fixture(scope="module")
def manifest() -> dict:
    """The v3 manifest."""
    return benchmark.load_manifest(3)


def test_v3_files_match_their_own_checksums(manifest) -> None:
    """Each v3 file has its manifest's SHA-256, count and hashes; v2's manifest is a different file."""
    from vlnce_gym.episodes.language import CURRENT_VERSION

    assert manifest["generator_version"] == 3 and "houses" not in manifest
    assert benchmark.FROZEN_VERSION == CURRENT_VERSION == 3  # bare split names are the benchmark
    assert benchmark.load_manifest() == manifest and EpisodeSource("val_unseen").version == 3
    for split in benchmark.SHIPPED_SPLITS:
        path = benchmark.frozen_split_path(split, 3)
        assert path.parent.name == "procedural-v3" and path.stat().st_size < 2_000_000
        episodes = benchmark.verify_frozen_split(split, 3)
        assert len(episodes) == manifest["files"][path.name]["episodes"] == len(EpisodeSource(split))
        assert [benchmark.episode_hash(e) for e in episodes] == manifest["episodes"][f"{split}@v3"]
        assert all(e.scene_id.startswith("procedural-v3/house_") for e in episodes)
        assert manifest["files"][path.name]["sha256"] != benchmark.load_manifest(2)["files"][path.name]["sha256"]


@pytest.mark.parametrize("split, indices", [("val_unseen@v3", (0, 329)), ("test@v3", (7,)),
                                            ("train@v3", (0, 299))])
def test_regenerated_v3_episodes_match_stored_hashes(manifest, split, indices) -> None:
    """v3 episodes regenerate to their stored hashes."""
    src = EpisodeSource(split)
    for i in indices:
        assert benchmark.episode_hash(src[i]) == manifest["episodes"][split][i], (split, i)


def test_v3_files_hold_v2_routes() -> None:
    """The shipped v3 val_unseen file has v2's starts, goals and paths, in other words."""
    v2 = benchmark.verify_frozen_split("val_unseen", 2)
    v3 = benchmark.verify_frozen_split("val_unseen")
    assert [(e.start_position, e.goals, e.reference_path) for e in v2] == \
        [(e.start_position, e.goals, e.reference_path) for e in v3]
    assert sum(a.instruction_text != b.instruction_text for a, b in zip(v2, v3)) == len(v2)


def test_unshipped_version_is_refused() -> None:
    """Version 1 ships no files; the error names the shipped versions."""
    with pytest.raises(ValueError, match=r"\(2, 3\)"):
        benchmark.frozen_split_path("val_unseen", 1)
