"""Tests of the furniture catalog (vlnce_gym.scene.objects)."""

from __future__ import annotations

import numpy as np
import pytest

from vlnce_gym.scene.objects import (
    CATEGORIES,
    CATEGORY_ID,
    COLOR_NAMES,
    FURNITURE_CATEGORIES,
    ROOM_FURNITURE,
    ROOM_PIECE_COUNT,
    Furniture,
    Part,
    furniture_for_room,
    make_furniture,
)

SEEDS = range(12)
ROOM_TYPES = ("living room", "kitchen", "bedroom", "bathroom", "dining room", "hallway",
              "office", "laundry room")
REQUIRED = {"living room": {"sofa"}, "kitchen": {"fridge", "stove", "sink"}, "bedroom": {"bed"},
            "bathroom": {"toilet", "sink"}, "dining room": {"table"}, "hallway": set(),
            "office": {"desk"}, "laundry room": {"washer"}}
MUST_HAVE = ("sofa", "armchair", "coffee table", "tv", "table", "chair", "fridge", "stove", "sink",
             "counter", "toilet", "bathtub", "bed", "nightstand", "wardrobe", "desk", "bookshelf",
             "plant", "lamp", "rug", "painting", "washer", "cabinet")


def _pieces() -> list[Furniture]:
    return [make_furniture(c, np.random.default_rng(s)) for c in FURNITURE_CATEGORIES
            for s in SEEDS]


def test_categories_layout():
    assert CATEGORIES[:5] == ("void", "wall", "floor", "ceiling", "door")
    assert len(set(CATEGORIES)) == len(CATEGORIES)
    assert CATEGORIES[5:] == FURNITURE_CATEGORIES
    assert all(CATEGORIES[i] == name for name, i in CATEGORY_ID.items())
    assert len(CATEGORY_ID) == len(CATEGORIES)
    for name in MUST_HAVE:
        assert name in CATEGORY_ID, name


def test_room_tables_reference_known_categories():
    assert tuple(ROOM_FURNITURE) == ROOM_TYPES
    assert set(ROOM_PIECE_COUNT) == set(ROOM_TYPES)
    for room, entries in ROOM_FURNITURE.items():
        for category, p in entries:
            assert category in FURNITURE_CATEGORIES, (room, category)
            assert 0.0 < p <= 1.0
        lo, hi = ROOM_PIECE_COUNT[room]
        assert sum(p >= 1.0 for _, p in entries) <= hi and lo <= len(entries)


@pytest.mark.parametrize("category", FURNITURE_CATEGORIES)
def test_piece_geometry(category):
    for seed in SEEDS:
        f = make_furniture(category, np.random.default_rng(seed))
        assert f.category == category
        assert f.mount in ("wall", "center", "corner", "wall_hung")
        assert f.color_name in COLOR_NAMES
        assert 2 <= len(f.parts) <= (17 if category == "table" else 8)
        hx, hy = f.half_extents
        assert hx > 0 and hy > 0
        tops = []
        for p in f.parts:
            assert isinstance(p, Part) and p.shape in ("box", "cylinder")
            assert all(s > 0 for s in p.size)
            if p.shape == "cylinder":
                assert p.size[0] == p.size[1]
            assert abs(p.pos[0]) + p.size[0] <= hx + 1e-6
            assert abs(p.pos[1]) + p.size[1] <= hy + 1e-6
            assert p.pos[2] - p.size[2] >= -1e-6
            assert all(0.0 <= c <= 1.0 for c in p.color)
            tops.append(p.pos[2] + p.size[2])
        assert f.height == pytest.approx(max(tops))
        # Few distinct colours so the builder can merge parts per colour.
        assert len({p.color for p in f.parts}) <= 4
        if f.mount in ("wall", "corner", "wall_hung"):  # back flush with y = -hy
            assert min(p.pos[1] - p.size[1] for p in f.parts) == pytest.approx(-hy, abs=1e-6)
        if f.mount != "wall_hung":  # stands on the floor
            assert min(p.pos[2] - p.size[2] for p in f.parts) == pytest.approx(0.0, abs=1e-6)


