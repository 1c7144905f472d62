"""Referring expressions of generator v3: v2's namer with v3's synonyms and more true adjectives.

Every added word is checked against the house: a size word against the other pieces of the
category (or the house's other rooms), a height word against the piece's height, a shape word
against its footprint, "crowded" / "sparse" against how many pieces the room holds, "kitchen
sink" against the room the sink stands in. Where nothing is known the name stays neutral ("the
sofa", "that sofa", "the sofa there").
"""

from __future__ import annotations

from vlnce_gym.episodes.language import lexicon_v3 as lex
from vlnce_gym.episodes.language.lexicon import LARGEST_ROOM_NAMES, POWDER_ROOM_LACKS, SMALLER_ROOM_NAMES
from vlnce_gym.episodes.language.names import LOW, TALL, Namer
from vlnce_gym.scene.placement import PlacedObject

LONG_RATIO = 2.0  # footprint (or room) sides this unequal read as "long"
SQUARE_RATIO = 1.15  # and this close as "square"
FULL_ROOM = 6  # pieces (rugs aside) that make a room "crowded"
BARE_ROOM = 1
TIGHT_GAP = 0.4  # metres between path and footprint under which one "squeezes past"


def plural(name: str) -> str:
    """A plural of a v3 furniture name ('telly' -> 'tellies', 'set of shelves' -> 'sets of shelves')."""
    if name in lex.PLURALS:
        return lex.PLURALS[name]
    last = name.split()[-1]
    if last in lex.PLURALS:
        return name[: -len(last)] + lex.PLURALS[last]
    if last.endswith(("sh", "ch", "s", "x")):
        return name + "es"
    return name + "s"


def _ratio(x0: float, y0: float, x1: float, y1: float) -> float:
    a, b = abs(x1 - x0), abs(y1 - y0)
    return max(a, b) / max(min(a, b), 1e-6)


