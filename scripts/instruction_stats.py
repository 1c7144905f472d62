"""Statistics of generated instructions next to R2R's published figures.

    python -m scripts.instruction_stats --version 2 --per-route 3 --out runs/instruction_stats

Routes come from the procedural splits (every split by default); each route gets ``--per-route``
instructions written with independent generators (R2R has three per path). Reported: distinct
words, mean words, sentences and landmark mentions per instruction, and the share of the most
common sentence shape, where a shape is a sentence with its room, object, colour, number,
direction and ordinal words masked (verbs, prepositions and sentence structure are kept), and
of the most common clause shape (sentences cut at commas, semicolons, 'and', 'then').
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections import Counter
from pathlib import Path

import numpy as np

# Published figures of R2R (Anderson et al., CVPR 2018, Sec. 3): 21,567 instructions over 7,189
# paths (3 per path), 29 words on average, a vocabulary of about 3.1k words (about 1.2k with
# five or more mentions). Sentences and landmarks per instruction are not published there.
R2R_FIGURES = {"instructions": 21567, "paths": 7189, "mean_words": 29.0, "distinct_words": 3100,
               "distinct_words_5plus": 1200}

WORD = re.compile(r"[a-z]+(?:'[a-z]+)?")


def _phrases(version: int) -> dict[str, list[str]]:
    """Slot phrases to mask, longest first, per slot name."""
    from vlnce_gym.episodes.language.lexicon import (
        COLOR_WORDS,
        NUMBER_WORDS,
        OBJECT_NAMES,
        ORDINALS,
        ROOM_NAMES,
    )
    from vlnce_gym.scene.layout import FLOOR_COLORS, ROOM_TYPES
    from vlnce_gym.scene.objects import FURNITURE_CATEGORIES

    if version >= 3:
        from vlnce_gym.episodes.language import lexicon_v3 as v3

        ROOM_NAMES = {**ROOM_NAMES, **{k: v + tuple(n for _, n in v3.ROOM_NAMES_IF_HAS.get(k, ()))
                                       for k, v in v3.ROOM_NAMES.items()}}
        OBJECT_NAMES = {k: v + sum((n for (c, _), n in v3.OBJECT_NAMES_IN_ROOM.items() if c == k), ())
                        + v3.SMALL_OBJECT_NAMES.get(k, ()) + v3.LARGE_OBJECT_NAMES.get(k, ())
                        for k, v in v3.OBJECT_NAMES.items()}
        COLOR_WORDS = v3.COLOR_WORDS
    rooms = {n for v in ROOM_NAMES.values() for n in v} | set(ROOM_TYPES) | {
        "tv room", "television room", "toilet room", "powder room", "library", "work room", "room",
        "area"}
    objects = {n for v in OBJECT_NAMES.values() for n in v} | set(FURNITURE_CATEGORIES)
    colours = {n for v in COLOR_WORDS.values() for n in v} | set(FLOOR_COLORS)
    slots = {"ROOM": rooms, "OBJ": objects, "COLOUR": colours,
             "NUM": set(NUMBER_WORDS), "DIR": {"left", "right"}, "ORD": set(ORDINALS)}
    return {k: sorted(v, key=lambda s: -len(s)) for k, v in slots.items()}


def shape_of(sentence: str, slots: dict[str, list[str]]) -> str:
    """The sentence lower-cased with slot phrases replaced by their slot names."""
    s = " " + " ".join(re.findall(r"[a-z]+(?:'[a-z]+)?|\d+", sentence.lower())) + " "
    s = re.sub(r" \d+ ", " NUM ", s)
    for name, phrases in slots.items():
        pattern = re.compile(r" (?:" + "|".join(re.escape(p) for p in phrases) + r")(?= )")
        s = pattern.sub(" " + name, s)
    return " ".join(s.split())


CLAUSE_SPLIT = re.compile(r",|;|\(|\)| and then | and | then | before you | after that ")


def clauses_of(sentence: str) -> list[str]:
    """A sentence cut at commas, semicolons and the joiners 'and', 'then', 'before you'."""
    return [c.strip() for c in CLAUSE_SPLIT.split(" " + sentence + " ") if c.strip()]


def sentences_of(text: str) -> list[str]:
    """Sentences split at '.', '!' and '?'."""
    return [s.strip() for s in re.split(r"[.!?]+", text) if s.strip()]


def instruction_stats(texts: list[str], slots: dict[str, list[str]]) -> dict:
    """Distinct words, words / sentences / landmarks per instruction, top sentence shape share."""
    words = [WORD.findall(t.lower()) for t in texts]
    vocab = Counter(w for ws in words for w in ws)
    shapes, clause_shapes = Counter(), Counter()
    n_sent, objects, rooms = [], [], []
    for t in texts:
        sents = sentences_of(t)
        n_sent.append(len(sents))
        shaped = [shape_of(s, slots) for s in sents]
        shapes.update(shaped)
        clause_shapes.update(shape_of(c, slots) for s in sents for c in clauses_of(s))
        joined = " ".join(shaped).split()
        objects.append(joined.count("OBJ"))
        rooms.append(joined.count("ROOM"))
    top, top_n = shapes.most_common(1)[0]
    return {
        "instructions": len(texts),
        "distinct_words": len(vocab),
        "distinct_words_5plus": sum(1 for c in vocab.values() if c >= 5),
        "mean_words": float(np.mean([len(w) for w in words])),
        "median_words": float(np.median([len(w) for w in words])),
        "mean_sentences": float(np.mean(n_sent)),
        "object_mentions": float(np.mean(objects)),
        "room_mentions": float(np.mean(rooms)),
        "landmarks": float(np.mean(np.add(objects, rooms))),
        "sentences": int(sum(shapes.values())),
        "distinct_shapes": len(shapes),
        "top_shape": top,
        "top_shape_share": top_n / sum(shapes.values()),
        "top_shapes": shapes.most_common(10),
        "clauses": int(sum(clause_shapes.values())),
        "distinct_clause_shapes": len(clause_shapes),
        "top_clause_shape": clause_shapes.most_common(1)[0][0],
        "top_clause_shape_share": clause_shapes.most_common(1)[0][1] / sum(clause_shapes.values()),
        "top_clause_shapes": clause_shapes.most_common(10),
    }


def generate(version: int, splits: list[str], per_route: int, max_routes: int | None) -> list[str]:
    """``per_route`` instructions for each route of the splits (the episode's own one first)."""
    from vlnce_gym.episodes.language import make_writer
    from vlnce_gym.episodes.splits import SPLITS, EpisodeSource

    texts: list[str] = []
    for name in splits:
        src = EpisodeSource(name, version=version)
        n = len(src) if max_routes is None else min(len(src), max_routes)
        salt = SPLITS[name].salt
        for i in range(n):
            e = src[i]
            texts.append(e.instruction_text)
            house = src.house_of(e)
            goal = house.objects[e.info["goal_object"]["object_id"]]
            path = np.asarray(e.reference_path)[:, :2]
            for k in range(1, per_route):
                rng = np.random.default_rng([salt, house.seed, i, 1000 + k])
                texts.append(make_writer(house, rng, version).write(path, e.start_yaw, goal)[0])
    return texts


def main(argv: list[str] | None = None) -> int:
    """Print (and optionally save) the statistics; exit code 0."""
    p = argparse.ArgumentParser(prog="instruction_stats", description=__doc__.splitlines()[0])
    p.add_argument("--version", type=int, default=2, help="instruction generator version (1, 2 or 3)")
    p.add_argument("--splits", default="train,val_seen,val_unseen,test")
    p.add_argument("--per-route", type=int, default=3, help="instructions per route (R2R: 3)")
    p.add_argument("--max-routes", type=int, default=None, help="first N routes of each split")
    p.add_argument("--out", default=None, help="folder for stats.json and examples.txt")
    p.add_argument("--tokens", action="store_true",
                   help="also WordPiece lengths and [UNK] count (vlnce_gym.tokenizer)")
    args = p.parse_args(argv)
    texts = generate(args.version, [s for s in args.splits.split(",") if s], args.per_route,
                     args.max_routes)
    stats = instruction_stats(texts, _phrases(args.version))
    if args.tokens:
        from vlnce_gym import tokenizer

        ids = tokenizer.encode_batch(texts)
        lengths = (ids != tokenizer.PAD_ID).sum(axis=1)
        stats["wordpiece_tokens_mean"] = float(lengths.mean())
        stats["wordpiece_tokens_max"] = int(lengths.max())
        stats["wordpiece_unknown"] = int((ids == tokenizer.load_tokenizer().unk_token_id).sum())
    stats["version"] = args.version
    stats["r2r_published"] = R2R_FIGURES
    print(json.dumps({k: v for k, v in stats.items() if not k.startswith("top_") or "share" in k
                      or k in ("top_shape", "top_clause_shape")}, indent=1))
    for key in ("top_shapes", "top_clause_shapes"):
        print(key)
        for shape, n in stats[key]:
            print(f"{n:6d}  {shape}")
    if args.out:
        out = Path(args.out)
        out.mkdir(parents=True, exist_ok=True)
        (out / "stats.json").write_text(json.dumps(stats, indent=1) + "\n")
        (out / "examples.txt").write_text("\n".join(texts[:: max(1, len(texts) // 50)]) + "\n")
        (out / "texts.txt").write_text("\n".join(texts) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
