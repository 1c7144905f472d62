"""Which episodes of a recorded ``cog-ga`` run a new visited (or STOP) offset would play differently.

    python -m scripts.offset_diff runs/eval/val330_read/cog-ga --visited-offset -1 --out runs/offset_diff_val.json \
        --splice runs/eval/val330_read/cog-ga runs/eval/val330_visited/cog-ga

Until its first changed choice an episode is the recorded one (the agent is deterministic), so an
episode none of whose recorded steps would choose differently under the offset is played exactly
as recorded: only the listed episodes need running. Each step's choice is re-read from its trace
(``scores.llm``, less any offset recorded in ``scores.visited_offset``, plus the new offset on the
options marked "(visited)"; likewise ``--stop-offset`` on STOP's, less any recorded ``scores.stop_offset``).
``--splice`` and ``--verify`` are those of :mod:`scripts.reading_diff`.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from agents.cog_ga import prompts
from agents.runner.records import load_records
from scripts.reading_diff import add_splice_options, splice, verify


def step_changes(step: dict, offset: float, stop: float = 0.0) -> bool:
    """Whether this recorded step's choice differs with ``offset`` on the visited options and
    ``stop`` on STOP (in place of the offsets the trace records)."""
    scores = step.get("scores", {})
    llm = scores.get("llm")
    if not llm or step.get("reason") != "llm":
        return False
    old = list(scores.get("visited_offset", [0.0] * len(llm)))
    old[0] += scores.get("stop_offset", 0.0)
    new = [s - o + (offset if prompts.PLANNER_VISITED in text else 0.0) + (stop if i == 0 else 0.0)
           for i, (s, o, text) in enumerate(zip(llm, old, step["options"]))]
    return max(range(len(new)), key=new.__getitem__) != step["llm_choice"]


def changed_episodes(run: Path, offset: float, records: dict[int, dict] | None = None, stop: float = 0.0) -> list[int]:
    """Indices of the run's episodes (``records``, else read from the run) with at least one step
    whose choice the offsets change."""
    out = []
    records = load_records(run / "episodes.jsonl") if records is None else records
    for i, rec in sorted(records.items()):
        trace = run / rec.get("trace", f"traces/{i:05d}.json")
        if not trace.is_file():
            raise SystemExit(f"{trace} is missing: offset_diff reads each step's scores from the traces; "
                             "run the evaluation with traces (the default).")
        if any(step_changes(s, offset, stop) for s in json.loads(trace.read_text())["steps"]):
            out.append(i)
    return out


def write_diff(path: Path, run: Path, visited: float, stop: float, end: int, changed: list[int]) -> None:
    """The diff file ``splice`` and ``verify`` read (``end``: episodes below it are spliced)."""
    path.write_text(json.dumps({"run": str(run), "visited_offset": visited, "stop_offset": stop,
                                "episodes": end, "changed": changed}, indent=1) + "\n")


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("run", help="a recorded cog-ga run folder (episodes.jsonl + traces/)")
    p.add_argument("--visited-offset", type=float, required=True)
    p.add_argument("--stop-offset", type=float, default=0.0, help="STOP's offset beside the score head's own")
    add_splice_options(p)
    args = p.parse_args(argv)
    if args.verify:
        return verify(Path(args.out), *map(Path, args.verify))
    run = Path(args.run)
    records = load_records(run / "episodes.jsonl")
    changed = changed_episodes(run, args.visited_offset, records, args.stop_offset)
    write_diff(Path(args.out), run, args.visited_offset, args.stop_offset, max(records) + 1, changed)
    print(f"{len(changed)} of {len(records)} episodes of {run} choose differently at some step -> {args.out}")
    if args.splice:
        splice(Path(args.out), *map(Path, args.splice), repeats=args.repeats)
    return 0


if __name__ == "__main__":
    sys.exit(main())
