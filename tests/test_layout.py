"""Tests of the procedural house plans (vlnce_gym.scene.layout)."""

from __future__ import annotations

import itertools

import pytest

from vlnce_gym.scene.layout import (
    DOOR_WIDTH,
    ROOM_TYPES,
    HouseLayout,
    generate_layout,
)

SEEDS = range(150)
EPS = 1e-6


def _signature(layout: HouseLayout) -> tuple:
    """Everything that defines a layout, as plain tuples."""
    return (layout.bounds, layout.rooms, layout.doors, layout.walls)


def _connected(n: int, edges: list[tuple[int, int]]) -> bool:
    """Whether nodes 0..n-1 form one component (independent union-find)."""
    seen = {0}
    frontier = [0]
    adj: dict[int, set[int]] = {i: set() for i in range(n)}
    for a, b in edges:
        adj[a].add(b)
        adj[b].add(a)
    while frontier:
        node = frontier.pop()
        for nxt in adj[node] - seen:
            seen.add(nxt)
            frontier.append(nxt)
    return len(seen) == n


@pytest.fixture(scope="module")
def layouts() -> list[HouseLayout]:
    """Layouts of many seeds, shared by the property tests."""
    return [generate_layout(s) for s in SEEDS]


def test_same_seed_same_layout() -> None:
    """Two calls with the same seed build identical houses."""
    for seed in (0, 7, 10_003, 20_017):
        assert _signature(generate_layout(seed)) == _signature(generate_layout(seed))


def test_different_seeds_differ() -> None:
    """Different seeds give different houses (no two of 30 seeds coincide)."""
    sigs = [_signature(generate_layout(s)) for s in range(30)]
    assert len(set(sigs)) == len(sigs)


def test_room_count_in_range(layouts) -> None:
    """Every house has 4-10 rooms and several sizes occur."""
    counts = [len(lay.rooms) for lay in layouts]
    assert all(4 <= c <= 10 for c in counts)
    assert len(set(counts)) >= 5


def test_num_rooms_is_honoured() -> None:
    """Asking for num_rooms rooms gives exactly that many rooms."""
    built = [(seed, n, len(generate_layout(seed, n).rooms))
             for seed in range(40) for n in range(4, 11)]
    wrong = [b for b in built if b[1] != b[2]]
    assert not wrong, f"(seed, num_rooms asked, rooms built): {wrong[:10]} ({len(wrong)} of 280)"


def test_room_types_are_known(layouts) -> None:
    """Room types come from ROOM_TYPES, each house has exactly one living room."""
    for lay in layouts:
        types = [r.room_type for r in lay.rooms]
        assert set(types) <= set(ROOM_TYPES)
        assert types.count("living room") == 1


def test_room_ids_are_indices(layouts) -> None:
    """Room i has room_id i."""
    for lay in layouts:
        assert [r.room_id for r in lay.rooms] == list(range(len(lay.rooms)))


def test_rooms_tile_bounds(layouts) -> None:
    """Rooms lie inside the bounds, do not overlap, and their areas sum to the bounds area."""
    for lay in layouts:
        bx0, by0, bx1, by1 = lay.bounds
        for r in lay.rooms:
            assert bx0 - EPS <= r.x0 < r.x1 <= bx1 + EPS
            assert by0 - EPS <= r.y0 < r.y1 <= by1 + EPS
        for a, b in itertools.combinations(lay.rooms, 2):
            ox = min(a.x1, b.x1) - max(a.x0, b.x0)
            oy = min(a.y1, b.y1) - max(a.y0, b.y0)
            assert ox <= EPS or oy <= EPS, \
                f"seed {lay.seed}: rooms {a.room_id}, {b.room_id} overlap"
        total = sum(r.area for r in lay.rooms)
        assert total == pytest.approx((bx1 - bx0) * (by1 - by0), rel=1e-9)


