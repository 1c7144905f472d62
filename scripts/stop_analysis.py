"""Where a Cog-GA run's episodes end: how each one finished, and what its last STOP read.

    python -m scripts.stop_analysis runs/headline_cogga_ep2/cog-ga

Reads a run folder's ``episodes.jsonl`` and ``traces/`` (written by ``vlnce-eval`` /
``vlnce-compare`` for the ``cog-ga`` and ``cog-ga-rules`` agents) and prints, as Markdown:
(1) each episode's ending: success, a STOP that never came within the success distance (a
premature or misplaced STOP), a STOP after passing the goal region, or no STOP before the step
budget; (2) for the episodes that ended on STOP, success against whether the agent was on the
instruction's last sub-instruction and what STOP's option line said about the step's target
("the fridge 1.2 m away", "no fridge in sight", or no target).
"""

from __future__ import annotations

import argparse
import collections
import json
import re
import sys
from pathlib import Path

IN_SIGHT = re.compile(r"\d+(\.\d+)? m away")


def ending(record: dict) -> str:
    """How an episode finished, from its record alone."""
    stopped = bool(record["actions"]) and record["actions"][-1] == 0
    if record["sr"]:
        return "success"
    if stopped:
        return "STOP after passing the goal region" if record["osr"] else "STOP, never near the goal"
    return "no STOP, passed near the goal" if record["osr"] else "no STOP, never near the goal"


def stop_kind(option: str) -> str:
    """What a STOP option line says about the current step's target object."""
    if IN_SIGHT.search(option) and " the " in option:
        return "target in sight"
    return "target not in sight" if "in sight" in option else "no target object"


def main(argv: list[str] | None = None) -> int:
    """Print the two tables for one run folder."""
    from agents.runner import load_records

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="an agent's run folder (episodes.jsonl + traces/)")
    args = p.parse_args(argv)
    run = Path(args.run)
    if not (run / "episodes.jsonl").is_file():
        print(f"stop_analysis: no episodes.jsonl in {run}; pass an agent's run folder, e.g. runs/x/cog-ga.",
              file=sys.stderr)
        return 2
    records = list(load_records(run / "episodes.jsonl").values())
    ends = collections.Counter(ending(r) for r in records)
    n = len(records)
    print(f"{run}: {n} episodes\n\n| ending | episodes | share |\n|---|---|---|")
    for name, count in ends.most_common():
        print(f"| {name} | {count} | {count / n:.3f} |")
    stops, missing = collections.Counter(), 0
    for r in records:
        trace = run / "traces" / f"{r['episode_index']:05d}.json"
        if not (r["actions"] and r["actions"][-1] == 0):
            continue
        if not trace.is_file():
            missing += 1
            continue
        t = json.loads(trace.read_text())
        last = t["steps"][-1]
        position = "last" if last["sub_index"] == len(t["sub_instructions"]) - 1 else "earlier"
        stops[(position, stop_kind(last["options"][0]) if last.get("options") else "no options", bool(r["sr"]))] += 1
    print("\n| sub-instruction at STOP | STOP line | STOPs | successes | SR |\n|---|---|---|---|---|")
    for position, kind in sorted({k[:2] for k in stops}):
        ok, bad = stops[(position, kind, True)], stops[(position, kind, False)]
        print(f"| {position} | {kind} | {ok + bad} | {ok} | {ok / (ok + bad):.2f} |")
    if missing:
        print(f"\n{missing} episodes ended on STOP without a trace (run without traces?).")
    return 0


if __name__ == "__main__":
    sys.exit(main())
