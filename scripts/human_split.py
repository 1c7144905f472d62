"""The hand-written split: route sheets to write from, then the json.gz files built from the text.

    python -m scripts.human_split sheets --split val_unseen --episodes 0:150 --out /tmp/sheets
    python -m scripts.human_split build
    python -m scripts.human_split stats

``sheets`` writes, per episode, a top-down PNG (rooms, labelled furniture, reference path in
green, start pose in red, goal star) and a factual text summary of the route (rooms in order with
floor colours, turns, furniture near the path with its side, what the start pose faces, the goal's
surroundings). It never shows the generator's instruction, so the hand-written wording is
independent of it. This is dataset construction, so it reads the house and episode internals.

``build`` reads ``vlnce_gym/data/human/instructions.jsonl`` (written by hand, one line per
episode) and writes, for each source split, ``<split>_human.json.gz`` (same routes, the
hand-written text) and ``<split>_human_generated.json.gz`` (same episodes, generated text), plus
``SHA256SUMS``.
"""

from __future__ import annotations

import argparse
import copy
import gzip
import hashlib
import json
import sys
from pathlib import Path

import numpy as np

HUMAN_DIR = Path(__file__).resolve().parents[1] / "vlnce_gym" / "data" / "human"
NEAR_PATH = 1.5  # metres: furniture this close to the path goes on the sheet
CORNER_DEG = 30.0  # a heading change over this many degrees inside a room is a turn
SOURCE_VERSION = 2  # the shipped files hold v2 episodes and v2 twins (v2 was the benchmark when they were built)


def _turn_word(deg: float) -> str:
    a = abs(deg)
    if a < CORNER_DEG:
        return "straight"
    if a > 140:
        return "around"
    strength = "slight " if a < 60 else ("sharp " if a > 115 else "")
    return strength + ("left" if deg > 0 else "right")


def _wrap_deg(a: float) -> float:
    return float((a + 180.0) % 360.0 - 180.0)


def _headings(path: np.ndarray) -> np.ndarray:
    d = np.diff(path, axis=0)
    h = np.degrees(np.arctan2(d[:, 1], d[:, 0]))
    return np.append(h, h[-1]) if len(h) else np.zeros(1)


def _corners(path: np.ndarray, window: int = 3) -> list[tuple[int, float]]:
    """(path index, signed turn in degrees, + = left) where the path bends."""
    h = _headings(path)
    n = len(path)
    change = np.array([_wrap_deg(h[min(n - 1, i + window)] - h[max(0, i - window)]) for i in range(n)])
    out: list[tuple[int, float]] = []
    i = 0
    while i < n:
        if abs(change[i]) >= CORNER_DEG:
            j = i
            same_way = np.sign(change[i])
            while j + 1 < n and abs(change[j + 1]) >= CORNER_DEG and np.sign(change[j + 1]) == same_way:
                j += 1
            k = i + int(np.argmax(np.abs(change[i:j + 1])))
            total = _wrap_deg(h[min(n - 1, j + window)] - h[max(0, i - window)])
            out.append((k, total))
            i = j + 1
        else:
            i += 1
    return out


def _side(path: np.ndarray, i: int, xy: np.ndarray) -> str:
    h = np.radians(_headings(path)[min(i, len(path) - 1)])
    v = xy - path[i]
    cross = np.cos(h) * v[1] - np.sin(h) * v[0]
    ahead = np.cos(h) * v[0] + np.sin(h) * v[1]
    if abs(cross) < 0.35 and ahead > 0:
        return "ahead"
    return "left" if cross > 0 else "right"


def _room_label(house, room_id: int) -> str:
    r = house.rooms[room_id]
    same = [x for x in house.rooms if x.room_type == r.room_type]
    tag = f" #{same.index(r) + 1} of {len(same)}" if len(same) > 1 else ""
    return f"{r.room_type}{tag} ({r.floor_color} floor, {r.x1 - r.x0:.1f}x{r.y1 - r.y0:.1f} m)"


def _obj(o) -> str:
    return f"{o.color_name} {o.category}"