class NamerV3(Namer):
    """Names rooms and objects with v3's words (see the module docstring)."""

    # ------------------------------------------------------------------ rooms
    def room_synonyms(self, room_id: int) -> list[str]:
        """Every plain name of the room's type true of this room (v3's lists)."""
        t = self.types[room_id]
        names = list(lex.ROOM_NAMES[t])
        for needs, name in lex.ROOM_NAMES_IF_HAS.get(t, ()):
            if needs in self.contents[room_id]:
                names.append(name)
        if t == "bathroom" and not self.contents[room_id] & set(POWDER_ROOM_LACKS):
            names.append("powder room")
        same = [r for r in self.house.rooms if r.room_type == t]
        if len(same) > 1 and t in LARGEST_ROOM_NAMES:
            areas = sorted(r.area for r in same)
            area = self.house.rooms[room_id].area
            if area == areas[-1] and area > 1.15 * areas[-2]:
                names += list(LARGEST_ROOM_NAMES[t])
            elif area < areas[-1] / 1.15:
                names += list(SMALLER_ROOM_NAMES[t])
        return names

    def size_word(self, room_id: int) -> str | None:
        """A word true of the room's size, shape or contents, or None."""
        areas = sorted(r.area for r in self.house.rooms)
        room = self.house.rooms[room_id]
        words: list[str] = []
        if room.area == areas[-1] and room.area > 1.2 * areas[-2]:
            words += lex.ROOM_SIZE_WORDS["large"]
        if room.area == areas[0] and room.area < areas[1] / 1.2:
            words += lex.ROOM_SIZE_WORDS["small"]
        if words or not self.chance(0.4):  # shape and contents words come less often than size
            return self.pick(words) if words else None
        ratio = _ratio(room.x0, room.y0, room.x1, room.y1)
        if ratio >= LONG_RATIO:
            words += lex.ROOM_SHAPE_WORDS["long"]
        elif ratio <= SQUARE_RATIO and self.types[room_id] != "hallway":
            words += lex.ROOM_SHAPE_WORDS["square"]
        pieces = sum(1 for o in self.by_room[room_id] if o.category != "rug")
        if pieces >= FULL_ROOM:
            words += lex.ROOM_FULL_WORDS["full"]
        elif pieces <= BARE_ROOM:
            words += lex.ROOM_FULL_WORDS["bare"]
        return self.pick(words) if words else None

    # ------------------------------------------------------------------ objects
    def object_word(self, category: str) -> str:
        """A synonym of a category from v3's lists."""
        return self.pick(lex.OBJECT_NAMES[category])

    def object_word_of(self, obj: PlacedObject) -> str:
        """A synonym true of this piece: its category's, or one its room or size allows."""
        names = list(lex.OBJECT_NAMES[obj.category])
        names += lex.OBJECT_NAMES_IN_ROOM.get((obj.category, self.types[obj.room_id]), ())
        rank = self._size_rank(obj)
        if rank == "small":
            names += lex.SMALL_OBJECT_NAMES.get(obj.category, ())
        elif rank == "large":
            names += lex.LARGE_OBJECT_NAMES.get(obj.category, ())
        return self.pick(names)

    def _size_rank(self, obj: PlacedObject) -> str | None:
        same = [o for o in self.by_category.get(obj.category, []) if o is not obj]
        if not same:
            return None
        area = lambda o: (o.footprint[2] - o.footprint[0]) * (o.footprint[3] - o.footprint[1])  # noqa: E731
        a, others = area(obj), [area(o) for o in same]
        if a > 1.25 * max(others):
            return "large"
        if a < 0.8 * min(others):
            return "small"
        return None

    def _shape_word(self, obj: PlacedObject) -> str | None:
        if obj.category not in lex.SHAPED:
            return None
        ratio = _ratio(*obj.footprint)
        if ratio >= LONG_RATIO:
            return self.pick(lex.OBJECT_SHAPE_WORDS["long"])
        if ratio <= SQUARE_RATIO:
            return self.pick(lex.OBJECT_SHAPE_WORDS["square"])
        return None

    def _place_phrase(self, obj: PlacedObject) -> str | None:
        room = self.house.rooms[obj.room_id]
        mount = obj.furniture.mount
        if mount == "corner":
            return self.pick(["in the corner", "tucked in the corner", "standing in the corner",
                              "in a corner", "over in the corner", "in the corner of the room"])
        if mount == "wall_hung":
            return self.pick(["on the wall", "hanging on the wall", "up on the wall",
                              "mounted on the wall", "fixed to the wall"])
        if mount == "wall":
            return self.pick(["against the wall", "along the wall", "by the wall",
                              "up against the wall", "pushed against the wall",
                              "flush against the wall", "backed against the wall"])
        x, y = obj.position
        fx = (x - room.x0) / (room.x1 - room.x0)
        fy = (y - room.y0) / (room.y1 - room.y0)
        if 0.3 <= fx <= 0.7 and 0.3 <= fy <= 0.7:
            return self.pick(["in the middle of the room", "in the centre of the room",
                              "in the center of the room", "in the middle", "right in the middle",
                              "in the middle of the floor", "at the centre of the room",
                              "standing in the middle of the room"])
        return None

    def obj(self, obj: PlacedObject, detail: float = 0.5) -> str:
        """'the huge red couch', 'the long low table', 'that sofa (the grey one)', 'the squat lamp'."""
        noun = self.object_word_of(obj)
        colour = self.pick(lex.COLOR_WORDS[obj.color_name])
        adjs: list[str] = []
        rank = self._size_rank(obj)
        if rank and self.chance(detail):
            adjs.append(self.pick(lex.OBJECT_SIZE_WORDS[rank]))
        elif obj.furniture.height > TALL and self.chance(detail * 0.3):
            adjs.append(self.pick(lex.OBJECT_HEIGHT_WORDS["tall"]))
        elif obj.furniture.height < LOW and obj.category != "rug" and self.chance(detail * 0.3):
            adjs.append(self.pick(lex.OBJECT_HEIGHT_WORDS["low"]))
        shape = self._shape_word(obj) if self.chance(detail * 0.25) else None
        if shape and shape not in adjs:
            adjs.append(shape)
        with_colour = self._needs_colour(obj) or self.chance(detail * 0.8)
        after = ""
        if with_colour:
            form = int(self.rng.integers(8))
            be = "are" if noun.endswith("shelves") else "is"
            if form <= 3:
                adjs.append(colour)
            elif form == 4:
                after = f" (the {colour} one)"
            elif form == 5:
                after = f" that {be} {colour}"
            elif form == 6:
                after = f" in {colour}"
            else:
                after = self.pick([f", the {colour} one", f" which {be} {colour}", f" coloured {colour}"])
        elif rank and self.chance(0.15):
            after = f", the {self.pick(['big', 'large', 'bigger']) if rank == 'large' else self.pick(['small', 'little'])} one"
        det = self.pick(["the"] * 12 + ["that", "this"])
        text = f"{det} " + " ".join(adjs + [noun]) + after
        features = lex_features(obj.category)
        if not after and features and "pot" not in noun and self.chance(detail * 0.3):
            return text + " " + self.pick(features)
        if not after and self.chance(detail * 0.35):
            place = self._place_phrase(obj)
            near = self._neighbour(obj)
            if near is not None and self.chance(0.5):
                prep = self.pick(["next to", "beside", "by", "near", "alongside", "close to",
                                  "right by", "just beside", "right next to"])
                text += f" {prep} the {self.object_word_of(near)}"
            elif place is not None:
                text += f" {place}"
        return text


def lex_features(category: str) -> tuple[str, ...]:
    """Descriptions true of every piece of a category (v2's, plus a few)."""
    from vlnce_gym.episodes.language.lexicon import OBJECT_FEATURES

    extra = {"sofa": ("with a backrest",), "bed": ("with a duvet", "with covers"),
             "desk": ("with a flat top",), "lamp": ("with a shade", "with a lampshade"),
             "tv": ("on a stand", "on its stand"), "counter": ("with a flat top",),
             "bathtub": ("along the wall",), "nightstand": ("with a drawer",)}
    return OBJECT_FEATURES.get(category, ()) + extra.get(category, ())
