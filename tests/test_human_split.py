"""Tests of the hand-written split (vlnce_gym/data/human, scripts/human_split.py)."""

from __future__ import annotations

import hashlib
import json

import gymnasium as gym
import numpy as np
import pytest

import vlnce_gym  # noqa: F401  (registers the env)
from scripts.human_split import HUMAN_DIR, load_instructions, route_sheet
from vlnce_gym.episodes.instructions import tokenize
from vlnce_gym.episodes.schema import read_episodes
from vlnce_gym.episodes.splits import FILE_SPLITS, EpisodeSource

SOURCES = ("val_unseen", "test")


@pytest.fixture(scope="module")
def files() -> dict[str, list]:
    """The four shipped episode files, read once."""
    return {name: read_episodes(path) for name, path in FILE_SPLITS.items()}


def test_checksums_match_the_shipped_files() -> None:
    """SHA256SUMS names every shipped file with its current digest."""
    lines = (HUMAN_DIR / "SHA256SUMS").read_text().split("\n")
    sums = {n: h for h, n in (ln.split("  ") for ln in lines if ln)}
    assert set(sums) == {p.name for p in FILE_SPLITS.values()}
    for name, digest in sums.items():
        assert hashlib.sha256((HUMAN_DIR / name).read_bytes()).hexdigest() == digest, name


@pytest.mark.parametrize("name", sorted(FILE_SPLITS))
def test_loads_by_name_through_the_env(name: str, files) -> None:
    """gym.make(split=<name>) serves the file's episodes with their instruction text."""
    env = gym.make("VLNCE-Waypoint-v0", split=name, render=False)
    try:
        assert len(env.unwrapped.episodes) == len(files[name]) >= 150
        for i in (0, len(files[name]) - 1):
            obs, info = env.reset(options={"episode_index": i})
            assert info["instruction"] == files[name][i].instruction_text == obs["instruction"]
            assert info["episode_id"] == files[name][i].episode_id
    finally:
        env.close()


def test_dataset_path_loads_the_same_file(files) -> None:
    """dataset_path= reaches the same episodes as the split name."""
    env = gym.make("VLNCE-Waypoint-v0", dataset_path=str(FILE_SPLITS["val_unseen_human"]), render=False)
    try:
        _, info = env.reset(options={"episode_index": 3})
        assert info["instruction"] == files["val_unseen_human"][3].instruction_text
    finally:
        env.close()


@pytest.mark.parametrize("source", SOURCES)
def test_routes_equal_the_source_split(source: str, files) -> None:
    """Each episode names its source split's episode i; every third and each house's first (~0.1 s each to
    generate) has that episode's start, goal, reference path and, for the twin, its text."""
    split = EpisodeSource(f"{source}@v2")  # the files hold v2 episodes (v2 was the benchmark then)
    human, generated = files[f"{source}_human"], files[f"{source}_human_generated"]
    assert len(human) == len(generated) >= 150
    houses = set()
    for k, (h, g) in enumerate(zip(human, generated)):
        i = h.info["source_index"]
        assert h.info["source_split"] == source and g.info["source_index"] == i
        assert h.scene_id == g.scene_id
        if k % 3 and h.scene_id in houses:
            continue
        ref = split[i]
        houses.add(ref.scene_id)
        for ep in (h, g):
            assert ep.episode_id == ref.episode_id and ep.scene_id == ref.scene_id
            assert ep.start_position == ref.start_position and ep.start_rotation == ref.start_rotation
            assert ep.goals == ref.goals
            np.testing.assert_array_equal(ep.reference_path, ref.reference_path)
        assert g.instruction_text == ref.instruction_text
    assert len(houses) == len(split.spec.house_seeds)  # every house of the split is used


def test_file_text_is_the_hand_written_source(files) -> None:
    """The json.gz text is instructions.jsonl's, record for record."""
    rows = load_instructions()
    assert len(rows) >= 300
    assert len({(r["split"], r["episode_index"]) for r in rows}) == len(rows)
    for source in SOURCES:
        mine = [r for r in rows if r["split"] == source]
        eps = files[f"{source}_human"]
        assert [" ".join(r["instruction"].split()) for r in mine] == [e.instruction_text for e in eps]


def _longest_shared_run(a: list[str], b: list[str]) -> int:
    best, prev = 0, [0] * (len(b) + 1)
    for x in a:
        cur = [0] * (len(b) + 1)
        for j, y in enumerate(b, start=1):
            if x == y:
                cur[j] = prev[j - 1] + 1
                best = max(best, cur[j])
        prev = cur
    return best


@pytest.mark.parametrize("source", SOURCES)
def test_instructions_are_not_the_generators(source: str, files) -> None:
    """No human instruction equals its generated pair or shares a long word run with it."""
    runs = []
    for h, g in zip(files[f"{source}_human"], files[f"{source}_human_generated"]):
        a = [t for t in tokenize(h.instruction_text) if t.isalpha()]
        b = [t for t in tokenize(g.instruction_text) if t.isalpha()]
        assert h.instruction_text != g.instruction_text
        runs.append(_longest_shared_run(a, b))
    runs = np.array(runs)
    assert runs.max() <= 9, "a hand-written instruction copies a long stretch of the generated one"
    assert np.mean(runs >= 7) < 0.05 and np.median(runs) <= 5
    # The generator names repeated rooms 'the <room> with the <colour> floor'; people rarely do.
    pattern = sum("floor" in h.instruction_text for h in files[f"{source}_human"])
    assert pattern < 0.15 * len(runs)


def test_route_sheet_hides_the_generated_text() -> None:
    """A route sheet states rooms and the goal but never the generator's wording."""
    split = EpisodeSource("val_unseen")
    ep = split[0]
    sheet = route_sheet(split.house_of(ep), ep)
    assert "START in" in sheet and "GOAL in" in sheet and ep.scene_id in sheet
    assert ep.instruction_text not in sheet
    for sub in ep.info["sub_instructions"]:
        assert sub.rstrip(".") not in sheet


def test_records_are_plain_json_lines() -> None:
    """instructions.jsonl holds one JSON object per line with the documented keys."""
    for line in (HUMAN_DIR / "instructions.jsonl").read_text().splitlines():
        rec = json.loads(line)
        assert {"split", "episode_index", "episode_id", "instruction", "note"} <= set(rec)
        assert rec["split"] in SOURCES and 8 <= len(rec["instruction"].split()) <= 80
