"""Tests of dataset splits and EpisodeSource (vlnce_gym.episodes.splits)."""

from __future__ import annotations

import pytest

from vlnce_gym.episodes.schema import read_episodes, write_episodes
from vlnce_gym.episodes.splits import SPLITS, EpisodeSource, HouseCache, get_split
from vlnce_gym.scene.house import seed_from_scene_id


def test_split_names() -> None:
    """The four R2R splits exist."""
    assert set(SPLITS) == {"train", "val_seen", "val_unseen", "test"}


def test_unseen_houses_disjoint_from_train() -> None:
    """val_unseen and test houses never appear in train, nor in each other."""
    train = set(SPLITS["train"].house_seeds)
    unseen = set(SPLITS["val_unseen"].house_seeds)
    test = set(SPLITS["test"].house_seeds)
    assert unseen and test
    assert not train & unseen and not train & test and not unseen & test


def test_val_seen_uses_train_houses() -> None:
    """val_seen houses are all train houses but its episodes differ from train's."""
    assert set(SPLITS["val_seen"].house_seeds) <= set(SPLITS["train"].house_seeds)
    assert SPLITS["val_seen"].salt != SPLITS["train"].salt
    seen, train = EpisodeSource("val_seen")[0], EpisodeSource("train")[0]
    assert seen.scene_id == train.scene_id
    assert seen.start_position != train.start_position


def test_episode_houses_follow_interleaving() -> None:
    """Episode i of val_unseen lives in house seeds[i % H] (H = 11 houses)."""
    src = EpisodeSource("val_unseen")
    seeds = SPLITS["val_unseen"].house_seeds
    for i in (0, 1, 10, 11, 25):
        assert seed_from_scene_id(src[i].scene_id) == seeds[i % len(seeds)]
        assert src[i].episode_id == i


def test_unseen_episodes_use_unseen_houses() -> None:
    """Episodes of val_unseen and test name houses of their own split, none of train's."""
    train = set(SPLITS["train"].house_seeds)
    for name in ("val_unseen", "test"):
        src = EpisodeSource(name)
        for i in range(0, 40, 7):
            seed = seed_from_scene_id(src[i].scene_id)
            assert seed in SPLITS[name].house_seeds and seed not in train


def test_lengths() -> None:
    """A split holds houses x episodes_per_house episodes (val_unseen: 11 x 30 = 330)."""
    assert len(EpisodeSource("val_unseen")) == 330
    for name, spec in SPLITS.items():
        expected = len(spec.house_seeds) * spec.episodes_per_house
        assert len(EpisodeSource(name)) == spec.num_episodes == expected


def test_unknown_split_lists_splits() -> None:
    """An unknown split name raises ValueError listing every valid split."""
    for call in (lambda: get_split("validation"), lambda: EpisodeSource("validation")):
        with pytest.raises(ValueError) as err:
            call()
        msg = str(err.value)
        assert "validation" in msg
        assert all(name in msg for name in SPLITS)


def test_index_out_of_range() -> None:
    """Indices below 0 or at/after len raise IndexError."""
    src = EpisodeSource("val_unseen")
    for bad in (-1, len(src), len(src) + 5):
        with pytest.raises(IndexError):
            src[bad]


def test_cache_returns_same_episode_object() -> None:
    """Reading an index twice returns the cached episode."""
    src = EpisodeSource("val_unseen")
    assert src[3] is src[3]


def test_dataset_path_reads_file(tmp_path) -> None:
    """EpisodeSource(dataset_path=...) serves the episodes of a file written by write_episodes."""
    gen = EpisodeSource("val_unseen")
    eps = [gen[i] for i in range(3)]
    path = tmp_path / "val_unseen.json.gz"
    write_episodes(path, eps)
    src = EpisodeSource(dataset_path=path)
    assert len(src) == 3
    for i in range(3):
        got, want = src[i].to_dict(), eps[i].to_dict()
        assert got.pop("start_rotation") == pytest.approx(want.pop("start_rotation"), abs=1e-12)
        got["instruction"]["instruction_tokens"] = [t for t in got["instruction"]["instruction_tokens"] if t]
        assert got == want
    assert read_episodes(path)[1].instruction_text == eps[1].instruction_text
    assert src.house_of(src[2]).seed == seed_from_scene_id(eps[2].scene_id)
    with pytest.raises(IndexError):
        src[3]


def test_dataset_path_empty_file(tmp_path) -> None:
    """An episode file with no episodes raises ValueError naming it."""
    path = tmp_path / "empty.json.gz"
    write_episodes(path, [])
    with pytest.raises(ValueError, match="empty.json.gz"):
        EpisodeSource(dataset_path=path)


def test_dataset_path_missing_file(tmp_path) -> None:
    """A missing episode file raises FileNotFoundError."""
    with pytest.raises(FileNotFoundError):
        EpisodeSource(dataset_path=tmp_path / "missing.json.gz")


def test_house_cache_evicts_least_recent() -> None:
    """HouseCache keeps at most `size` houses and evicts the least recently used one."""
    cache = HouseCache(size=2)
    a = cache.get(3)
    assert cache.get(3) is a and a.seed == 3
    b = cache.get(4)
    cache.get(3)  # 3 is now the most recent, so 4 is evicted next
    cache.get(5)
    assert cache.get(3) is a
    b2 = cache.get(4)
    assert b2 is not b and b2.seed == 4


def test_split_names_carry_the_generator_version() -> None:
    """'val_unseen@v1' is version 1, a bare name the current one (3, the benchmark); unknown versions are refused."""
    from vlnce_gym.episodes.splits import parse_split

    assert parse_split("val_unseen@v1") == ("val_unseen", 1)
    assert parse_split("val_unseen") == ("val_unseen", 3) == parse_split("val_unseen@v3")
    assert parse_split("val_unseen@v2") == ("val_unseen", 2)
    assert get_split("test@v1") is SPLITS["test"]
    for bad in ("val_unseen@v4", "val_unseen@latest"):
        with pytest.raises(ValueError, match="val_unseen@v1"):
            EpisodeSource(bad)
    assert EpisodeSource("val_unseen@v1")[0].scene_id == "procedural/house_10000"
    assert EpisodeSource("val_unseen")[0].scene_id == "procedural-v3/house_10000"
    assert EpisodeSource("val_unseen@v2")[0].scene_id == "procedural-v2/house_10000"


def test_scene_ids_of_every_version_find_the_same_house() -> None:
    """v1 and v2 scene ids name one house; an unknown version or a foreign id is refused clearly."""
    from vlnce_gym.scene.house import parse_scene_id, scene_id_for

    src = EpisodeSource("val_unseen")
    v1, v2 = EpisodeSource("val_unseen@v1")[0], src[0]
    assert src.house_of(v1) is src.house_of(v2)
    assert parse_scene_id("procedural-v2/house_00042") == (2, 42) == parse_scene_id(scene_id_for(42, 2))
    assert parse_scene_id("procedural/house_00042") == (1, 42)
    v2.scene_id = "procedural-v7/house_10000"
    with pytest.raises(ValueError, match="version 7"):
        src.house_of(v2)
    for bad in ("mp3d/abc/abc.glb", "procedural-v1/house_00001", "procedural/house_x"):
        with pytest.raises(ValueError, match="not a procedural house"):
            parse_scene_id(bad)
