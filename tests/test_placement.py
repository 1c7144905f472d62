"""Tests of furniture placement (vlnce_gym.scene.placement) on generated houses."""

from __future__ import annotations

import itertools

import numpy as np
import pytest
from scipy import ndimage

from vlnce_gym.scene.house import House, generate_house
from vlnce_gym.scene.layout import generate_layout
from vlnce_gym.scene.placement import place_furniture

SEEDS = (0, 1, 2, 3, 5, 8, 13, 21, 34, 55, 10_000, 10_004, 10_010, 20_000, 20_009, 20_017)
EPS = 1e-9


@pytest.fixture(scope="module")
def houses() -> list[House]:
    """Houses of train, val_unseen and test seeds."""
    return [generate_house(s) for s in SEEDS]


def _overlap_area(a, b) -> float:
    """Area shared by two (x0, y0, x1, y1) rectangles."""
    w = min(a[2], b[2]) - max(a[0], b[0])
    h = min(a[3], b[3]) - max(a[1], b[1])
    return max(w, 0.0) * max(h, 0.0)


def test_object_ids_are_indices(houses) -> None:
    """Placed objects are numbered 0..N-1 in order."""
    for h in houses:
        assert [o.object_id for o in h.objects] == list(range(len(h.objects)))
        assert len(h.objects) >= len(h.rooms)


def test_blocking_pieces_do_not_overlap(houses) -> None:
    """No two blocking footprints share any floor area."""
    for h in houses:
        blocking = [o for o in h.objects if o.blocks]
        for a, b in itertools.combinations(blocking, 2):
            assert _overlap_area(a.footprint, b.footprint) <= EPS, \
                f"house {h.seed}: {a.category} {a.object_id} overlaps {b.category} {b.object_id}"


def test_footprints_inside_their_room(houses) -> None:
    """Every footprint lies inside the room it is assigned to, and its centre is its position."""
    for h in houses:
        for o in h.objects:
            r = h.rooms[o.room_id]
            x0, y0, x1, y1 = o.footprint
            assert r.x0 - EPS <= x0 < x1 <= r.x1 + EPS and r.y0 - EPS <= y0 < y1 <= r.y1 + EPS, \
                f"house {h.seed}: {o.category} leaves room {r.room_id}"
            assert o.position == pytest.approx(((x0 + x1) / 2, (y0 + y1) / 2))


def test_footprint_matches_half_extents_and_yaw(houses) -> None:
    """A footprint is the piece's half extents, swapped when the piece is turned a quarter."""
    for h in houses:
        for o in h.objects:
            hx, hy = o.furniture.half_extents
            ex = (o.footprint[2] - o.footprint[0]) / 2
            ey = (o.footprint[3] - o.footprint[1]) / 2
            quarter = abs(abs(np.sin(o.yaw)) - 1.0) < 1e-9
            assert (ex, ey) == pytest.approx((hy, hx) if quarter else (hx, hy))


def test_no_blocking_piece_on_a_door(houses) -> None:
    """No blocking footprint covers a door centre or any point of the 1 m opening."""
    for h in houses:
        blocking = [o for o in h.objects if o.blocks]
        for d in h.layout.doors:
            cx, cy = d.center
            t = np.linspace(-d.width / 2, d.width / 2, 21)
            pts = np.stack([cx + t, np.full_like(t, cy)] if d.axis == "x"
                           else [np.full_like(t, cx), cy + t], axis=1)
            for o in blocking:
                x0, y0, x1, y1 = o.footprint
                inside = ((pts[:, 0] >= x0) & (pts[:, 0] <= x1)
                          & (pts[:, 1] >= y0) & (pts[:, 1] <= y1))
                assert not inside.any(), f"house {h.seed}: {o.category} blocks door {d.door_id}"


def test_doors_kept_clear_in_depth(houses) -> None:
    """No blocking footprint comes within 0.8 m in front of or behind a door opening."""
    for h in houses:
        for d in h.layout.doors:
            cx, cy = d.center
            along, depth = d.width / 2, 0.8
            zone = (cx - along, cy - depth, cx + along, cy + depth) if d.axis == "x" \
                else (cx - depth, cy - along, cx + depth, cy + along)
            for o in h.objects:
                if o.blocks:
                    assert _overlap_area(zone, o.footprint) <= EPS, \
                        f"house {h.seed}: {o.category} {o.footprint} in front of door {d.door_id}"


def test_rugs_and_hangings_do_not_block(houses) -> None:
    """Rugs, paintings and mirrors never block; every other category does."""
    seen = set()
    for h in houses:
        for o in h.objects:
            seen.add(o.category)
            assert o.blocks == (o.category not in ("rug", "painting", "mirror"))
    assert {"rug", "painting"} & seen and len(seen) >= 10


def test_door_centres_in_one_free_region(houses) -> None:
    """All door centres lie in free cells of a single connected free region of the grid."""
    for h in houses:
        grid = h.grid()
        labels, _ = ndimage.label(grid.free)
        cells = grid.to_cells(np.array([d.center for d in h.layout.doors]))
        door_labels = labels[cells[:, 0], cells[:, 1]]
        assert (door_labels > 0).all(), f"house {h.seed}: a door centre is not free"
        assert len(set(door_labels.tolist())) == 1, f"house {h.seed}: doors split {door_labels}"


def test_every_room_has_free_space_in_main_region(houses) -> None:
    """Each room holds free cells of the region the doors share (every room can be entered)."""
    for h in houses:
        grid = h.grid()
        labels, _ = ndimage.label(grid.free)
        c = grid.to_cells(np.array(h.layout.doors[0].center))
        main = labels == labels[c[0], c[1]]
        for r in h.rooms:
            cells = (main & (grid.room_ids == r.room_id)).sum()
            assert cells > 100, f"house {h.seed} room {r.room_id}"


def test_placement_is_deterministic() -> None:
    """The same layout and generator seed place the same furniture."""
    lay = generate_layout(17)
    a = place_furniture(lay, np.random.default_rng([17, 4242]))
    b = place_furniture(lay, np.random.default_rng([17, 4242]))
    def key(objs):
        return [(o.category, o.footprint, o.yaw) for o in objs]

    assert key(a) == key(b)
    c = place_furniture(lay, np.random.default_rng([17, 1]))
    assert [(o.category, o.footprint) for o in a] != [(o.category, o.footprint) for o in c]


def test_scene_id_round_trip() -> None:
    """scene_id names the seed with five digits and seed_from_scene_id reads it back."""
    from vlnce_gym.scene.house import seed_from_scene_id

    h = generate_house(23)
    assert h.scene_id == "procedural/house_00023"
    assert seed_from_scene_id(h.scene_id) == 23
    for bad in ("mp3d/house_00023", "procedural/house_", "procedural/house_12a"):
        with pytest.raises(ValueError, match="procedural"):
            seed_from_scene_id(bad)
