"""Rooms, objects and colours an instruction names, matched by meaning (no generator phrasing).

The vocabulary is the env's own: the room types, the semantic categories and the colour words
recorded in ``agents/cog_ga/data/room_prior.json``, plus everyday synonyms (couch = sofa,
refrigerator = fridge, restroom = bathroom). Every 1-3 word span of a clause that neither starts
nor ends with a function word is embedded (MiniLM) and compared with every name and synonym; a
span whose best cosine passes ``threshold`` is a mention (exact names and synonyms score 1).
Overlapping spans keep the best-scoring, then the longest. A colour word right before a mention
("the red sofa") or shortly after it ("the sofa that is red") qualifies it; a colour next to a
floor word ("the blue floor", "blue-tiled") qualifies the nearest room instead.

Whether a mention is a room to *leave*, whether a clause asks to *stop* and whether an object only
places the object before it ("the lamp *next to the bed*", a reference landmark) are read by
meaning too: the words before each mention ("walk out of the", "and halt beside the", "near the")
are compared, as "<words> it", with short English prototypes of each kind. With a learned reader
(:mod:`agents.cog_ga.reading`, the agents' default) leaving is its classifier's call instead, and
its synonyms learned on train join the list.
"""

from __future__ import annotations

import re
from dataclasses import dataclass

import numpy as np

from agents.cog_ga.describer import COLOR_WORDS, OBJECT_NAMES, ROOM_NAMES

SYNONYMS: dict[str, tuple[str, ...]] = {
    "living room": ("lounge", "family room", "sitting room", "den", "tv room", "living area", "living space",
                    "great room", "front room", "parlor", "parlour", "day room", "sitting area", "lounge area"),
    "kitchen": ("kitchenette", "cooking area", "kitchen area"),
    "bedroom": ("bed room", "guest room", "master bedroom", "sleeping room", "bedchamber", "sleeping area",
                "spare room", "guest bedroom", "sleeping quarters"),
    "bathroom": ("restroom", "washroom", "toilet room", "lavatory", "powder room", "bath room", "shower room",
                 "ensuite"),
    "dining room": ("dining area", "eating area", "dining space", "breakfast room"),
    "hallway": ("hall", "corridor", "passage", "passageway", "entryway", "foyer", "landing", "entrance hall"),
    "office": ("study", "home office", "workroom", "work room", "computer room", "study room", "workspace"),
    "laundry room": ("laundry", "utility room", "laundry area", "mud room"),
    "sofa": ("couch", "settee", "loveseat", "divan", "sectional"),
    "armchair": ("easy chair", "recliner", "arm chair", "accent chair", "club chair", "lounge chair",
                 "comfy chair", "reading chair", "wingback"),
    "coffee table": ("low table", "tea table", "cocktail table", "centre table", "center table", "sofa table"),
    "tv": ("television", "tv set", "flat screen", "telly", "screen", "tv screen", "television set"),
    "table": ("dining table", "kitchen table", "dinner table", "breakfast table"),
    "chair": ("stool", "dining chair", "seat"),
    "office chair": ("desk chair", "swivel chair", "computer chair", "task chair"),
    "fridge": ("refrigerator", "freezer", "icebox", "fridge freezer"),
    "stove": ("oven", "cooker", "cooktop", "hob", "cook top", "stovetop", "range"),
    "sink": ("basin", "washbasin", "hand basin", "wash basin"),
    "counter": ("countertop", "kitchen counter", "worktop", "kitchen island", "work top", "work surface",
                "breakfast bar", "kitchen bench"),
    "toilet": ("commode", "loo", "wc"),
    "bathtub": ("tub", "bath tub", "bath"),
    "shower": ("shower stall", "shower cubicle"),
    "bed": ("bedframe", "bed frame", "double bed", "single bed", "mattress"),
    "nightstand": ("night stand", "bedside table", "night table", "bedside cabinet", "end table", "side table",
                   "bedside stand", "bed table", "bedside drawer"),
    "wardrobe": ("closet", "armoire", "dresser", "clothes cupboard", "clothes closet", "clothes cabinet",
                 "tallboy"),
    "desk": ("writing desk", "workdesk", "work desk", "computer desk", "work table", "writing table", "bureau"),
    "bookshelf": ("bookcase", "book shelf", "shelves", "bookstand", "book stand", "shelving"),
    "cabinet": ("cupboard", "sideboard", "credenza", "buffet", "chest", "hutch"),
    "plant": ("potted plant", "houseplant", "plant pot", "potted tree", "pot plant", "fern"),
    "lamp": ("floor lamp", "standing lamp", "light", "reading lamp", "table lamp"),
    "rug": ("carpet", "mat", "runner"),
    "painting": ("picture", "artwork", "poster", "print", "canvas", "frame", "framed picture", "portrait"),
    "washer": ("washing machine",),
    "dryer": ("tumble dryer", "clothes dryer"),
    "door": ("doorway", "entrance"),
}
# Shades people write for the env's colour words (never "coffee": it would hide "coffee table").
COLOR_SYNONYMS = {"gray": "grey", "tan": "beige", "cream": "beige", "violet": "purple", "ebony": "black",
                  "charcoal": "grey", "coal": "black", "jet": "black", "emerald": "green", "olive": "green",
                  "sand": "beige", "sandy": "beige", "biscuit": "beige", "khaki": "beige", "ivory": "white",
                  "chalk": "white", "snow": "white", "navy": "blue", "denim": "blue", "azure": "blue",
                  "bluish": "blue", "greyish": "grey", "grayish": "grey", "greenish": "green", "reddish": "red",
                  "brownish": "brown", "crimson": "red", "scarlet": "red", "maroon": "red", "chocolate": "brown",
                  "walnut": "brown", "chestnut": "brown", "lilac": "purple", "lavender": "purple", "rose": "pink",
                  "salmon": "pink", "golden": "yellow", "mustard": "yellow", "lemon": "yellow", "amber": "orange",
                  "silver": "grey"}
