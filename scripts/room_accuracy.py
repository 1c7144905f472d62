"""How often the describer's room ("Is <room>") is the room a candidate waypoint lies in.

Reads a run record with traces (``runs/eval/<name>/<agent>``: each step's descriptions and the
candidates offered in world coordinates) and the procedural houses' own room labels (analysis
only: agents never see them). The 'where' channel is all the planner knows of rooms it has not
entered, so this bounds how well any planner can follow "go to the kitchen"::

    python -m scripts.room_accuracy runs/eval/val150_wcal/cog-ga
"""

from __future__ import annotations

import argparse
import json
import re
import sys
from collections import Counter
from pathlib import Path

import numpy as np

_LINE = re.compile(r"\((?P<dist>[\d.]+) m\).*Is: (?P<room>[a-z ]+)$")


def step_pairs(pose: list[float], offered: list[list[float]], descriptions: list[str]) -> list[tuple[list[float], str]]:
    """(candidate end xy, described room) for each description, matched to the offered candidate
    whose distance from the agent is nearest the one the description states."""
    ends = np.asarray([c for c in offered if c is not None], float).reshape(-1, 2)  # None: an invalid candidate
    dists = np.linalg.norm(ends - np.asarray(pose[:2], float), axis=1)
    out = []
    for text in descriptions:
        m = _LINE.search(text)
        if m is None or not len(ends):
            continue
        k = int(np.argmin(np.abs(dists - float(m["dist"]))))
        out.append((ends[k].tolist(), "unknown" if m["room"] == "unknown room" else m["room"]))
    return out


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("run", help="an agent's record folder with traces (episodes.jsonl, traces/)")
    p.add_argument("--split", default=None, help="the run's split (default: from run.json)")
    args = p.parse_args(argv)
    from scripts.fit_room_model import score
    from vlnce_gym.episodes.splits import EpisodeSource

    run = Path(args.run)
    if not (run / "episodes.jsonl").exists():
        print(f"room_accuracy: {run} has no episodes.jsonl; pass an agent's record folder.", file=sys.stderr)
        return 2
    split = args.split or json.loads((run / "run.json").read_text())["split"]
    source = EpisodeSource(split)
    pairs: list[tuple[str, str]] = []  # (the house's room, the room the trace named)
    for line in (run / "episodes.jsonl").read_text().splitlines():
        rec = json.loads(line)
        if not isinstance(rec.get("trace"), str) or not (run / rec["trace"]).exists():
            print(f"room_accuracy: episode {rec['episode_index']} has no trace file; run with traces on.", file=sys.stderr)
            return 2
        house = source.house_of(source[int(rec["episode_index"])])
        steps = json.loads((run / rec["trace"]).read_text())["steps"]
        for step, pose, offered in zip(steps, rec["poses"], rec["offered"]):
            for xy, said in step_pairs(pose, offered, step["descriptions"]):
                room = house.layout.room_at(*xy)
                pairs.append((room.room_type if room is not None else "outside", said))
    truth, said = [t for t, _ in pairs], [s for _, s in pairs]
    right = sum(t == s for t, s in pairs)
    named = sum(s != "unknown" for s in said)
    confusion = Counter(pairs)
    print(json.dumps({"run": str(run), "split": split, "candidates": len(pairs), **score(said, truth),
                      "right_when_named": round(right / max(1, named), 3),
                      "most_confused": [f"{t} said {s}: {n}" for (t, s), n in confusion.most_common(40)
                                        if t != s and s != "unknown"][:8]}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
