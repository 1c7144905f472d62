"""Tests of instruction generator v3 (writer_v3.py): same routes as v2, more words, still true."""

from __future__ import annotations

import re

import numpy as np
import pytest

from vlnce_gym.episodes.language import lexicon_v3 as lex
from vlnce_gym.episodes.language import make_writer
from vlnce_gym.episodes.language.lexicon import number_word
from vlnce_gym.episodes.language.names_v3 import NamerV3, plural
from vlnce_gym.episodes.language.writer import InstructionWriterV2
from vlnce_gym.episodes.language.writer_v3 import PROTECTED, InstructionWriterV3, drop_word, typo
from vlnce_gym.episodes.splits import EpisodeSource, HouseCache, parse_split
from vlnce_gym.scene.house import generate_house
from scripts.instruction_stats import _phrases, generate, instruction_stats

N = 40
# Object words that are also other words ("light pink", "bath" the room, "plant yourself", ...).
AMBIGUOUS = {"light", "bath", "range", "art", "print", "chest", "seat", "mat", "canvas", "exit",
             "screen", "frame", "console", "glass", "gold", "tub", "cooler", "bed", "table", "plant"}
NUMBERS = {number_word(n): n for n in range(0, 80)}


@pytest.fixture(scope="module")
def houses() -> HouseCache:
    """Houses shared by the v2 and v3 sources."""
    return HouseCache(size=12)


@pytest.fixture(scope="module")
def source(houses) -> EpisodeSource:
    """val_unseen under generator version 3."""
    return EpisodeSource("val_unseen@v3", houses=houses)


@pytest.fixture(scope="module")
def episodes(source) -> list:
    """The first 40 v3 val_unseen episodes."""
    return [source[i] for i in range(N)]


def test_split_tag_scene_ids_and_default(source, episodes, houses) -> None:
    """'@v3' picks v3 and 'procedural-v3/' ids, and so does a bare split name (v3 is the benchmark)."""
    assert parse_split("val_unseen@v3") == ("val_unseen", 3) == parse_split("val_unseen")
    assert episodes[0].scene_id == "procedural-v3/house_10000"
    assert source.house_of(episodes[0]).seed == 10_000
    assert type(make_writer(generate_house(1), np.random.default_rng(0))) is InstructionWriterV3
    assert type(make_writer(generate_house(1), np.random.default_rng(0), 2)) is InstructionWriterV2


def test_same_routes_as_v2_other_words(episodes, houses) -> None:
    """Episode i of v2 and v3 has the same route; the text differs."""
    v2 = EpisodeSource("val_unseen@v2", houses=houses)
    for i in (0, 1, 7, 22, 39):
        a, b = v2[i], episodes[i]
        assert (a.start_position, a.start_rotation, a.goals, a.reference_path, a.info["rooms"]) == \
            (b.start_position, b.start_rotation, b.goals, b.reference_path, b.info["rooms"])
        assert a.instruction_text != b.instruction_text


def test_deterministic_per_seed(source, episodes, houses) -> None:
    """The same split index, or the same writer seed, gives the same words."""
    again = EpisodeSource("val_unseen@v3", houses=HouseCache(size=2))
    assert [again[i].to_dict() for i in (0, 5, 13)] == [episodes[i].to_dict() for i in (0, 5, 13)]
    e = episodes[3]
    house = source.house_of(e)
    goal = house.objects[e.info["goal_object"]["object_id"]]
    path = np.asarray(e.reference_path)[:, :2]
    texts = [InstructionWriterV3(house, np.random.default_rng(s)).write(path, e.start_yaw, goal)[0]
             for s in (5, 5, 6)]
    assert texts[0] == texts[1] != texts[2]


def test_sub_instructions_are_aligned_spans(episodes) -> None:
    """Sub-instructions appear in the text in order, with path ranges inside the path."""
    for e in episodes:
        t = e.instruction_text.lower()
        pos = 0
        assert len(e.info["sub_instructions"]) == len(e.info["sub_paths"]) >= 2
        for s, (a, b) in zip(e.info["sub_instructions"], e.info["sub_paths"]):
            k = t.find(s[:-1].lower(), pos)
            assert k >= 0, (s, t)
            pos = k + 1
            assert 0 <= a <= b < len(e.reference_path)
        assert e.info["sub_paths"][-1][1] == len(e.reference_path) - 1  # the stop clause ends the path


def test_mentioned_objects_are_on_the_route(source, episodes) -> None:
    """Every furniture word names a category found in a room the path crosses."""
    names = [(n, c) for c, ns in lex.OBJECT_NAMES.items() for n in ns]
    names += [(n, c) for (c, _), ns in lex.OBJECT_NAMES_IN_ROOM.items() for n in ns]
    names += [(n, c) for table in (lex.SMALL_OBJECT_NAMES, lex.LARGE_OBJECT_NAMES) for c, ns in table.items() for n in ns]
    names = sorted(((n, c) for n, c in names if n not in AMBIGUOUS), key=lambda nc: -len(nc[0]))
    checked = 0
    for e in episodes:
        house = source.house_of(e)
        rooms = {int(r) for r in house.grid().room_of(np.asarray(e.reference_path)[:, :2]) if r >= 0}
        present = {o.category for o in house.objects if o.room_id in rooms}
        text = " " + " ".join(re.findall(r"[a-z]+", e.instruction_text.lower())) + " "
        for name, category in names:
            plain = " " + " ".join(re.findall(r"[a-z]+", name)) + " "
            if plain in text:
                assert category in present, (name, category, e.instruction_text)
                text = text.replace(plain, " ")
                checked += 1
    assert checked >= N


