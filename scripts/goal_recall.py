"""How often Cog-GA's instruction processor finds the goal object and room, per generator version.

    python -m scripts.goal_recall --split val_unseen --versions 2,3 --episodes 200

For each episode the processor (``agents.cog_ga.instruction.InstructionProcessor`` without an
LLM: the clause rules and the MiniLM mention finder, as the embedded agent runs it) splits the
instruction; the goal counts as found when the last sub-instruction's 'what' is the goal's
category (``info["goal_object"]``) and its 'where' is the goal's room type (``info["rooms"][-1]``).
Also reported: the goal category (and room) found in any sub-instruction, and the mean number
of sub-instructions. Instructions need not name the goal's room ("exit the laundry room and stop
by the low table"), so the room shares are below what a perfect reader would reach on either
version. The versions share their routes, so the same episode indices pair up. The
episodes come from the shipped split files where a version ships them, else are generated.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path


def load_episodes(split: str, version: int, n: int) -> list:
    """The first ``n`` episodes of a split under a generator version."""
    from vlnce_gym.episodes import benchmark
    from vlnce_gym.episodes.splits import FILE_SPLITS, EpisodeSource

    if version in benchmark.SHIPPED_VERSIONS and split in benchmark.SHIPPED_SPLITS:
        return benchmark.verify_frozen_split(split, version)[:n]
    src = EpisodeSource(split if split in FILE_SPLITS else f"{split}@v{version}")  # a shipped file: its own text
    return [src[i] for i in range(min(n, len(src)))]


def recall(episodes: list, processor) -> dict:
    """Shares of episodes whose last step names the goal object / room / both, per episode too."""
    rows = []
    for e in episodes:
        subs = processor.split(e.instruction_text)
        goal, room = e.info["goal_object"]["category"], e.info["rooms"][-1]
        last = subs[-1]
        rows.append({"episode_id": e.episode_id, "object": last.what == goal, "room": last.where == room,
                     "object_anywhere": any(s.what == goal for s in subs),
                     "room_anywhere": any(s.where == room for s in subs), "steps": len(subs),
                     "what": last.what, "where": last.where, "goal": goal, "goal_room": room})
    n = len(rows)
    share = lambda key: sum(r[key] for r in rows) / n  # noqa: E731
    return {"episodes": n, "object": share("object"), "room": share("room"),
            "both": sum(r["object"] and r["room"] for r in rows) / n,
            "object_anywhere": share("object_anywhere"), "room_anywhere": share("room_anywhere"),
            "steps_mean": sum(r["steps"] for r in rows) / n, "rows": rows}


def main(argv: list[str] | None = None) -> int:
    """Print the shares per version (and save them with --out); exit code 0."""
    p = argparse.ArgumentParser(prog="goal_recall", description=__doc__.splitlines()[0])
    p.add_argument("--split", default="val_unseen")
    p.add_argument("--versions", default="2,3", help="generator versions, comma separated")
    p.add_argument("--episodes", type=int, default=200)
    p.add_argument("--out", default=None, help="JSON file for the shares and per-episode rows")
    p.add_argument("--reading", default=None,
                   help="the agent's reading option: learned (its default), prototypes or a reader file")
    args = p.parse_args(argv)
    try:
        versions = [int(v) for v in args.versions.split(",") if v]
    except ValueError:
        p.error(f"--versions must be comma-separated numbers such as 2,3, got {args.versions!r}.")
    from agents.cog_ga.agent import DEFAULT_READING
    from agents.cog_ga.embeddings import make_embedder
    from agents.cog_ga.instruction import InstructionProcessor
    from agents.cog_ga.mentions import MentionFinder
    from agents.cog_ga.reading import load_reader

    reading = args.reading or DEFAULT_READING
    processor = InstructionProcessor(llm=None, finder=MentionFinder(make_embedder("minilm"), reader=load_reader(reading)))
    out: dict = {"split": args.split, "reading": reading}
    for v in versions:
        t0 = time.time()
        res = recall(load_episodes(args.split, v, args.episodes), processor)
        out[f"v{v}"] = res
        print(f"v{v}: {res['episodes']} episodes, goal object {res['object']:.3f}, goal room "
              f"{res['room']:.3f}, both {res['both']:.3f}; in any step: object {res['object_anywhere']:.3f}, "
              f"room {res['room_anywhere']:.3f}; "
              f"{res['steps_mean']:.2f} steps ({time.time() - t0:.0f} s)", flush=True)
    if len(versions) == 2:
        a, b = (out[f"v{v}"]["rows"] for v in versions)
        for key in ("object", "room"):
            lost = sum(x[key] and not y[key] for x, y in zip(a, b))
            won = sum(y[key] and not x[key] for x, y in zip(a, b))
            out[f"paired_{key}"] = {"only_first": lost, "only_second": won}
            print(f"{key}: found only in v{versions[0]} {lost}, only in v{versions[1]} {won}")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
