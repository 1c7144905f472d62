"""Dataset splits over procedural houses, R2R style (unseen splits use houses never trained on).

Episode ``i`` of a split lives in house ``seeds[i % H]`` (episodes interleave across houses, so
any prefix of a split covers many houses) and is generated from the seeded tuple
(split salt, house seed, i // H): the same split and index always give the same episode.

A split name may carry the instruction generator version, ``"val_unseen@v1"`` or
``"val_unseen@v2"``; a bare name (``"val_unseen"``) means the current version, the benchmark (3).
Versions share houses and routes and differ in instructions and in the version written into scene
ids (``procedural-v3/house_N``).
"""

from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from vlnce_gym.episodes.language import CURRENT_VERSION, GENERATOR_VERSIONS
from vlnce_gym.episodes.sampler import sample_episode
from vlnce_gym.episodes.r2r import R2RDataset, read_dataset, warn_without_gt
from vlnce_gym.episodes.schema import Episode
from vlnce_gym.scene.house import House, generate_house, parse_scene_id


@dataclass(frozen=True)
class SplitSpec:
    """Which houses a split uses and how many episodes it holds per house."""

    name: str
    house_seeds: tuple[int, ...]
    episodes_per_house: int
    salt: int

    @property
    def num_episodes(self) -> int:
        """Episodes in the split."""
        return len(self.house_seeds) * self.episodes_per_house


SPLITS: dict[str, SplitSpec] = {
    "train": SplitSpec("train", tuple(range(0, 60)), 50, 11),
    "val_seen": SplitSpec("val_seen", tuple(range(0, 60)), 4, 12),
    "val_unseen": SplitSpec("val_unseen", tuple(range(10_000, 10_011)), 30, 13),
    "test": SplitSpec("test", tuple(range(20_000, 20_018)), 20, 14),
}


# Splits shipped as episode files in package data (the hand-written split: docs/human_split.md).
_HUMAN_DIR = Path(__file__).resolve().parents[1] / "data" / "human"
FILE_SPLITS: dict[str, Path] = {name: _HUMAN_DIR / f"{name}.json.gz" for name in (
    "val_unseen_human", "val_unseen_human_generated", "test_human", "test_human_generated")}


def parse_split(name: str) -> tuple[str, int]:
    """('val_unseen', 1) for 'val_unseen@v1'; a bare name gets the current generator version."""
    base, _, tag = str(name).partition("@")
    if not tag:
        return base, CURRENT_VERSION
    version = int(tag[1:]) if tag[:1] == "v" and tag[1:].isdigit() else None
    if version not in GENERATOR_VERSIONS:
        raise ValueError(f"split {name!r} names an unknown generator version {tag!r}; use "
                         f"{', '.join(f'{base}@v{v}' for v in GENERATOR_VERSIONS)} or {base!r}.")
    return base, version


def get_split(name: str) -> SplitSpec:
    """The spec of a named split (a version tag such as '@v1' is allowed), with a clear error."""
    name = parse_split(name)[0]
    if name not in SPLITS:
        names = sorted(SPLITS) + sorted(FILE_SPLITS)
        raise ValueError(f"unknown split {name!r}; choose one of {names} "
                         "or pass dataset_path= to load an episode file.")
    return SPLITS[name]


class HouseCache:
    """Keeps the few most recently used houses (generation costs ~0.1 s each)."""

    def __init__(self, size: int = 4) -> None:
        """Hold up to ``size`` houses."""
        self.size = size
        self._houses: OrderedDict[int, House] = OrderedDict()

    def get(self, seed: int) -> House:
        """The house of a seed, generated once."""
        if seed in self._houses:
            self._houses.move_to_end(seed)
        else:
            self._houses[seed] = generate_house(seed)
            if len(self._houses) > self.size:
                self._houses.popitem(last=False)
        return self._houses[seed]