def test_object_words_are_true() -> None:
    """Colour, size, height and shape words of an object's name are true of that object."""
    house = generate_house(10_003)
    namer = NamerV3(house, np.random.default_rng(0))
    owner = sorted(((w, c) for c, ws in lex.COLOR_WORDS.items() for w in ws), key=lambda wc: -len(wc[0]))
    sizes = {w: k for k, ws in lex.OBJECT_SIZE_WORDS.items() for w in ws}
    for obj in house.objects:
        rank = namer._size_rank(obj)
        for _ in range(15):
            name = namer.obj(obj, detail=1.0)
            for word, colour in owner:
                if re.search(rf"\b{re.escape(word)}\b", name) and " floor" not in name:
                    assert colour == obj.color_name or word in ("dark", "pale"), (name, obj.color_name)
                    name = name.replace(word, "")
            for word in re.findall(r"[a-z-]+", name.split(" next to ")[0].split(" beside ")[0]):
                if word in sizes and word not in ("long", "wide"):
                    assert sizes[word] == rank, (name, rank)
                if word in ("towering", "lofty"):
                    assert obj.furniture.height > 1.6, name
                if word in ("squat", "low-slung", "knee-high"):
                    assert obj.furniture.height < 0.55, name


def test_room_words_are_true() -> None:
    """Size words name the house's largest or smallest room; condition-bound names hold."""
    for seed in (10_000, 10_003, 20_001):
        house = generate_house(seed)
        namer = NamerV3(house, np.random.default_rng(1))
        areas = sorted(r.area for r in house.rooms)
        for room in house.rooms:
            for _ in range(20):
                word = namer.size_word(room.room_id)
                if word in lex.ROOM_SIZE_WORDS["large"] and word not in lex.ROOM_SHAPE_WORDS["long"]:
                    assert room.area == areas[-1], (word, room)
                if word in ("tiny", "cramped", "smallest"):
                    assert room.area == areas[0], (word, room)
            syn = namer.room_synonyms(room.room_id)
            if "shower room" in syn:
                assert "shower" in namer.contents[room.room_id]
            if "tv area" in syn:
                assert "tv" in namer.contents[room.room_id]


def test_distances_stated_are_within_a_metre(episodes) -> None:
    """'N metres' in a sub-instruction is within 1 m of the path length it covers."""
    checked = 0
    for e in episodes:
        path = np.asarray(e.reference_path)[:, :2]
        steps = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
        for text, (a, b) in zip(e.info["sub_instructions"], e.info["sub_paths"]):
            m = re.search(r"(\w+(?: \w+)?) (?:metres|meters)\b", text.lower())
            if not m or "couple" in m.group(1) or "or so" in m.group(1) or "few" in m.group(1):
                continue
            words = m.group(1)
            n = int(words.split()[-1]) if words.split()[-1].isdigit() else NUMBERS.get(
                words, NUMBERS.get(words.split()[-1]))
            assert n is not None and abs(n - (steps[b] - steps[a])) <= 1.0, (text, steps[b] - steps[a])
            checked += 1
    assert checked >= 1


def test_typos_spare_sides_rooms_objects_and_numbers() -> None:
    """A typo changes one unprotected word; a drop removes one article; protected text stays."""
    rng = np.random.default_rng(0)
    text = "carefully walk towards the kitchen and turn left past the sofa"
    changed = 0
    for _ in range(200):
        t = typo(text, rng)
        assert len(t.split()) == len(text.split())
        for word in ("kitchen", "left", "sofa"):
            assert word in t
        changed += t != text
        d = drop_word(text, rng)
        assert len(d.split()) == len(text.split()) - 1 and "kitchen" in d
    assert changed >= 190  # swapping two equal letters ("ll") changes nothing
    assert typo("halt by sofa", rng) == "halt by sofa"  # nothing unprotected to misspell
    assert {"left", "right", "kitchen", "sofa", "three", "second"} <= PROTECTED


def test_plurals_of_v3_names() -> None:
    """'between the two ...' reads right for v3's many-word and irregular names."""
    assert plural("telly") == "tellies"
    assert plural("set of shelves") == "sets of shelves"
    assert plural("couch") == "couches" and plural("bookshelf") == "bookshelves"
    assert plural("hutch") == "hutches" and plural("bed frame") == "bed frames"


def test_generated_sample_meets_the_targets() -> None:
    """50 val_unseen routes x 40 writers (2,000 instructions): v3 uses 989 distinct words, 730 of
    them five times or more (v2: 520 and 479), mean 34.1 words, no sentence shape above 0.4% nor
    clause shape above 1.1%, 3.58 landmarks; the bounds leave a little room."""
    v3 = instruction_stats(generate(3, ["val_unseen"], 40, 50), _phrases(3))
    assert v3["instructions"] == 2000
    assert v3["distinct_words"] >= 950 and v3["distinct_words_5plus"] >= 650
    assert 25 <= v3["mean_words"] <= 35
    assert v3["top_shape_share"] <= 0.02 and v3["top_clause_shape_share"] <= 0.02
    assert v3["landmarks"] >= 3.0


def test_form_fits_the_observation_space(episodes) -> None:
    """Capitalised, ends with '.', no doubled spaces, within the env's Text charset and length."""
    from vlnce_gym.spaces import INSTRUCTION_CHARSET, MAX_INSTRUCTION_CHARS

    for e in episodes:
        t = e.instruction_text
        assert t[0].isupper() and t.endswith(".") and "  " not in t and ".." not in t, t
        assert set(t) <= set(INSTRUCTION_CHARSET) and len(t) <= MAX_INSTRUCTION_CHARS
        assert e.instruction["instruction_tokens"] == []
    assert len({e.instruction_text for e in episodes}) == len(episodes)