def route_sheet(house, episode) -> str:
    """The factual text summary of one episode's route (no instruction text)."""
    from vlnce_gym.episodes.instructions import path_rooms

    path = np.asarray(episode.reference_path, dtype=float)[:, :2]
    grid = house.grid()
    rooms = path_rooms(grid.room_of(path))
    yaw = np.degrees(episode.start_yaw)
    h = _headings(path)
    first = _wrap_deg(float(np.degrees(np.arctan2(*(path[min(4, len(path) - 1)] - path[0])[::-1]))) - yaw)
    start = np.asarray(path[0])
    faced = []
    for o in house.objects:
        v = np.asarray(o.position) - start
        ang = _wrap_deg(np.degrees(np.arctan2(v[1], v[0])) - yaw)
        if abs(ang) < 35 and np.linalg.norm(v) < 5 and o.room_id == rooms[0].room_id:
            faced.append((float(np.linalg.norm(v)), _obj(o)))
    faced_txt = (", ".join(f"{n} {d:.1f} m" for d, n in sorted(faced)[:3])
                 or "nothing near (wall/open floor)")
    events: list[tuple[int, str]] = []
    for k, seg in enumerate(rooms[1:], start=1):
        a = h[max(0, seg.start - 6)] if seg.start >= 6 else h[0]
        b = h[min(len(h) - 1, seg.start + 5)]
        events.append((seg.start, f"ENTER {_room_label(house, seg.room_id)} from the door, "
                                  f"turn {_turn_word(_wrap_deg(b - a))}"))
    for i, t in _corners(path):
        r = int(grid.room_of(path[i:i + 1])[0])
        where = house.rooms[r].room_type if r >= 0 else "doorway"
        events.append((i, f"turn {_turn_word(t)} ({t:+.0f} deg) in {where}"))
    goal_obj = episode.info.get("goal_object", {}).get("object_id")
    path_room = grid.room_of(path)
    for o in house.objects:
        d = np.linalg.norm(path - np.asarray(o.position), axis=1)
        d[path_room != o.room_id] = np.inf  # furniture behind a wall is not passed
        i = int(np.argmin(d))
        if d[i] < NEAR_PATH and o.object_id != goal_obj:
            side = _side(path, i, np.asarray(o.position))
            events.append((i, f"pass {_obj(o)} on the {side} ({d[i]:.1f} m)"))
    events.sort(key=lambda e: e[0])
    goal = episode.goal_position[:2]
    near = sorted(((float(np.linalg.norm(np.asarray(o.position) - goal)), o) for o in house.objects
                   if o.room_id == rooms[-1].room_id), key=lambda t: t[0])
    gobj = next((o for o in house.objects if o.object_id == goal_obj), None)
    lines = [
        f"EPISODE {episode.episode_id}  {episode.scene_id}  "
        f"path {episode.info.get('reference_length', 0):.1f} m, "
        f"rooms: " + " -> ".join(f"{house.rooms[r.room_id].room_type}({house.rooms[r.room_id].floor_color})"
                                 for r in rooms),
        f"START in {_room_label(house, rooms[0].room_id)}; facing: {faced_txt}; first move: turn "
        f"{_turn_word(first)} ({first:+.0f} deg)",
    ]
    run = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(path, axis=0), axis=1))])
    lines += [f"  @{run[i]:4.1f}m {t}" for i, t in events]
    lines.append(f"GOAL in {_room_label(house, rooms[-1].room_id)}; stop by "
                 f"{_obj(gobj) if gobj else '?'}; nearest: "
                 + ", ".join(f"{_obj(o)} {d:.1f} m" for d, o in near[:4]))
    return "\n".join(lines)


def write_sheets(split: str, indices: list[int], out: Path, png: bool = True) -> None:
    """Write ``<split>_<i>.txt`` (and ``.png``) for every index."""
    import cv2

    from vlnce_gym.episodes.splits import EpisodeSource
    from vlnce_gym.sensors.topdown import draw_topdown

    source = EpisodeSource(f"{split}@v{SOURCE_VERSION}")
    out.mkdir(parents=True, exist_ok=True)
    for i in indices:
        ep = source[i]
        house = source.house_of(ep)
        (out / f"{split}_{i:03d}.txt").write_text(route_sheet(house, ep) + "\n")
        if png:
            ref = np.asarray(ep.reference_path)[:, :2]
            pose = np.array([ep.start_position[0], ep.start_position[1], ep.start_yaw])
            img = draw_topdown(house, ep, ref[:1], pose, None, object_labels=True, scale=40)
            cv2.imwrite(str(out / f"{split}_{i:03d}.png"), img[:, :, ::-1])


def load_instructions(path: Path = HUMAN_DIR / "instructions.jsonl") -> list[dict]:
    """The hand-written records, in file order."""
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    for r in rows:
        missing = {"split", "episode_index", "episode_id", "instruction"} - set(r)
        if missing:
            raise ValueError(f"{path}: record {r} lacks {sorted(missing)}; add them.")
    return rows


