"""Replay a recorded ``cog-ga`` run with a larger STOP offset: where would it have stopped, and what
would SR / SPL have been?  A choice-making tool for validation splits (never test).

Raising STOP's score by ``delta`` only makes STOP win earlier, so every episode's prefix up to
its new first STOP is exactly the recorded one: the replay reads each step's option scores from
the run's traces (``steps[i].scores.llm``, option 0 = STOP), finds the first step where
``score[0] + delta`` is the largest, and scores stopping at that step's recorded pose with the
env's geodesic field (success within 3 m, SPL with the path walked so far, straight segments
between the recorded poses).  ``delta = 0`` reproduces the run (checked against its records).

    python -m scripts.stop_offset_replay runs/eval/val40/cog-ga --split val_unseen --deltas 0,0.25,0.5,1
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np


def first_stop(scores: list[list[float]], delta: float) -> int | None:
    """Index of the first step whose STOP score plus ``delta`` is the largest (None: never)."""
    for i, s in enumerate(scores):
        if s and s[0] + delta > max(s[1:], default=-np.inf):
            return i
    return None


def replay(run: Path, split: str, deltas: list[float], radius: float = 3.0) -> list[dict]:
    """SR / SPL / steps of the run for each STOP offset ``delta``."""
    import gymnasium as gym

    import vlnce_gym  # noqa: F401

    records = [json.loads(line) for line in (run / "episodes.jsonl").read_text().splitlines() if line.strip()]
    env = gym.make("VLNCE-Waypoint-v0", split=split, render=False)
    rows = {d: [] for d in deltas}
    for rec in records:
        trace = json.loads((run / "traces" / f"{rec['episode_index']:05d}.json").read_text())
        scores = [s.get("scores", {}).get("llm", []) for s in trace["steps"]]
        env.reset(options={"episode_index": rec["episode_index"]})
        st = env.unwrapped.state
        poses = np.asarray(rec["poses"], float)[:, :2]
        walked = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(poses, axis=0), axis=1))])
        for d in deltas:
            i = first_stop(scores, d)
            if i is None or i >= len(poses):  # the recorded end (budget, or no candidate)
                rows[d].append((rec["sr"], rec["spl"], rec["steps"]))
                continue
            g = float(st.field.distance(poses[i]))
            ok = float(g <= radius)
            spl = ok * st.start_geodesic / max(st.start_geodesic, walked[i])
            rows[d].append((ok, spl, i + 1))
    env.close()
    return [{"delta": d, "episodes": len(v), "sr": round(float(np.mean([r[0] for r in v])), 4),
             "spl": round(float(np.mean([r[1] for r in v])), 4), "steps": round(float(np.mean([r[2] for r in v])), 2)}
            for d, v in rows.items()]


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="an agent's folder of a run (episodes.jsonl + traces/)")
    p.add_argument("--split", required=True)
    p.add_argument("--deltas", default="0,0.25,0.5,0.75,1,1.5")
    args = p.parse_args(argv)
    if args.split.startswith("test"):
        print("stop_offset_replay: choices are made on train/val splits; the test split is for the headline only.",
              file=sys.stderr)
        return 2
    run = Path(args.run)
    if not (run / "traces").is_dir():
        print(f"stop_offset_replay: {run} has no traces/ folder; run the agent with its trace on (the default).",
              file=sys.stderr)
        return 2
    for row in replay(run, args.split, [float(x) for x in args.deltas.split(",")]):
        print(json.dumps(row))
    return 0


if __name__ == "__main__":
    sys.exit(main())
