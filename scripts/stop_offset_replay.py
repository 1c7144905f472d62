"""Replay a recorded ``cog-ga`` run with a larger STOP offset: where would it have stopped, and what
would SR / SPL have been?  A choice-making tool for validation splits (never test).

Raising STOP's score by ``delta`` only makes STOP win earlier, so every episode's prefix up to
its new first STOP is exactly the recorded one: the replay reads each step's option scores from
the run's traces (``steps[i].scores.llm``, option 0 = STOP), finds the first step where
``score[0] + delta`` is the largest, and scores stopping at that step's recorded pose with the
env's geodesic field (success within 3 m, SPL with the path walked so far, straight segments
between the recorded poses).  ``delta = 0`` reproduces the run (checked against its records).

    python -m scripts.stop_offset_replay runs/eval/val40/cog-ga --split val_unseen --deltas 0,0.25,0.5,1
    python -m scripts.stop_offset_replay runs/eval/a/cog-ga --split val_unseen --deltas 0.5 --against runs/eval/b/cog-ga --against-delta 0.25

``--against`` pairs two runs of the same episodes, each at its own offset (SR / SPL difference with
a 95% paired bootstrap interval, McNemar's exact test). ``--episodes 150:300`` reads only the episode
indices in that half-open range (e.g. the part of a longer run that no choice was made on).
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


def episode_outcomes(run: Path, split: str, deltas: list[float], radius: float = 3.0,
                     episodes: range | None = None) -> dict:
    """Per delta, per episode index: (success, SPL, steps) of the run replayed at that offset
    (only the indices in ``episodes`` when given)."""
    import gymnasium as gym

    import vlnce_gym  # noqa: F401

    records = [json.loads(line) for line in (run / "episodes.jsonl").read_text().splitlines() if line.strip()]
    if episodes is not None:
        records = [r for r in records if r["episode_index"] in episodes]
        if not records:
            raise ValueError(f"{run} holds no episode in {episodes.start}:{episodes.stop}; "
                             "pass a range of recorded indices.")
    env = gym.make("VLNCE-Waypoint-v0", split=split, render=False)
    out = {d: {} for d in deltas}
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
                out[d][rec["episode_index"]] = (rec["sr"], rec["spl"], rec["steps"])
                continue
            ok = float(float(st.field.distance(poses[i])) <= radius)
            out[d][rec["episode_index"]] = (ok, ok * st.start_geodesic / max(st.start_geodesic, walked[i]), i + 1)
    env.close()
    return out


def replay(run: Path, split: str, deltas: list[float], radius: float = 3.0,
           episodes: range | None = None) -> list[dict]:
    """SR / SPL / steps of the run for each STOP offset ``delta``."""
    out = episode_outcomes(run, split, deltas, radius, episodes)
    return [{"delta": d, "episodes": len(v), "sr": round(float(np.mean([r[0] for r in v.values()])), 4),
             "spl": round(float(np.mean([r[1] for r in v.values()])), 4),
             "steps": round(float(np.mean([r[2] for r in v.values()])), 2)}
            for d, v in out.items()]


def paired(run: Path, delta: float, other: Path, other_delta: float, split: str,
           episodes: range | None = None) -> dict:
    """Two recorded runs, each replayed at its own offset, paired on the episodes both hold:
    SR and SPL of each, the difference (``run`` minus ``other``) with its 95% bootstrap interval,
    and McNemar's exact test on success."""
    from agents.stats import mcnemar_exact, paired_difference

    a = episode_outcomes(run, split, [delta], episodes=episodes)[delta]
    b = episode_outcomes(other, split, [other_delta], episodes=episodes)[other_delta]
    keys = sorted(set(a) & set(b))
    if not keys:
        raise ValueError(f"{run} and {other} share no episode; pair runs of the same split and episodes.")
    result = {"episodes": len(keys)}
    for name, col in (("sr", 0), ("spl", 1)):
        xa, xb = [a[k][col] for k in keys], [b[k][col] for k in keys]
        d = paired_difference(xa, xb)
        result[name] = [round(float(np.mean(xa)), 4), round(float(np.mean(xb)), 4)]
        result[f"{name}_diff"] = [round(d.diff, 4), round(d.lo, 4), round(d.hi, 4)]
    only_a, only_b, p = mcnemar_exact([a[k][0] > 0 for k in keys], [b[k][0] > 0 for k in keys])
    result["mcnemar"] = {"only_run": only_a, "only_against": only_b, "p": round(p, 4)}
    return result


def _index_range(text: str) -> range:
    """'150:300' -> range(150, 300); anything else is a ValueError."""
    lo, hi = (int(x) for x in text.split(":"))  # not two parts: ValueError
    if not 0 <= lo < hi:
        raise ValueError(text)
    return range(lo, hi)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("run", help="an agent's folder of a run (episodes.jsonl + traces/)")
    p.add_argument("--split", required=True)
    p.add_argument("--deltas", default="0,0.25,0.5,0.75,1,1.5")
    p.add_argument("--against", default=None,
                   help="another recorded run of the same episodes: pair the two, the first at the (single) "
                        "--deltas value, this one at --against-delta")
    p.add_argument("--against-delta", type=float, default=0.0)
    p.add_argument("--episodes", default=None, metavar="FROM:TO",
                   help="only the episode indices FROM <= i < TO (e.g. 150:300)")
    args = p.parse_args(argv)
    try:
        episodes = None if args.episodes is None else _index_range(args.episodes)
    except ValueError:
        print(f"stop_offset_replay: --episodes takes FROM:TO, two whole numbers such as 150:300 (got {args.episodes!r}).",
              file=sys.stderr)
        return 2
    if args.split.startswith("test"):
        print("stop_offset_replay: choices are made on train/val splits; the test split is for the headline only.",
              file=sys.stderr)
        return 2
    run = Path(args.run)
    if not (run / "traces").is_dir():
        print(f"stop_offset_replay: {run} has no traces/ folder; run the agent with its trace on (the default).",
              file=sys.stderr)
        return 2
    deltas = [float(x) for x in args.deltas.split(",")]
    if args.against is not None:
        other = Path(args.against)
        if len(deltas) != 1 or not (other / "traces").is_dir():
            print("stop_offset_replay: --against pairs two runs at one offset each: pass one --deltas value and "
                  "a run folder with traces/.", file=sys.stderr)
            return 2
    try:
        if args.against is not None:
            print(json.dumps(paired(run, deltas[0], other, args.against_delta, args.split, episodes)))
        else:
            for row in replay(run, args.split, deltas, episodes=episodes):
                print(json.dumps(row))
    except ValueError as e:  # no episode to score: a sentence, not a traceback
        print(f"stop_offset_replay: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main())