def test_realistic_sizes():
    rng = np.random.default_rng(3)
    for _ in range(20):
        bed = make_furniture("bed", rng)
        assert 1.9 <= 2 * bed.half_extents[1] <= 2.2 and 0.9 <= 2 * bed.half_extents[0] <= 1.9
        fridge = make_furniture("fridge", rng)
        assert 1.6 <= fridge.height <= 1.95
        sofa = make_furniture("sofa", rng)
        assert 1.8 <= 2 * sofa.half_extents[0] <= 2.4 and 0.75 <= sofa.height <= 1.0
        table = make_furniture("table", rng)
        assert 0.72 <= max(p.pos[2] + p.size[2] for p in table.parts[:1]) <= 0.8
        painting = make_furniture("painting", rng)
        bottom = min(p.pos[2] - p.size[2] for p in painting.parts)
        assert 1.2 - 1e-6 <= bottom and painting.height <= 1.9 + 1e-6
        assert 0.6 <= 2 * painting.half_extents[0] <= 1.2 and painting.half_extents[1] <= 0.03
        rug = make_furniture("rug", rng)
        assert rug.height < 0.02 and not rug.blocks
    assert not make_furniture("painting", rng).blocks
    assert make_furniture("wardrobe", rng).blocks


def test_fronts_face_plus_y():
    rng = np.random.default_rng(7)
    sofa = make_furniture("sofa", rng)
    back = max(sofa.parts, key=lambda p: p.pos[2] + p.size[2])  # the backrest is the tallest
    assert back.pos[1] < 0
    tv = make_furniture("tv", rng)
    screen = tv.parts[-1]
    assert screen.pos[1] == max(p.pos[1] for p in tv.parts[1:])
    fridge = make_furniture("fridge", rng)
    handles = fridge.parts[2:]
    assert all(p.pos[1] + p.size[1] == pytest.approx(fridge.half_extents[1]) for p in handles)


def test_same_seed_same_piece():
    for category in FURNITURE_CATEGORIES:
        a = make_furniture(category, np.random.default_rng(42))
        b = make_furniture(category, np.random.default_rng(42))
        assert a == b
    for room in ROOM_TYPES:
        assert (furniture_for_room(room, np.random.default_rng(5))
                == furniture_for_room(room, np.random.default_rng(5)))


def test_seeds_vary_sizes_and_colours():
    for category in FURNITURE_CATEGORIES:
        pieces = [make_furniture(category, np.random.default_rng(s)) for s in range(30)]
        assert len({p.half_extents for p in pieces}) > 20, category
        assert len({tuple(q.color for q in p.parts) for p in pieces}) > 20, category
    names = {make_furniture("sofa", np.random.default_rng(s)).color_name for s in range(40)}
    assert len(names) >= 4


def test_pieces_are_plain_floats():
    for f in _pieces()[::7]:
        assert type(f.height) is float and all(type(v) is float for v in f.half_extents)
        for p in f.parts:
            assert all(type(v) is float for v in (*p.size, *p.pos, *p.color))


@pytest.mark.parametrize("room", ROOM_TYPES)
def test_room_contents(room):
    lo, hi = ROOM_PIECE_COUNT[room]
    counts = set()
    seen = set()
    for seed in range(40):
        pieces = furniture_for_room(room, np.random.default_rng(seed))
        cats = [p.category for p in pieces]
        assert REQUIRED[room] <= set(cats), (room, cats)
        required = [c for c, p in ROOM_FURNITURE[room] if p >= 1.0]
        assert cats[:len(required)] == required
        assert lo <= len(pieces) <= hi
        counts.add(len(pieces))
        seen.update(cats)
    assert len(counts) > 1  # optional pieces really vary
    assert len(seen) > len(REQUIRED[room]) + 2
    if room == "hallway":
        assert (lo, hi) == (1, 3)
    elif room not in ("bathroom", "laundry room"):
        assert lo == 3 and hi >= 6


def test_bathroom_usually_has_bathtub():
    hits = sum("bathtub" in [p.category for p in furniture_for_room(
        "bathroom", np.random.default_rng(s))] for s in range(60))
    assert hits > 30


def test_unknown_names_raise_helpful_errors():
    with pytest.raises(ValueError, match="spaceship") as err:
        make_furniture("spaceship", np.random.default_rng(0))
    assert "sofa" in str(err.value) and "bed" in str(err.value)
    with pytest.raises(ValueError, match="garage") as err:
        furniture_for_room("garage", np.random.default_rng(0))
    assert "kitchen" in str(err.value) and "laundry room" in str(err.value)
    with pytest.raises(ValueError):
        make_furniture("wall", np.random.default_rng(0))  # structure, not furniture


def test_module_does_not_import_sapien():
    import ast
    import inspect

    import vlnce_gym.scene.objects as objects

    tree = ast.parse(inspect.getsource(objects))
    names = {a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names}
    names |= {n.module or "" for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}
    assert not any(name.split(".")[0] == "sapien" for name in names)
