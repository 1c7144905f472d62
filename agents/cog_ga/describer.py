"""Scene describer: for each candidate waypoint, a 'what' channel (landmark objects seen toward it)
and a 'where' channel (the room type there), in the paper's format
"In (direction), See (objects), Is (room type)".

The default :class:`SemanticDescriber` reads only the observation: the semantic and depth views
toward the candidate, object colours from the RGB pixels, and a room type inferred from what
the views show: by the learned room classifier (``rooms="learned"``, the agent's default:
:mod:`agents.cog_ga.room_model`, fitted on train houses by ``scripts/fit_room_model.py``) or by
the prior P(object | room) counted over train-split observations (``rooms="prior"``:
``agents/cog_ga/data/room_prior.json``, written by ``scripts/fit_room_prior.py``); never the
house's room labels at run time, never the scene generator's tables. :class:`ImageDescriber` asks a vision
LLM about the RGB view instead, for RGB-only use.
"""

from __future__ import annotations

import base64
import functools
import io
import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from agents.cog_ga.room_model import candidate_input, feature_names
from agents.cog_ga.room_model import features as room_features
from vlnce_gym.candidates import valid_mask

DIRECTIONS = ("Front", "Left Front", "Left", "Left Rear", "Behind", "Right Rear", "Right", "Right Front")
_STRUCTURE = {"void", "wall", "floor", "ceiling"}
DATA = Path(__file__).parent / "data"
RENDERED_COLORS = DATA / "rendered_colors.json"
ROOM_PRIOR = DATA / "room_prior.json"


@functools.lru_cache(maxsize=2)
def load_vocabulary(path: str | None = None) -> dict:
    """The learned room prior and the env's names (categories by semantic id, rooms, colours).

    Written by ``python -m scripts.fit_room_prior`` from train-split observations; the agent reads
    nothing of the scene generator itself.
    """
    file = Path(path) if path else ROOM_PRIOR
    try:
        data = json.loads(file.read_text())
        for key in ("categories", "rooms", "colors", "counts"):
            data[key]
    except (OSError, KeyError, ValueError, TypeError) as err:
        raise ValueError(f"cannot read Cog-GA's room prior from {file} ({err}); rebuild it with "
                         "`python -m scripts.fit_room_prior --split train`.") from None
    return data


_VOCAB = load_vocabulary()
CATEGORIES: tuple[str, ...] = tuple(_VOCAB["categories"])  # index = obs["semantic"] id
ROOM_NAMES: tuple[str, ...] = tuple(_VOCAB["rooms"])
OBJECT_NAMES: tuple[str, ...] = tuple(c for c in CATEGORIES if c not in _STRUCTURE)
COLOR_WORDS: tuple[str, ...] = tuple(_VOCAB["colors"])


@functools.lru_cache(maxsize=4)
def color_palettes(which: str = "rendered") -> tuple[dict, dict]:
    """(floor palette, object palette): word -> sRGB in [0, 1].

    "material" is what the scene asks the renderer to draw (kept in the prior file as a
    comparison); "rendered" (the default) is the mean colour the raster renderer actually draws
    for each word under the houses' lights, fitted on the train split by
    ``python -m scripts.color_naming --fit`` (floor naming 33% -> 100%, furniture 29% -> 78% on
    val_unseen); any other value is a path to such a file.
    """
    if which == "material":
        mat = _VOCAB.get("material_colors", {})
        return ({w: tuple(v) for w, v in mat.get("floor", {}).items()},
                {w: tuple(v) for w, v in mat.get("object", {}).items()})
    path = RENDERED_COLORS if which == "rendered" else Path(which)
    try:
        data = json.loads(path.read_text())
        return ({w: tuple(v) for w, v in data["floor"].items()},
                {w: tuple(v) for w, v in data["object"].items()})
    except (OSError, KeyError, ValueError, AttributeError) as err:
        raise ValueError(f"cannot read a colour palette from {path} ({err}); pass colors='material', "
                         "'rendered' or a file written by `python -m scripts.color_naming --fit`.") from None


def direction_name(heading: float) -> str:
    """One of the 8 directions for a heading relative to the agent (radians, + = left)."""
    k = int(np.round(float(heading) / (np.pi / 4))) % 8
    return DIRECTIONS[k]


