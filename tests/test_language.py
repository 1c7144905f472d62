"""Tests of instruction generator v2 (vlnce_gym.episodes.language): truth, variety, same routes."""

from __future__ import annotations

import re

import numpy as np
import pytest

from vlnce_gym.episodes.language import make_writer
from vlnce_gym.episodes.language.lexicon import COLOR_WORDS, OBJECT_NAMES, number_word
from vlnce_gym.episodes.language.names import Namer
from vlnce_gym.episodes.language.route import RouteAnalyzer, describe_turn
from vlnce_gym.episodes.language.writer import InstructionWriterV2
from vlnce_gym.episodes.splits import EpisodeSource, HouseCache
from vlnce_gym.scene.house import generate_house

N = 40
# Object words that are also other words ("light pink", "bath" the room, "end", ...).
AMBIGUOUS = {"light", "bath", "range", "art", "print", "chest", "seat", "mat", "canvas", "exit"}
NUMBERS = {number_word(n): n for n in range(0, 80)}


@pytest.fixture(scope="module")
def source() -> EpisodeSource:
    """val_unseen under generator version 2."""
    return EpisodeSource("val_unseen", version=2, houses=HouseCache(size=12))


@pytest.fixture(scope="module")
def episodes(source) -> list:
    """The first 40 v2 val_unseen episodes."""
    return [source[i] for i in range(N)]


def _goal(source, e):
    house = source.house_of(e)
    return house, house.objects[e.info["goal_object"]["object_id"]]


def test_same_routes_as_v1(episodes) -> None:
    """Episode i of v1 and v2 has the same start, rotation, goal, path and geodesic; text differs."""
    v1 = EpisodeSource("val_unseen@v1")
    for i in (0, 1, 7, 22, 39):
        a, b = v1[i], episodes[i]
        assert (a.start_position, a.start_rotation, a.goals, a.reference_path) == \
            (b.start_position, b.start_rotation, b.goals, b.reference_path)
        assert a.geodesic_distance == b.geodesic_distance and a.info["rooms"] == b.info["rooms"]
        assert a.instruction_text != b.instruction_text
        assert a.scene_id.replace("procedural/", "procedural-v2/") == b.scene_id


def test_mentioned_objects_are_on_the_route(source, episodes) -> None:
    """Every furniture word names a category found in a room the path crosses."""
    names = sorted(((n, c) for c, ns in OBJECT_NAMES.items() for n in ns if n not in AMBIGUOUS),
                   key=lambda nc: -len(nc[0]))
    for e in episodes:
        house = source.house_of(e)
        rooms = {int(r) for r in house.grid().room_of(np.asarray(e.reference_path)[:, :2]) if r >= 0}
        present = {o.category for o in house.objects if o.room_id in rooms}
        text = " " + " ".join(re.findall(r"[a-z]+", e.instruction_text.lower())) + " "
        for name, category in names:
            if f" {name} " in text:
                assert category in present, (name, category, e.instruction_text)
                text = text.replace(f" {name} ", " ")


def test_object_colours_are_true() -> None:
    """Every colour word in an object's name is a synonym of that object's own colour."""
    house = generate_house(10_003)
    namer = Namer(house, np.random.default_rng(0))
    owner = {w: c for c, ws in COLOR_WORDS.items() for w in ws}
    for obj in house.objects:
        for _ in range(15):
            name = namer.obj(obj, detail=1.0)
            for word, colour in sorted(owner.items(), key=lambda wc: -len(wc[0])):
                if re.search(rf"\b{re.escape(word)}\b", name) and " floor" not in name:
                    assert colour == obj.color_name or word in ("dark", "pale"), (name, obj.color_name)
                    name = name.replace(word, "")


def test_sides_of_passed_objects_match_geometry(source, episodes) -> None:
    """'on your left' means the object lies left of the walking direction where it is passed."""
    checked = 0
    for e in episodes[:20]:
        house, goal = _goal(source, e)
        path = np.asarray(e.reference_path)[:, :2]
        route = RouteAnalyzer(house).analyse(path, e.start_yaw, goal)
        for leg in route.legs:
            for p in leg.passes:
                i = p.index
                t = path[min(i + 1, len(path) - 1)] - path[max(i - 1, 0)]
                v = np.asarray(p.obj.position) - path[i]
                cross = t[0] * v[1] - t[1] * v[0]
                assert (cross > 0) == (p.side == "left"), (e.episode_id, p)
                assert p.gap <= 1.0
                checked += 1
    assert checked >= 10


def test_start_turn_words_follow_the_start_heading(source) -> None:
    """Facing away from the path makes the first clause turn that way (or around)."""
    e = source[0]
    house, goal = _goal(source, e)
    path = np.asarray(e.reference_path)[:, :2]
    d = path[4] - path[0]
    heading = float(np.arctan2(d[1], d[0]))
    for offset, word in ((-np.pi / 2, "left"), (np.pi / 2, "right")):
        for seed in range(6):
            w = InstructionWriterV2(house, np.random.default_rng(seed)).write_full(
                path, heading + offset, goal)
            assert w.clauses[0] == "start" and word in w.sub_instructions[0].lower()
            assert {"left", "right"} - {word} & set(re.findall(r"[a-z]+", w.sub_instructions[0].lower())) == set()
    for seed in range(6):
        w = InstructionWriterV2(house, np.random.default_rng(seed)).write_full(path, heading + np.pi, goal)
        first = w.sub_instructions[0].lower()
        assert w.clauses[0] == "start" and re.search(r"around|back|u-turn", first), first


def test_distances_stated_are_within_a_metre(source, episodes) -> None:
    """'about N metres' in a sub-instruction is within 1 m of the path length it covers."""
    checked = 0
    for e in episodes:
        path = np.asarray(e.reference_path)[:, :2]
        steps = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
        for text, (a, b) in zip(e.info["sub_instructions"], e.info["sub_paths"]):
            m = re.search(r"(\w+(?: \w+)?) (?:metres|meters)\b", text.lower())
            if not m or "couple" in m.group(1) or "or so" in m.group(1):
                continue
            words = m.group(1)
            n = int(words.split()[-1]) if words.split()[-1].isdigit() else NUMBERS.get(
                words, NUMBERS.get(words.split()[-1]))
            assert n is not None and abs(n - (steps[b] - steps[a])) <= 1.0, (text, steps[b] - steps[a])
            checked += 1
    assert checked >= 1


def test_sub_instructions_are_spans_in_order(episodes) -> None:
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


def test_form_and_length(episodes) -> None:
    """Capitalised, ends with '.', no doubled spaces; mean 20-40 words; all distinct."""
    lengths = []
    for e in episodes:
        t = e.instruction_text
        assert t[0].isupper() and t.endswith(".") and "  " not in t and ".." not in t, t
        assert e.instruction["instruction_tokens"] == []
        lengths.append(len(t.split()))
    assert 20 <= np.mean(lengths) <= 40
    assert len({e.instruction_text for e in episodes}) == len(episodes)


def test_turn_strength_thresholds() -> None:
    """15 deg is straight, 40 slight, 90 normal, 140 sharp, 170 around (either sign)."""
    for deg, want in ((15, "straight"), (40, "slight"), (90, "normal"), (140, "sharp"), (170, "around")):
        assert describe_turn(np.deg2rad(deg)) == want == describe_turn(-np.deg2rad(deg))


def test_make_writer_rejects_unknown_version() -> None:
    """Only versions 1, 2 and 3 exist; the error lists them."""
    with pytest.raises(ValueError, match=r"\(1, 2, 3\)"):
        make_writer(generate_house(1), np.random.default_rng(0), version=4)
