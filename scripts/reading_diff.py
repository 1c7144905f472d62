"""Which episodes of a split the learned instruction reading reads differently from the prototypes.

    python -m scripts.reading_diff --split val_unseen --episodes 330 --out runs/reading_diff_val.json

An episode whose steps (text, targets, leave and stop flags) come out the same under both readings
gives the Cog-GA agents the same input at every step, so only the listed episodes can change when
the reading does: a run of the listed ones, with the other episodes' records kept, measures the
change at a fraction of the cost (check it by re-running a few unlisted episodes, which must repeat
their actions). The file lists the indices and, per episode, the last step's target both ways.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
from pathlib import Path

from agents.cog_ga.embeddings import make_embedder
from agents.cog_ga.instruction import InstructionProcessor
from agents.cog_ga.mentions import MentionFinder
from agents.cog_ga.reading import Reader
from agents.runner.records import load_records
from vlnce_gym.episodes.splits import EpisodeSource

FIELDS = ("text", "where", "where_floor", "what", "what_color", "leave", "stop", "is_last")


def steps_of(proc: InstructionProcessor, text: str) -> list[tuple]:
    """The fields of every step the processor splits ``text`` into."""
    return [tuple(getattr(s, f) for f in FIELDS) for s in proc.split(text)]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--split", default="val_unseen")
    p.add_argument("--episodes", type=int, default=330)
    p.add_argument("--reader", default=None, help="reader file (default: the shipped one)")
    add_splice_options(p)
    args = p.parse_args(argv)
    if args.verify:
        return verify(Path(args.out), *map(Path, args.verify))
    src, embedder = EpisodeSource(args.split), make_embedder("minilm")
    before = InstructionProcessor(None, split_with_llm=False, finder=MentionFinder(embedder))
    after = InstructionProcessor(None, split_with_llm=False,
                                 finder=MentionFinder(embedder, reader=Reader.load(args.reader)))
    changed = {}
    for i in range(min(args.episodes, len(src))):
        text = src[i].instruction_text
        a, b = steps_of(before, text), steps_of(after, text)
        if a != b:
            changed[i] = {"before": a[-1][3], "after": b[-1][3], "steps": [len(a), len(b)]}
    Path(args.out).write_text(json.dumps({"split": args.split, "episodes": args.episodes,
                                          "changed": sorted(changed), "details": changed}, indent=1) + "\n")
    print(f"{len(changed)} of {args.episodes} {args.split} episodes are read differently -> {args.out}")
    if args.splice:
        splice(Path(args.out), *map(Path, args.splice), repeats=args.repeats)
    return 0


def add_splice_options(p: argparse.ArgumentParser) -> None:
    """``--out`` (the diff file), ``--splice``, ``--repeats`` and ``--verify``, shared with scripts.offset_diff."""
    p.add_argument("--out", required=True)
    p.add_argument("--splice", nargs=2, metavar=("FROM", "TO"), default=None,
                   help="copy the records (and traces) of the unchanged episodes of run folder FROM into TO, "
                        "except the first --repeats of them, so that resuming TO runs only the changed ones "
                        "and those repeats")
    p.add_argument("--repeats", type=int, default=10)
    p.add_argument("--verify", nargs=2, metavar=("FROM", "TO"), default=None,
                   help="after the run: whether the repeated episodes of TO took FROM's actions (needs --out's file)")


def splice(diff: Path, source: Path, target: Path, repeats: int) -> None:
    """Copy ``source``'s unchanged records (all but the first ``repeats``) and their traces to ``target``."""
    data = json.loads(diff.read_text())
    changed = set(data["changed"])
    old = load_records(source / "episodes.jsonl")
    unchanged = [i for i in sorted(old) if i not in changed and i < data["episodes"]]
    keep = unchanged[repeats:]
    data["repeats"] = unchanged[:repeats]
    diff.write_text(json.dumps(data, indent=1) + "\n")
    if (target / "episodes.jsonl").exists():
        raise SystemExit(f"{target} already holds records; splice into an empty folder.")
    (target / "traces").mkdir(parents=True, exist_ok=True)
    with open(target / "episodes.jsonl", "w") as f:
        for i in keep:
            f.write(json.dumps(old[i]) + "\n")
            trace = old[i].get("trace")
            if trace and (source / trace).is_file():
                shutil.copy(source / trace, target / trace)
    print(f"{len(keep)} records kept in {target}; to run: {len(changed)} changed + {len(data['repeats'])} repeats")


def verify(diff: Path, source: Path, target: Path) -> int:
    """Exit 0 iff every repeated episode took the same actions in both runs."""
    repeats = json.loads(diff.read_text())["repeats"]
    old, new = load_records(source / "episodes.jsonl"), load_records(target / "episodes.jsonl")
    differ = [i for i in repeats if old[i]["actions"] != new[i]["actions"]]
    print(f"{len(repeats) - len(differ)} of {len(repeats)} repeated episodes took the same actions"
          + (f"; differ: {differ}" if differ else ""))
    return 1 if differ else 0


if __name__ == "__main__":
    sys.exit(main())