def direction_index(heading: float) -> int:
    """1-8 (Front = 1, counter-clockwise), the paper's place-edge direction weight."""
    return DIRECTIONS.index(direction_name(heading)) + 1


def _room_prior(counts: dict, alpha: float = 1.0) -> tuple[np.ndarray, dict[str, int]]:
    """log P(object | room) counted over train observations (add-``alpha`` smoothing).

    ``counts[category][room]`` is how many object regions of that category were seen in that
    room (``scripts/fit_room_prior.py``). A room with no objects counted (hallways) gets the
    uniform likelihood. Doors are everywhere and give no evidence either way.
    """
    cats = list(OBJECT_NAMES)
    index = {c: i for i, c in enumerate(cats)}
    n = np.zeros((len(ROOM_NAMES), len(cats)))
    for c, rooms in counts.items():
        for room, k in rooms.items():
            if c in index and room in ROOM_NAMES:
                n[ROOM_NAMES.index(room), index[c]] += float(k)
    n[:, index["door"]] = 0.0
    p = (n + alpha) / (n.sum(axis=1, keepdims=True) + alpha * len(cats))
    return np.log(p), index


_LOG_PRIOR, _CAT_INDEX = _room_prior(_VOCAB["counts"])


def infer_room(objects: list[str], min_evidence: float = 0.6) -> str:
    """The most likely room type for a set of visible object categories ('unknown' if unclear).

    'unknown' when nothing telling is visible or the best room is less than ``1 + min_evidence``
    times as likely as the runner-up (:func:`room_probabilities`, each category counted once).
    """
    if not any(o in _CAT_INDEX and o != "door" for o in objects):
        return "unknown"
    probs = room_probabilities(list(dict.fromkeys(objects)))
    first, second = sorted(probs.values(), reverse=True)[:2]
    if first < (1 + min_evidence) * second:
        return "unknown"
    return max(probs, key=probs.get)


def room_probabilities(objects: list[str], weights: list[float] | None = None) -> dict[str, float]:
    """P(room type | visible objects) under the learned prior (uniform over rooms a priori)."""
    score = np.zeros(len(ROOM_NAMES))
    for k, o in enumerate(objects):
        if o in _CAT_INDEX and o != "door":
            score += (1.0 if weights is None else weights[k]) * _LOG_PRIOR[:, _CAT_INDEX[o]]
    p = np.exp(score - score.max())
    p /= p.sum()
    return {r: float(v) for r, v in zip(ROOM_NAMES, p)}


def nearest_color(rgb: np.ndarray, palette: dict[str, tuple[float, float, float]]) -> str:
    """Name of the palette colour closest to a mean sRGB colour in [0, 1] (brightness-tolerant)."""
    v = np.asarray(rgb, dtype=float)
    best, best_d = "", np.inf
    for name, ref in palette.items():
        r = np.asarray(ref)
        # compare chroma and brightness separately: lighting scales brightness more than hue
        d = np.linalg.norm(v / (v.sum() + 1e-6) - r / (r.sum() + 1e-6)) * 3 + abs(v.mean() - r.mean())
        if d < best_d:
            best, best_d = name, d
    return best


@dataclass
class WaypointDescription:
    """What the describer says about one candidate waypoint."""

    index: int  # candidate index (action = index + 1)
    heading: float
    distance: float
    direction: str
    objects: list[str] = field(default_factory=list)  # 'what': nearest first, colour-qualified
    categories: list[str] = field(default_factory=list)
    object_depth: dict[str, float] = field(default_factory=dict)  # category -> nearest metres
    room: str = "unknown"  # 'where'
    room_probs: dict[str, float] = field(default_factory=dict)  # P(room type | objects toward it)
    features: np.ndarray | None = field(default=None, repr=False)  # the room model's input (room_model.features)
    floor_color: str = ""

    def text(self, with_distance: bool = False) -> str:
        """'In Left Front, See: red sofa, tv, Is: living room'."""
        see = ", ".join(self.objects[:5]) if self.objects else "nothing in particular"
        where = self.room if self.room != "unknown" else "unknown room"
        head = f"In {self.direction}" + (f" ({self.distance:.2f} m)" if with_distance else "")
        return f"{head}, See: {see}, Is: {where}"