SHADE_WORDS = {"light", "dark", "pale", "bright", "deep"}
FLOOR_WORDS = {"floor", "floors", "floored", "flooring", "tiles", "tiled", "tile", "carpeted", "carpeting"}
FUNCTION_WORDS = set("""a an the to of in into onto on at by for from with and or then until till
    you your it its this that there here is are be left right straight past through toward
    towards next front back up down out
    over around near between behind beside across along inside outside after before room area
    side end way one first second third last other again just so as if when while once""".split())
LEAVE_PROTOTYPES = ("leave it", "exit it", "go out of it", "walk out of it", "get out of it", "step out of it")
ENTER_PROTOTYPES = ("enter it", "go into it", "walk to it", "go through it", "head toward it",
                    "walk down it", "into it", "in it", "pass it", "reach it", "stop in it")
STOP_PROTOTYPES = ("stop", "stop there", "wait there", "stop next to it", "stop in front of it", "wait by it",
                   "halt", "you have arrived", "stand next to it", "come to a stop", "end next to it",
                   "and stop at it", "wait near it", "halt beside it", "stop by it", "and wait at it")
MOVE_PROTOTYPES = ("walk to it", "go past it", "turn left", "turn right", "go through it", "enter it",
                   "continue straight", "walk towards it", "exit it", "go up it", "follow it", "leave it",
                   "go into it", "head to it", "go left into it", "walk down it", "and go to it", "then into it",
                   "cross it", "with it", "in it", "of it")
REFERENCE_PROTOTYPES = ("near it", "next to it", "by it", "beside it", "close to it", "beyond it", "under it",
                        "in front of it", "opposite it", "alongside it", "and it", "below it", "above it")
_NOT_CONTEXT = {"the", "a", "an", "your", "that", "is"} | FLOOR_WORDS
CONTEXT_SKIP = _NOT_CONTEXT | set(COLOR_WORDS)  # words a mention's context leaves out
_TOKEN = re.compile(r"[a-z]+")


@dataclass
class Mention:
    """One name found in a text: its kind ('room' or 'object'), canonical name, colour, span."""

    kind: str
    name: str
    start: int  # token index
    end: int  # one past the last token
    score: float
    color: str = ""
    floor_color: str = ""
    leave: bool = False  # a room the words before it ask to leave ("walk out of")
    stop: bool = False  # the words before it ask to stop there ("halt beside")
    reference: bool = False  # an object that only places the one before it ("the lamp *near the bed*")
    context: str = ""  # those words


def _is_color(word: str) -> bool:
    return word in COLOR_WORDS or word in COLOR_SYNONYMS


def tokens(text: str) -> list[str]:
    """Lower-case word tokens ('blue-tiled' -> 'blue', 'tiled')."""
    return _TOKEN.findall(text.lower())


def candidate_spans(words: list[str], exact=()) -> list[tuple[int, int, str]]:
    """The 1-3 word spans that may name something: (start, end, phrase), longest first; a span
    starting or ending with a function word only when it is a known name (``exact``)."""
    spans = []
    for n in (3, 2, 1):
        for i in range(len(words) - n + 1):
            span = words[i:i + n]
            phrase = " ".join(span)
            if (span[0] in FUNCTION_WORDS or span[-1] in FUNCTION_WORDS) and phrase not in exact:
                continue
            if any(w in COLOR_WORDS or w in COLOR_SYNONYMS for w in span):
                continue
            if span[-1] in SHADE_WORDS and i + n < len(words) and _is_color(words[i + n]):
                continue  # "the light grey sofa": a shade, not a lamp
            spans.append((i, i + n, phrase))
    return spans


