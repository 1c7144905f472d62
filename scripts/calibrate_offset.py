"""An option-score offset of ``cog-ga`` (the visited one, or STOP's) calibrated on train rollouts.

    OMP_NUM_THREADS=1 python -m scripts.calibrate_offset --kind visited --split train --start 1660 --episodes 1810 \\
        --offsets=-2,-1.5,-1,-0.5,0 --base=-1 --workers 2 --out runs/cal_visited

``cog-ga`` drives the episodes START .. EPISODES-1 of the split once per offset of the grid (train
episodes no planner row came from), the agent's ``visited_offset`` or ``stop_offset`` (``--kind``) set
to it and the other as ``--agent-kwargs`` (else the agent's default) has it; the chosen offset has the
highest SR, ties broken by SPL and then by the smaller offset in size. The base offset is run in
full (``OUT/<kind><b>``); every other offset re-runs only the episodes whose recorded choices it
changes (:mod:`scripts.offset_diff`), the rest are the base run's records, valid because the agent is deterministic: ``--repeats`` unchanged
episodes are re-run too and must take the same actions (else the script stops). Resumable: a
finished run is read, an unfinished one resumed. Writes ``OUT/calibration.json`` and ``.md``.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from agents.cog_ga.agent import DEFAULT_VISITED_OFFSET
from agents.runner.records import load_records
from scripts.offset_diff import changed_episodes, write_diff
from scripts.reading_diff import splice, verify

AGENT = "cog-ga"


def run_dir(out: Path, kind: str, offset: float) -> Path:
    """The run folder of one offset."""
    return out / f"{kind}{offset:+.2f}"


def offsets_of(args, offset: float) -> tuple[float, float]:
    """(visited, STOP) offsets of the run of ``offset``."""
    kw = args.agent_kwargs
    visited, stop = kw.get("visited_offset", DEFAULT_VISITED_OFFSET), kw.get("stop_offset", 0.0)
    return (offset, stop) if args.kind == "visited" else (visited, offset)


def evaluate(out: Path, offset: float, args) -> Path:
    """Run (or resume) ``cog-ga`` with ``offset`` on the episodes; the agent's records folder."""
    from agents.cli import eval_main

    kwargs = {**args.agent_kwargs, f"{args.kind}_offset": offset}
    argv = ["--agent", AGENT, "--llm", args.llm, "--agent-kwargs", json.dumps(kwargs), "--split", args.split,
            "--start", str(args.start), "--episodes", str(args.episodes), "--resolution", str(args.resolution),
            "--workers", str(args.workers), "--episode-timeout", "900", "--quiet",
            "--out", str(run_dir(out, args.kind, offset))]
    if eval_main(argv) != 0:
        raise SystemExit(f"the run with {args.kind} offset {offset} failed; see {run_dir(out, args.kind, offset)}.")
    return run_dir(out, args.kind, offset) / AGENT


def complete(folder: Path, n: int) -> bool:
    """Whether ``folder`` holds a finished run of ``n`` episodes."""
    summary = folder / "summary.json"
    return summary.is_file() and json.loads(summary.read_text()).get("episodes") == n


def calibrate(args) -> dict:
    """Every offset's row and the chosen one."""
    out, n = Path(args.out), args.episodes - args.start
    base = run_dir(out, args.kind, args.base) / AGENT
    if not complete(base, n):
        evaluate(out, args.base, args)
    base_records = load_records(base / "episodes.jsonl")
    rows = []
    for offset in sorted(set(args.offsets) | {args.base}):
        folder, diff = run_dir(out, args.kind, offset) / AGENT, out / f"diff_{args.kind}{offset:+.2f}.json"
        if offset != args.base and not complete(folder, n):
            if not diff.is_file():
                visited, stop = offsets_of(args, offset)
                write_diff(diff, base, visited, stop, args.episodes, changed_episodes(base, visited, base_records, stop))
                splice(diff, base, folder, repeats=args.repeats)
            evaluate(out, offset, args)
        summary = json.loads((folder / "summary.json").read_text())
        row = {"offset": offset, "episodes": summary["episodes"], "sr": summary["sr"], "spl": summary["spl"],
               "osr": summary["osr"], "ne": summary["ne"], "steps": summary["steps"]}
        if offset != args.base:
            data = json.loads(diff.read_text())
            row["rerun"] = len(data["changed"])
            if verify(diff, base, folder) != 0:
                raise SystemExit(f"repeated episodes of {folder} differ from {base}: the agent is not "
                                 "deterministic here, so the spliced records are not valid; run every episode.")
            row["repeats_identical"] = len(data["repeats"])
        rows.append(row)
    best = max(rows, key=lambda r: (r["sr"], r["spl"], -abs(r["offset"])))
    return {"kind": args.kind, "split": args.split, "start": args.start, "end": args.episodes, "base": args.base,
            "agent_kwargs": args.agent_kwargs, "rows": rows, "chosen": best["offset"]}


def to_markdown(res: dict) -> str:
    """The table of the calibration."""
    lines = [f"`cog-ga` {res['kind']} offset on {res['split']} episodes {res['start']}-{res['end'] - 1} "
             f"({res['end'] - res['start']} episodes; base run {res['base']:+.2f}, other offsets re-run "
             "only where a choice changes)", "",
             f"| {res['kind']} offset | SR | SPL | OSR | NE | steps | episodes re-run | repeats identical |",
             "|---|---|---|---|---|---|---|---|"]
    for r in res["rows"]:
        mark = " (chosen)" if r["offset"] == res["chosen"] else ""
        lines.append(f"| {r['offset']:+.2f}{mark} | {r['sr']:.3f} | {r['spl']:.3f} | {r['osr']:.3f} | "
                     f"{r['ne']:.2f} | {r['steps']:.2f} | {r.get('rerun', 'all')} | {r.get('repeats_identical', '')} |")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="calibrate_offset", description=__doc__,
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--kind", choices=("visited", "stop"), required=True, help="which offset the grid sets")
    p.add_argument("--split", default="train")
    p.add_argument("--start", type=int, required=True)
    p.add_argument("--episodes", type=int, required=True, help="the end: episodes START .. EPISODES-1")
    p.add_argument("--offsets", type=lambda s: [float(v) for v in s.split(",")], required=True)
    p.add_argument("--base", type=float, required=True, help="the offset run in full")
    p.add_argument("--agent-kwargs", type=json.loads, default={"cache": None}, help="JSON, as vlnce-eval's")
    p.add_argument("--llm", default="embedded", help="a backend that scores every option (the offset needs the scores)")
    p.add_argument("--resolution", type=int, default=64)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--repeats", type=int, default=10)
    p.add_argument("--out", required=True)
    args = p.parse_args(argv)
    if args.episodes <= args.start:
        p.error(f"--episodes is the end of the range and must exceed --start ({args.start}).")
    res = calibrate(args)
    out = Path(args.out)
    (out / "calibration.json").write_text(json.dumps(res, indent=1) + "\n")
    (out / "calibration.md").write_text(to_markdown(res))
    print(to_markdown(res))
    return 0


if __name__ == "__main__":
    sys.exit(main())