def _episode_file_bytes(episodes, vocab: list[str]) -> bytes:
    """The R2R-VLNCE json.gz bytes of ``write_episodes``, but reproducible (no gzip time stamp)."""
    doc = {"episodes": [e.to_dict() for e in episodes],
           "instruction_vocab": {"word_list": list(vocab), "num_vocab": len(vocab),
                                 "UNK_INDEX": 1, "PAD_INDEX": 0}}
    return gzip.compress(json.dumps(doc, sort_keys=True).encode("utf-8"), compresslevel=9, mtime=0)


def build(out: Path = HUMAN_DIR) -> dict[str, str]:
    """Write the human and paired generated json.gz files and their checksums."""
    from vlnce_gym.episodes.instructions import VOCAB, encode
    from vlnce_gym.episodes.splits import EpisodeSource

    rows = load_instructions()
    sums: dict[str, str] = {}
    for split in sorted({r["split"] for r in rows}):
        source = EpisodeSource(f"{split}@v{SOURCE_VERSION}")
        human, generated = [], []
        for r in (r for r in rows if r["split"] == split):
            ep = source[int(r["episode_index"])]
            if ep.episode_id != r["episode_id"]:
                raise ValueError(f"{split} episode {r['episode_index']} has id {ep.episode_id}, "
                                 f"the record says {r['episode_id']}; fix the record.")
            ep = copy.deepcopy(ep)
            ep.info["source_split"] = split
            ep.info["source_index"] = int(r["episode_index"])
            ep.info.pop("sub_instructions", None)  # those describe the generated text
            generated.append(copy.deepcopy(ep))
            text = " ".join(r["instruction"].split())
            ep.instruction = {"instruction_text": text, "instruction_tokens": encode(text)}
            ep.info["author_note"] = r.get("note", "")
            human.append(ep)
        for name, eps in ((f"{split}_human", human), (f"{split}_human_generated", generated)):
            path = out / f"{name}.json.gz"
            data = _episode_file_bytes(eps, VOCAB)
            path.write_bytes(data)
            sums[path.name] = hashlib.sha256(data).hexdigest()
    (out / "SHA256SUMS").write_text("".join(f"{h}  {n}\n" for n, h in sorted(sums.items())))
    return sums


def text_statistics(texts: list[str]) -> dict:
    """Words, sentences, vocabulary and out-of-vocabulary share of a list of instructions."""
    import re

    from vlnce_gym.episodes.instructions import WORD_TO_ID

    words = [re.findall(r"[a-z']+", t.lower()) for t in texts]
    n = np.array([len(w) for w in words])
    sentences = np.array([max(1, len(re.findall(r"[.!?]+(?:\s|$)", t.strip() + " "))) for t in texts])
    vocab = {w for ws in words for w in ws}
    unk = sum(w not in WORD_TO_ID for ws in words for w in ws) / max(1, int(n.sum()))
    return {"instructions": len(texts), "words_mean": float(n.mean()), "words_median": float(np.median(n)),
            "words_min": int(n.min()), "words_max": int(n.max()), "sentences_mean": float(sentences.mean()),
            "vocabulary": len(vocab), "words_outside_v1_vocab": float(unk)}


def statistics() -> dict[str, dict]:
    """:func:`text_statistics` of every shipped file."""
    from vlnce_gym.episodes.schema import read_episodes
    from vlnce_gym.episodes.splits import FILE_SPLITS

    texts = {name: [e.instruction_text for e in read_episodes(path)]
             for name, path in sorted(FILE_SPLITS.items())}
    out = {name: text_statistics(t) for name, t in texts.items()}
    out["all_human"] = text_statistics(texts["val_unseen_human"] + texts["test_human"])
    out["all_generated"] = text_statistics(texts["val_unseen_human_generated"]
                                           + texts["test_human_generated"])
    return out


def _range(text: str) -> list[int]:
    a, _, b = text.partition(":")
    return list(range(int(a), int(b))) if b else [int(a)]


def main(argv: list[str] | None = None) -> int:
    """CLI: ``sheets`` or ``build``."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = p.add_subparsers(dest="cmd", required=True)
    s = sub.add_parser("sheets", help="write route sheets to write instructions from")
    s.add_argument("--split", required=True)
    s.add_argument("--episodes", default="0:150", help="A:B (range) or one index")
    s.add_argument("--out", type=Path, required=True)
    s.add_argument("--no-png", action="store_true")
    sub.add_parser("build", help="write the json.gz files from instructions.jsonl")
    sub.add_parser("stats", help="print words, sentences and vocabulary of the shipped files")
    args = p.parse_args(argv)
    if args.cmd == "sheets":
        write_sheets(args.split, _range(args.episodes), args.out, png=not args.no_png)
    elif args.cmd == "stats":
        print(json.dumps(statistics(), indent=1))
    else:
        for name, h in build().items():
            print(f"{h}  {name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
