"""Fit Cog-GA's learned instruction reading (:mod:`agents.cog_ga.reading`) on train instructions.

    python -m scripts.fit_reading --split train --episodes 3000 --out agents/cog_ga/data/reading.json \
        --check val_unseen --check-episodes 330

Targets come from the split's analysis fields (a generated episode's goal category, its aligned
sub-instructions and the rooms at their ends); agents never read them. ``--check`` reports, on
another split, how often the last step's target is the goal category and how often a room is read
as left or entered rightly, with the prototypes (before) and with the fitted reader.
"""

from __future__ import annotations

import argparse
import collections
import sys

import numpy as np
from tqdm import tqdm

from agents.cog_ga.embeddings import make_embedder
from agents.cog_ga.instruction import InstructionProcessor
from agents.cog_ga.mentions import MentionFinder, candidate_spans, tokens
from agents.cog_ga.reading import GOAL_SCALARS, Reader
from agents.cog_ga.room_model import fit
from scripts.goal_recall import recall
from vlnce_gym.episodes.splits import EpisodeSource


def episodes(split: str, start: int, count: int):
    src = EpisodeSource(split)
    for i in tqdm(range(start, min(start + count, len(src))), desc=split, mininterval=5):
        e = src[i]
        if "goal_object" not in e.info or "sub_paths" not in e.info:
            raise ValueError(f"{split} episode {i} has no goal_object / sub_paths analysis fields; "
                             "fit on a generated split (train).")
        yield e, src.house_of(e).layout


def learn_synonyms(data, finder: MentionFinder, min_count: int, min_precision: float) -> dict[str, str]:
    """Phrases of last sentences whose goal the finder misses, kept when they go with one
    category in ``min_count`` episodes at ``min_precision`` (counted over all episodes)."""
    total, per = collections.Counter(), collections.defaultdict(collections.Counter)
    missed, known = set(), {p for p, _, _ in finder.labels}
    for e, _ in data:
        goal, last = e.info["goal_object"]["category"], e.info["sub_instructions"][-1]
        phrases = {p for _, _, p in candidate_spans(tokens(last))} - known
        for p in phrases:
            total[p] += 1
            per[p][goal] += 1
        if goal not in {m.name for m in finder.find(e.instruction_text)}:
            missed |= phrases
    out = {}
    for p in sorted(missed):
        cat, n = per[p].most_common(1)[0]
        if n >= min_count and n / total[p] >= min_precision and not any(m.kind == "room" for m in finder.find(p)):
            out[p] = cat
    # a word that only modifies a longer name of the same object ("looking" of "looking glass",
    # "spinning" of "spinning chair") is not a name: "keep looking left" names no mirror
    names = list(out.items()) + [(ph, n) for ph, k, n in finder.labels if k == "object"]
    return {p: c for p, c in out.items()
            if " " in p or not any(ph.startswith(p + " ") and n == c for ph, n in names)}


def leave_rows(data, finder: MentionFinder):
    """("<context> it", left?) of every room an aligned sub-instruction names that its path
    leaves (the room at its start, not at its end) or enters (at its end, not at its start)."""
    texts, ys = [], []
    for e, layout in data:
        path = e.reference_path
        for sub, (a, b) in zip(e.info["sub_instructions"], e.info["sub_paths"]):
            rooms = [layout.room_at(*path[min(k, len(path) - 1)][:2]) for k in (a, b)]
            start, end = (r.room_type if r else None for r in rooms)
            for m in finder.find(sub):
                if m.kind != "room" or not m.context or (m.name == start) == (m.name == end):
                    continue
                texts.append(f"{m.context} it")
                ys.append(int(m.name == start))
    return texts, np.asarray(ys)


def goal_data(data, proc: InstructionProcessor):
    """Goal-mention rows of every instruction, with their labels and the episode they belong to."""
    xs, ys, groups = [], [], []
    for k, (e, _) in enumerate(data):
        proc.split(e.instruction_text)
        rows, mentions = proc.goal_rows()
        goal = e.info["goal_object"]["category"]
        for row, m in zip(rows, mentions):
            xs.append(row)
            ys.append(int(m.name == goal))
            groups.append(k)
    return np.asarray(xs), np.asarray(ys), np.asarray(groups)


def binary(x: np.ndarray, y: np.ndarray, free: int, l2: float) -> np.ndarray:
    """Logistic-regression weights (the log-odds of class 1) by the softmax fit."""
    w = fit(x, y, 2, l2=l2, free=free)
    return w[1] - w[0]


def check(split: str, count: int, reader: Reader, embedder) -> dict:
    """Goal and leave accuracy on ``split`` with the prototypes and with ``reader``."""
    data = list(episodes(split, 0, count))
    out = {}
    for name, finder in (("prototypes", MentionFinder(embedder)), ("learned", MentionFinder(embedder, reader=reader))):
        proc = InstructionProcessor(None, split_with_llm=False, finder=finder)
        goal = recall([e for e, _ in data], proc)["object"]
        texts, ys = leave_rows(data, finder)
        flags = [finder.leaves(t) for t in texts]
        out[name] = {"goal": round(goal, 3),
                     "leave": round(float(np.mean(np.asarray(flags) == ys.astype(bool))), 3), "rooms": int(len(ys))}
    return {"split": split, "episodes": len(data), **out}


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--split", default="train")
    p.add_argument("--start", type=int, default=0)
    p.add_argument("--episodes", type=int, default=3000)
    p.add_argument("--min-count", type=int, default=5)
    p.add_argument("--min-precision", type=float, default=0.9)
    p.add_argument("--l2", type=float, default=1e-3)
    p.add_argument("--out", required=True)
    p.add_argument("--check", default=None, help="split to report accuracies on (e.g. val_unseen)")
    p.add_argument("--check-episodes", type=int, default=330)
    args = p.parse_args(argv)
    embedder = make_embedder("minilm")
    data = list(episodes(args.split, args.start, args.episodes))
    synonyms = learn_synonyms(data, MentionFinder(embedder), args.min_count, args.min_precision)
    dim = embedder.encode(["it"]).shape[1]
    reader = Reader(type(embedder).__name__, np.zeros(dim + 1), np.zeros(2 * dim + len(GOAL_SCALARS)), synonyms)
    finder = MentionFinder(embedder, reader=reader)
    texts, ys = leave_rows(data, finder)
    xs = embedder.encode(texts)
    reader.leave_weights = binary(np.hstack([xs, np.ones((len(xs), 1))]), ys, 1, args.l2)
    gx, gy, _ = goal_data(data, InstructionProcessor(None, split_with_llm=False, finder=finder))
    reader.goal_weights = binary(gx, gy, len(GOAL_SCALARS), args.l2)
    reader.fitted_on = {"split": args.split, "episodes": [args.start, args.start + len(data)],
                        "leave_rows": int(len(ys)), "goal_rows": int(len(gy)), "synonyms": len(synonyms),
                        "min_count": args.min_count, "min_precision": args.min_precision, "l2": args.l2}
    if args.check:
        reader.fitted_on["check"] = check(args.check, args.check_episodes, reader, embedder)
    reader.save(args.out)
    print(reader.fitted_on)
    return 0


if __name__ == "__main__":
    sys.exit(main())