class MentionFinder:
    """Finds the rooms/objects a text names by sentence-embedding similarity (see the module docstring)."""

    def __init__(self, embedder, threshold: float = 0.8, reader=None) -> None:
        """``embedder`` has ``encode(list[str]) -> (N, d)`` normalised rows (MiniLM or the hash stand-in).

        ``reader`` (a :class:`~agents.cog_ga.reading.Reader` fitted with this embedder) adds the
        synonyms learned on train and decides which rooms are left; None keeps the prototypes.
        """
        self.embedder, self.threshold = embedder, float(threshold)
        self.reader = reader if reader is not None and reader.fits(embedder) else None
        learned = self.reader.synonyms if self.reader is not None else {}
        self.labels: list[tuple[str, str, str]] = []  # (phrase, kind, canonical name)
        for kind, names in (("room", ROOM_NAMES), ("object", OBJECT_NAMES)):
            for name in names:
                extra = tuple(p for p, n in learned.items() if n == name) if kind == "object" else ()
                self.labels += [(p, kind, name) for p in (name, *SYNONYMS.get(name, ()), *extra)]
        self._exact = {p: (k, n) for p, k, n in self.labels}
        self._label_emb: np.ndarray | None = None

    def _label_embeddings(self) -> np.ndarray:
        if self._label_emb is None:
            self._label_emb = self.embedder.encode([p for p, _, _ in self.labels])
        return self._label_emb

    def _closer(self, text: str, yes: tuple[str, ...], no: tuple[str, ...]) -> bool:
        emb = self.embedder.encode([text, *yes, *no])
        sims = emb[1:] @ emb[0]
        return float(sims[:len(yes)].max()) > float(sims[len(yes):].max())

    def find(self, text: str) -> list[Mention]:
        """The mentions of ``text`` in order, with colours and the leave flag."""
        words = tokens(text)
        spans = candidate_spans(words, self._exact)
        if not spans:
            return []
        found = []
        unknown = [s for s in spans if s[2] not in self._exact]
        sims = None
        if unknown:
            emb = self.embedder.encode([s[2] for s in unknown])
            sims = emb @ self._label_embeddings().T
        k = 0
        for a, b, phrase in spans:
            if phrase in self._exact:
                kind, name = self._exact[phrase]
                found.append(Mention(kind, name, a, b, 1.0 + 0.01 * (b - a)))
                continue
            row = sims[k]
            k += 1
            j = int(np.argmax(row))
            if row[j] >= self.threshold:
                found.append(Mention(self.labels[j][1], self.labels[j][2], a, b, float(row[j])))
        chosen: list[Mention] = []
        for m in sorted(found, key=lambda m: (-m.score, -(m.end - m.start))):
            if all(m.end <= c.start or m.start >= c.end for c in chosen):
                chosen.append(m)
        chosen.sort(key=lambda m: m.start)
        self._colors(words, chosen)
        prev = 0
        for m in chosen:
            before = [w for w in words[prev:m.start] if w not in CONTEXT_SKIP][-4:]
            prev = m.end
            m.context = " ".join(before)
            if before:
                text = m.context + " it"
                m.reference = (m.kind == "object" and any(c.kind == "object" for c in chosen if c.end <= m.start)
                               and self._closer(text, REFERENCE_PROTOTYPES, STOP_PROTOTYPES + MOVE_PROTOTYPES))
                m.stop = not m.reference and self._closer(text, STOP_PROTOTYPES, MOVE_PROTOTYPES)
                m.leave = m.kind == "room" and self.leaves(text)
        return chosen

    def leaves(self, text: str) -> bool:
        """Whether "<words before a room> it" asks to leave that room (the reader, else prototypes)."""
        if self.reader is not None:
            return self.reader.leave_score(self.embedder.encode([text])[0]) > 0
        return self._closer(text, LEAVE_PROTOTYPES, ENTER_PROTOTYPES)

    @staticmethod
    def _colors(words: list[str], mentions: list[Mention]) -> None:
        taken = {i for m in mentions for i in range(m.start, m.end)}
        for i, w in enumerate(words):
            color = COLOR_SYNONYMS.get(w, w)
            if color not in COLOR_WORDS or i in taken:
                continue
            if any(x in FLOOR_WORDS for x in words[i + 1:i + 3]):
                rooms = [m for m in mentions if m.kind == "room"]
                if rooms:
                    min(rooms, key=lambda m: min(abs(m.start - i), abs(m.end - 1 - i))).floor_color = color
                continue
            after = [m for m in mentions if m.kind == "object" and 0 <= m.start - i <= 2]
            before = [m for m in mentions if m.kind == "object" and 0 < i - (m.end - 1) <= 4
                      and not any(o.start > m.start and o.start < i for o in mentions)]
            target = after[0] if after else (before[-1] if before else None)
            if target is not None and not target.color:
                target.color = color

    def is_stop(self, text: str, mentions: list[Mention] | None = None) -> bool:
        """Whether a clause asks to stop: the words before one of its mentions ("halt beside the
        tub"), or the words after the last one ("... and stop"; the whole clause when it names
        nothing: "Wait there"), are closer to stopping
        than to moving (sentence embeddings against short prototypes)."""
        mentions = self.find(text) if mentions is None else mentions
        words = tokens(text)
        tail = [w for w in words[mentions[-1].end:] if w not in CONTEXT_SKIP] \
            if mentions else words
        if any(m.stop for m in mentions):
            return True
        return bool(tail) and self._closer(" ".join(tail), STOP_PROTOTYPES, MOVE_PROTOTYPES)