def test_rooms_not_too_small(layouts) -> None:
    """No room side is shorter than 2.8 m (MIN_ROOM_SIDE), so a door always fits."""
    for lay in layouts:
        for r in lay.rooms:
            assert min(r.x1 - r.x0, r.y1 - r.y0) >= 2.8 - EPS


def test_room_at_centres(layouts) -> None:
    """room_at finds each room at its centre and None outside the house."""
    for lay in layouts[:30]:
        for r in lay.rooms:
            assert lay.room_at(*r.center) == r
        assert lay.room_at(lay.bounds[2] + 1.0, lay.bounds[3] + 1.0) is None


def test_every_room_reachable_through_doors(layouts) -> None:
    """The graph of rooms joined by doors is connected."""
    for lay in layouts:
        assert _connected(len(lay.rooms), [d.rooms for d in lay.doors]), f"seed {lay.seed}"


def test_doors_on_shared_wall(layouts) -> None:
    """Each door sits on the wall its two rooms share, fully inside that shared stretch."""
    for lay in layouts:
        for d in lay.doors:
            a, b = (lay.rooms[i] for i in d.rooms)
            assert d.rooms[0] != d.rooms[1]
            cx, cy = d.center
            half = d.width / 2
            if d.axis == "y":  # wall along y at x = cx
                assert (abs(a.x1 - cx) < EPS and abs(b.x0 - cx) < EPS) or \
                    (abs(b.x1 - cx) < EPS and abs(a.x0 - cx) < EPS), f"seed {lay.seed} door {d}"
                lo, hi = max(a.y0, b.y0), min(a.y1, b.y1)
                assert lo + half <= cy + EPS and cy + half <= hi + EPS
            else:
                assert d.axis == "x"
                assert (abs(a.y1 - cy) < EPS and abs(b.y0 - cy) < EPS) or \
                    (abs(b.y1 - cy) < EPS and abs(a.y0 - cy) < EPS), f"seed {lay.seed} door {d}"
                lo, hi = max(a.x0, b.x0), min(a.x1, b.x1)
                assert lo + half <= cx + EPS and cx + half <= hi + EPS


def test_doors_of_lists_room_doors(layouts) -> None:
    """doors_of(r) returns exactly the doors naming room r."""
    for lay in layouts[:30]:
        for r in lay.rooms:
            got = {d.door_id for d in lay.doors_of(r.room_id)}
            assert got == {d.door_id for d in lay.doors if r.room_id in d.rooms}


def test_at_most_one_door_per_room_pair(layouts) -> None:
    """No two doors join the same pair of rooms."""
    for lay in layouts:
        pairs = [tuple(sorted(d.rooms)) for d in lay.doors]
        assert len(pairs) == len(set(pairs))


def test_walls_do_not_cross_door_openings(layouts) -> None:
    """No wall centreline enters the open span of a door (collinear or perpendicular walls)."""
    for lay in layouts:
        for d in lay.doors:
            cx, cy = d.center
            half = d.width / 2
            for w in lay.walls:
                wx0, wx1 = sorted((w.x0, w.x1))
                wy0, wy1 = sorted((w.y0, w.y1))
                if d.axis == "x":  # opening: x in (cx - half, cx + half) at y = cy
                    hits = (wy0 - EPS <= cy <= wy1 + EPS
                            and wx0 < cx + half - EPS and wx1 > cx - half + EPS)
                else:  # opening: y in (cy - half, cy + half) at x = cx
                    hits = (wx0 - EPS <= cx <= wx1 + EPS
                            and wy0 < cy + half - EPS and wy1 > cy - half + EPS)
                assert not hits, f"seed {lay.seed}: wall {w} crosses door {d}"


