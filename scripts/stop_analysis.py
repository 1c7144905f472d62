"""Where a Cog-GA run's episodes end: how each one finished, and what its last STOP read.

    python -m scripts.stop_analysis runs/headline_cogga_ep2/cog-ga
    python -m scripts.stop_analysis --rows runs/planner/soft0.jsonl      # what the teacher labels say

Reads a run folder's ``episodes.jsonl`` and ``traces/`` (written by ``vlnce-eval`` /
``vlnce-compare`` for the ``cog-ga`` and ``cog-ga-rules`` agents) and prints, as Markdown:
(1) each episode's ending: success, a STOP that never came within the success distance (a
premature or misplaced STOP), a STOP after passing the goal region, or no STOP before the step
budget, and how often its moves came back to a place it had already been (from the records'
poses: within 1 m of any pose before the one it moved from); (2) for the episodes that ended on STOP, success against whether the agent was on the
instruction's last sub-instruction and what STOP's option line said about the step's target
("the fridge 1.2 m away", "no fridge in sight", or no target).

``--rows`` reads DAgger rows (``scripts.train_planner collect``) instead: how often the teacher
stops, by the same two columns, and for its moves how far the runner-up ends from the best
(``distances``) and how often the driving policy's move was the teacher's or within 0.25 m of it.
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


NEAR = 0.25  # m: a move ending this close to the best one counts as as good
RETURN_RADIUS = 1.0  # m: a move ending this close to an earlier place (not the one just left) came back


def returns(record: dict, radius: float = RETURN_RADIUS) -> tuple[int, int]:
    """(moves that came back to an earlier place, moves) of one episode, from its poses."""
    poses = [p[:2] for p in record.get("poses", [])]
    back = sum(any((x - a) ** 2 + (y - b) ** 2 < radius ** 2 for a, b in poses[: i - 1])
               for i, (x, y) in enumerate(poses) if i >= 2)
    return back, max(0, len(poses) - 1)


def row_tables(path: Path) -> None:
    """The teacher's STOP rate in collected rows, and how distinct its moves are."""
    import statistics

    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    cells = collections.Counter()
    for r in rows:
        key = ("last" if r["step"] >= r["steps"] else "earlier", stop_kind(r["options"][0]))
        cells[key + (r["teacher"] == 0,)] += 1
    stops = sum(v for k, v in cells.items() if k[2])
    early = sum(v for k, v in cells.items() if k[2] and k[0] == "earlier")
    print(f"{path}: {len(rows)} rows, teacher STOP in {stops} ({early} before the last sub-instruction)\n")
    print("| sub-instruction | STOP line | rows | teacher STOPs | rate |\n|---|---|---|---|---|")
    for position, kind in sorted({k[:2] for k in cells}):
        yes, no = cells[(position, kind, True)], cells[(position, kind, False)]
        print(f"| {position} | {kind} | {yes + no} | {yes} | {yes / (yes + no):.3f} |")
    moves = [r for r in rows if r["teacher"] > 0 and r.get("distances")]
    if not moves:
        return
    gaps, ties, exact, near = [], 0, 0, 0
    for r in moves:
        ends = sorted(d for d in r["distances"][1:] if d is not None)
        if len(ends) > 1:
            gaps.append(ends[1] - ends[0])
        ties += sum(d <= ends[0] + NEAR for d in ends) > 1
        p = r.get("policy")
        exact += p == r["teacher"]
        near += bool(p) and r["distances"][p] is not None and r["distances"][p] <= ends[0] + NEAR
    n = len(moves)
    print(f"\n{n} move rows: runner-up a median {statistics.median(gaps):.2f} m farther than the best; "
          f"two options within {NEAR} m in {ties / n:.3f}; the policy's move the teacher's in {exact / n:.3f}, "
          f"within {NEAR} m of the best in {near / n:.3f}")


def main(argv: list[str] | None = None) -> int:
    """Print the two tables for one run folder (or for collected rows with ``--rows``)."""
    from agents.runner import load_records

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", nargs="?", help="an agent's run folder (episodes.jsonl + traces/)")
    p.add_argument("--rows", default=None, help="DAgger rows written by `train_planner collect` instead")
    args = p.parse_args(argv)
    if args.rows:
        if not Path(args.rows).is_file():
            print(f"stop_analysis: no rows at {args.rows}; run `python -m scripts.train_planner collect` first.",
                  file=sys.stderr)
            return 2
        row_tables(Path(args.rows))
        return 0
    if args.run is None:
        p.error("pass a run folder, or --rows FILE")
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
    print(f"\n| episodes | moves | moves back to an earlier place (< {RETURN_RADIUS:g} m) | share |\n|---|---|---|---|")
    for name, group in (("successes", [r for r in records if r["sr"]]), ("failures", [r for r in records if not r["sr"]])):
        back, moves = (sum(x) for x in zip(*(returns(r) for r in group))) if group else (0, 0)
        print(f"| {name} | {moves} | {back} | {back / max(1, moves):.3f} |")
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