class SemanticDescriber:
    """Describes candidates from the semantic + depth + RGB views (no privileged labels)."""

    def __init__(self, hfov_deg: float = 90.0, window_deg: float = 40.0, max_range: float = 6.0,
                 min_pixels: float = 0.004, colors: str = "rendered", rooms: str = "prior") -> None:
        """Angular window around each candidate, depth range, the smallest object share kept, the
        colour palettes (see :func:`color_palettes`) and the room inference: "prior" (the learned
        P(object | room), :func:`infer_room`), "learned" (the shipped room classifier,
        :mod:`agents.cog_ga.room_model`) or the path of a room model file."""
        self.floor_palette, self.object_palette = color_palettes(colors)
        self.room_model = None
        if rooms != "prior":
            from agents.cog_ga.room_model import RoomModel

            self.room_model = RoomModel.load(None if rooms == "learned" else rooms)
            if self.room_model.names != feature_names(OBJECT_NAMES):
                raise ValueError("the room model's features do not match this describer's categories (fitted "
                                 "with another room prior); fit it again with `python -m scripts.fit_room_model`.")
        self.hfov = np.deg2rad(hfov_deg)
        self.window = np.deg2rad(window_deg)
        self.max_range = max_range
        self.min_pixels = min_pixels

    def _columns(self, heading: float, num_views: int, width: int) -> tuple[int, np.ndarray]:
        step = 2 * np.pi / num_views
        j = int(np.round(heading / step)) % num_views
        offset = float(np.angle(np.exp(1j * (heading - j * step))))
        f = (width / 2) / np.tan(self.hfov / 2)
        cols = np.arange(width)
        ang = np.arctan((width / 2 - cols - 0.5) / f)  # + = left of the view's centre
        return j, np.abs(ang - offset) <= self.window / 2

    def describe_direction(self, obs: dict, heading: float, distance: float, index: int,
                           here: np.ndarray | None = None) -> WaypointDescription:
        """The description toward one heading (``here``: the agent's place's room features, for
        the learned room model; computed from ``obs`` when not given)."""
        sem, depth, rgb = obs["semantic"], obs["depth"][..., 0], obs["rgb"]
        j, cols = self._columns(heading, sem.shape[0], sem.shape[2])
        s, d, c = sem[j][:, cols], depth[j][:, cols], rgb[j][:, cols].astype(float) / 255.0
        near = (d > 0) & (d < max(self.max_range, distance + 2.0))
        total = float(s.size)
        found: list[tuple[float, str, str]] = []  # (nearest depth, category, colour), nearest first
        for cid in np.unique(s[near]):
            name = CATEGORIES[int(cid)] if 0 <= cid < len(CATEGORIES) else "void"
            if name in _STRUCTURE:
                continue
            m = near & (s == cid)
            if m.sum() / total < self.min_pixels:
                continue
            color = nearest_color(c[m].mean(axis=0), self.object_palette) if name != "door" else ""
            found.append((float(d[m].min()), name, color))
        found.sort()
        desc = WaypointDescription(index, float(heading), float(distance), direction_name(heading))
        for dist, name, color in found:
            desc.objects.append(f"{color} {name}".strip())
            desc.categories.append(name)
            desc.object_depth[name] = round(dist, 2)
        if here is None:
            here = self.describe_here(obs).features
        desc.features = candidate_input(room_features([(dist, n) for dist, n, _ in found], distance, d[d > 0],
                                                      OBJECT_NAMES), here)
        if self.room_model is not None:
            desc.room, desc.room_probs = self.room_model.candidate.room(desc.features)
        else:  # the room a candidate leads into: objects around and beyond its end count most
            close = [(n, 1.0 if dist >= distance - 0.75 else 0.4) for dist, n, _ in found if dist < distance + 3.0]
            desc.room = infer_room([n for n, w in close if w == 1.0] or [n for n, _ in close] or desc.categories)
            desc.room_probs = room_probabilities([n for n, _ in close], [w for _, w in close])
        floor = near & (s == CATEGORIES.index("floor")) & (np.abs(d - distance) < 1.5)
        if floor.sum() > 20:
            desc.floor_color = nearest_color(c[floor].mean(axis=0), self.floor_palette)
        return desc

    def describe(self, obs: dict, here: WaypointDescription | None = None) -> list[WaypointDescription]:
        """One description per valid candidate (``here``: :meth:`describe_here` of the same ``obs``,
        when the caller has it already; computed otherwise)."""
        if "semantic" not in obs or "depth" not in obs:
            raise ValueError("SemanticDescriber needs the semantic and depth views: keep "
                             "sensor.semantic and sensor.depth on, or use ImageDescriber (vision LLM).")
        out = []
        here = (here or self.describe_here(obs)).features
        for i, ((h, dist, _), ok) in enumerate(zip(obs["candidates"], valid_mask(obs["candidates"]), strict=True)):
            if ok:
                out.append(self.describe_direction(obs, float(h), float(dist), i, here))
        return out

    def describe_here(self, obs: dict, radius: float = 3.0) -> WaypointDescription:
        """The agent's own surroundings over every view.

        ``categories`` are the objects within ``radius`` metres, most pixels first (they give the
        room); ``object_depth`` is every visible category's nearest depth (5th percentile, at
        least 4 pixels), at any range: the planner's STOP and completion checks read it.
        """
        sem, depth = obs["semantic"], obs["depth"][..., 0]
        valid = depth > 0
        near = valid & (depth < radius)
        counts: dict[str, float] = {}
        nearest: dict[str, float] = {}
        for cid in np.unique(sem):
            name = CATEGORIES[int(cid)] if 0 <= cid < len(CATEGORIES) else "void"
            if name in _STRUCTURE:
                continue
            here = sem == cid
            if (near & here).any():
                counts[name] = float((near & here).sum())
            m = valid & here
            if m.sum() >= 4:
                nearest[name] = float(np.percentile(depth[m], 5))
        cats = sorted(counts, key=counts.get, reverse=True)
        desc = WaypointDescription(-1, 0.0, 0.0, "Here", list(cats), list(cats), nearest)
        desc.features = room_features(sorted((v, k) for k, v in nearest.items()), 0.0, depth[valid][::7], OBJECT_NAMES)
        if self.room_model is not None:
            desc.room, desc.room_probs = self.room_model.here.room(desc.features)
        else:
            desc.room = infer_room(cats)
        return desc