def test_door_openings_are_door_width(layouts) -> None:
    """The gap left in the wall line at each door is exactly DOOR_WIDTH wide."""
    for lay in layouts[:60]:
        for d in lay.doors:
            cx, cy = d.center
            if d.axis == "x":
                line = [w for w in lay.walls if abs(w.y0 - cy) < EPS and abs(w.y1 - cy) < EPS]
                ends_lo = [max(w.x0, w.x1) for w in line if max(w.x0, w.x1) <= cx + EPS]
                ends_hi = [min(w.x0, w.x1) for w in line if min(w.x0, w.x1) >= cx - EPS]
            else:
                line = [w for w in lay.walls if abs(w.x0 - cx) < EPS and abs(w.x1 - cx) < EPS]
                ends_lo = [max(w.y0, w.y1) for w in line if max(w.y0, w.y1) <= cy + EPS]
                ends_hi = [min(w.y0, w.y1) for w in line if min(w.y0, w.y1) >= cy - EPS]
            assert ends_lo and ends_hi, f"seed {lay.seed}: door {d} has no wall on a side"
            assert min(ends_hi) - max(ends_lo) == pytest.approx(DOOR_WIDTH, abs=1e-6)


def test_outer_walls_enclose_house(layouts) -> None:
    """The outer walls cover the bounds perimeter (no door leads outside)."""
    for lay in layouts[:60]:
        bx0, by0, bx1, by1 = lay.bounds
        for fixed, axis, lo, hi in ((by0, "x", bx0, bx1), (by1, "x", bx0, bx1),
                                    (bx0, "y", by0, by1), (bx1, "y", by0, by1)):
            if axis == "x":
                spans = [(min(w.x0, w.x1), max(w.x0, w.x1)) for w in lay.walls
                         if abs(w.y0 - fixed) < EPS and abs(w.y1 - fixed) < EPS]
            else:
                spans = [(min(w.y0, w.y1), max(w.y0, w.y1)) for w in lay.walls
                         if abs(w.x0 - fixed) < EPS and abs(w.x1 - fixed) < EPS]
            assert sum(b - a for a, b in spans) == pytest.approx(hi - lo, abs=1e-6)


def test_five_plus_rooms_have_two_bedrooms() -> None:
    """Every house of 5 or more rooms has at least two bedrooms (checked on 400 seeds)."""
    short = []
    for seed in range(400):
        lay = generate_layout(seed)
        types = [r.room_type for r in lay.rooms]
        if len(types) >= 5 and types.count("bedroom") < 2:
            short.append((seed, types))
    assert not short, f"{len(short)} houses lack a second bedroom, e.g. {short[:3]}"


def test_every_house_has_kitchen_bedroom_bathroom() -> None:
    """Houses of 5+ rooms have a kitchen, a bedroom and a bathroom."""
    for seed in range(200):
        rooms = generate_layout(seed).rooms
        if len(rooms) >= 5:
            types = {r.room_type for r in rooms}
            assert {"kitchen", "bedroom", "bathroom"} <= types, (seed, types)


@pytest.mark.parametrize("seed", [-1, -100])
def test_negative_seed_rejected(seed: int) -> None:
    """A negative seed raises ValueError naming it."""
    with pytest.raises(ValueError, match=str(seed)):
        generate_layout(seed)


@pytest.mark.parametrize("n", [0, 3, 11, 50])
def test_bad_num_rooms_rejected(n: int) -> None:
    """num_rooms outside 4-10 raises ValueError."""
    with pytest.raises(ValueError, match="num_rooms"):
        generate_layout(0, n)


def test_room_geometry_helpers() -> None:
    """Room centre, area, polygon and contains agree with hand-computed values."""
    from vlnce_gym.scene.layout import Room

    r = Room(0, "kitchen", 1.0, 2.0, 4.0, 6.0, "grey")
    assert r.center == (2.5, 4.0)
    assert r.area == pytest.approx(12.0)
    assert r.polygon == [(1.0, 2.0), (4.0, 2.0), (4.0, 6.0), (1.0, 6.0)]
    assert r.contains(1.0, 6.0) and r.contains(2.0, 3.0)
    assert not r.contains(0.99, 3.0) and not r.contains(2.0, 6.01)
