"""Seconds per planner call with and without reusing the last call's shared token prefix.

    python -m scripts.benchmark_planner_prefix --data runs/planner/soft0.jsonl --episodes 10

Replays collected planner rows (``scripts.train_planner collect``) episode by episode, as the agent
calls the embedded model: the shipped adapter's option scoring, once with ``kv_reuse`` (the
default) and once without, alternating call by call so both see the same machine load. Prints the
median seconds per call of each, their ratio, the tokens per call and the share of them reused,
and the largest score difference between the two (float rounding only).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark; print one JSON line."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--data", required=True, help="rows written by `train_planner collect`")
    p.add_argument("--episodes", type=int, default=10, help="first N episodes of the file")
    p.add_argument("--threads", type=int, default=1)
    args = p.parse_args(argv)
    import torch

    from agents.cog_ga.llm.embedded import make_embedded
    from agents.cog_ga.llm.hf import shared_prefix
    from scripts.train_planner import render

    path = Path(args.data)
    if not path.is_file():
        print(f"benchmark_planner_prefix: no rows at {path}; run `python -m scripts.train_planner collect` first.",
              file=sys.stderr)
        return 2
    torch.set_num_threads(args.threads)
    rows = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    keep = sorted({r["episode_index"] for r in rows})[: args.episodes]
    rows = [r for r in rows if r["episode_index"] in keep]
    reusing = make_embedded(adapter="default", choice_mode="score")
    fresh = make_embedded(adapter="default", choice_mode="score", kv_reuse=False)
    times = {"reuse": [], "fresh": []}
    tokens, reused, gap, last_ids = [], [], 0.0, []
    for r in rows:
        prompt, options, _ = render(r)
        ids, positions = reusing.option_positions(prompt, options)
        tokens.append(len(ids))
        reused.append(shared_prefix(last_ids, ids, min(positions)))
        scores = {}
        for name, backend in (("reuse", reusing), ("fresh", fresh)):
            t0 = time.perf_counter()
            scores[name], _ = backend.option_head_scores(prompt, options)
            times[name].append(time.perf_counter() - t0)
        gap = max(gap, max(abs(a - b) for a, b in zip(scores["reuse"], scores["fresh"])))
        last_ids = ids
    med = {k: statistics.median(v) for k, v in times.items()}
    print(json.dumps({"calls": len(rows), "episodes": len(keep), "threads": args.threads,
                      "tokens_per_call": round(statistics.mean(tokens), 1),
                      "reused_share": round(sum(reused) / sum(tokens), 3),
                      "median_s_reuse": round(med["reuse"], 3), "median_s_fresh": round(med["fresh"], 3),
                      "ratio": round(med["reuse"] / med["fresh"], 3), "max_score_gap": round(gap, 5)}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