class ImageDescriber:
    """Asks a vision LLM (through the same backends) about the RGB view toward each candidate.

    Use with a backend whose model accepts images (``openai:<vision model>``); one call per
    candidate, so it is costly. The answer is parsed as "See: a, b, c; Is: room".
    """

    def __init__(self, llm, hfov_deg: float = 90.0) -> None:
        """Bind the backend."""
        self.llm = llm
        self.sem = SemanticDescriber(hfov_deg)

    @staticmethod
    def _data_url(image: np.ndarray) -> str:
        from PIL import Image

        buf = io.BytesIO()
        Image.fromarray(image).save(buf, format="PNG")
        return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode()

    def describe(self, obs: dict) -> list[WaypointDescription]:
        """One description per valid candidate, from the view that contains it."""
        out = []
        views = obs["rgb"].shape[0]
        for i, ((h, dist, _), ok) in enumerate(zip(obs["candidates"], valid_mask(obs["candidates"]), strict=True)):
            if not ok:
                continue
            j = int(np.round(h / (2 * np.pi / views))) % views
            msg = [{"role": "user", "content": [
                {"type": "text", "text": "List the main objects in this picture and the room type. "
                                         "Answer exactly as 'See: obj1, obj2; Is: room'."},
                {"type": "image_url", "image_url": {"url": self._data_url(obs["rgb"][j])}}]}]
            text = self.llm.complete(msg, max_tokens=48).text
            see, _, room = text.partition("Is:")
            objects = [o.strip(" .;") for o in see.replace("See:", "").split(",") if o.strip(" .;")]
            d = WaypointDescription(i, float(h), float(dist), direction_name(h), objects, objects)
            d.room = room.strip(" .;").lower() or "unknown"
            out.append(d)
        return out