class EpisodeSource:
    """Episodes of a split (generated on demand) or of an episode file."""

    def __init__(self, split: str = "val_unseen", dataset_path: str | Path | None = None,
                 agent_radius: float = 0.18, houses: HouseCache | None = None,
                 version: int | None = None) -> None:
        """Open a procedural split, or an R2R-VLNCE json.gz file when ``dataset_path`` is set.

        ``version`` (1, 2 or 3) overrides the generator version of the split name.
        """
        self.split = split
        self.version = parse_split(split)[1] if version is None else int(version)
        if self.version not in GENERATOR_VERSIONS:
            raise ValueError(f"unknown generator version {version!r}; choose one of {GENERATOR_VERSIONS}.")
        self.agent_radius = agent_radius
        self.houses = houses or HouseCache()
        self._cache: dict[int, Episode] = {}
        self._file: list[Episode] | None = None
        self.dataset: R2RDataset | None = None
        self._warned_gt = False
        if dataset_path is None and split in FILE_SPLITS:
            dataset_path = FILE_SPLITS[split]
        if dataset_path is not None:
            self.dataset = read_dataset(dataset_path)
            self._file = self.dataset.episodes
            if not self._file:
                raise ValueError(f"episode file {dataset_path} holds no episodes.")
            self.spec = None
        else:
            self.spec = get_split(split)

    def __len__(self) -> int:
        """Number of episodes."""
        return len(self._file) if self._file is not None else self.spec.num_episodes

    def ndtw_reference(self, episode: Episode) -> np.ndarray:
        """What nDTW compares against: the gt locations of a file that has a gt file (as VLN-CE
        scores), else the episode's reference path (dense for procedural episodes)."""
        if self.dataset is not None:
            locations = self.dataset.gt_locations(episode)
            if locations is not None:
                return np.asarray(locations, dtype=np.float64)
            if not self._warned_gt:
                warn_without_gt(self.dataset.path)
                self._warned_gt = True
        return np.asarray(episode.reference_path, dtype=np.float64)

    def dtw_method(self, requested: str = "auto") -> str:
        """The DTW of nDTW: "auto" is VLN-CE's fastdtw for files with a gt file, else exact."""
        if requested not in ("auto", "exact", "fast"):
            raise ValueError(f"dtw must be 'auto', 'exact' or 'fast', got {requested!r}.")
        if requested != "auto":
            return requested
        return "fast" if self.dataset is not None and self.dataset.gt is not None else "exact"

    def episodes_in_scene(self, scene_id: str) -> list[Episode]:
        """Every episode of an episode file in one scene (none for procedural splits)."""
        return [e for e in (self._file or []) if e.scene_id == scene_id]

    def plan_of(self, episode: Episode) -> House | None:
        """The procedural house of an episode, or None for an episode in a mesh scene (no plan)."""
        from vlnce_gym.scene.mesh_scene import is_mesh_scene

        return None if is_mesh_scene(episode.scene_id) else self.house_of(episode)

    def house_of(self, episode: Episode) -> House:
        """The house an episode takes place in (the same house under every generator version)."""
        version, seed = parse_scene_id(episode.scene_id)
        if version not in GENERATOR_VERSIONS:
            raise ValueError(f"episode {episode.episode_id} names generator version {version} "
                             f"({episode.scene_id}); this vlnce_gym knows versions {GENERATOR_VERSIONS}.")
        return self.houses.get(seed)

    def __getitem__(self, index: int) -> Episode:
        """Episode ``index`` (0-based)."""
        n = len(self)
        if not 0 <= index < n:
            raise IndexError(f"episode index {index} is out of range for {n} episodes.")
        if self._file is not None:
            return self._file[index]
        if index not in self._cache:
            spec = self.spec
            seed = spec.house_seeds[index % len(spec.house_seeds)]
            local = index // len(spec.house_seeds)
            rng = np.random.default_rng([spec.salt, seed, local])
            self._cache[index] = sample_episode(self.houses.get(seed), rng, index, self.agent_radius,
                                                version=self.version)
        return self._cache[index]
