"""Fit Cog-GA's learned room classifier (the describer's 'where' channel) on train-split houses.

    python -m scripts.fit_room_model --split train --episodes 200 --steps 8

The agent walks train episodes by random valid moves; at every step the describer's features
toward each candidate (and around the agent) are paired with the train house's room at the
candidate's end (and at the agent). A softmax regression is fitted on the first 80% of the houses;
the confidence for naming a room (below it the describer says "unknown") is chosen on the other
20%, where both this model and the counted prior (:func:`~agents.cog_ga.describer.infer_room`)
are scored on the same rows; the final model is refitted on every house with that confidence.
Writes ``agents/cog_ga/data/room_model.json`` (the agent reads only that file). Validation and
test splits are refused.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

from agents.cog_ga.room_model import ROOM_MODEL, RoomClassifier, RoomModel, choose_threshold, feature_names, fit


def collect(split: str, start: int, episodes: int, steps: int, resolution: int, seed: int = 0,
            progress: bool = True, scoring: bool = False) -> dict[str, list]:
    """Rows (features, room, house, what the prior says) for candidates and for the agent's place
    (``scoring``: rows of another split, to score a fitted model on, never to fit)."""
    import gymnasium as gym
    from tqdm import tqdm

    import vlnce_gym  # noqa: F401
    from agents.cog_ga.describer import SemanticDescriber
    from vlnce_gym.candidates import to_world, valid_mask

    if split != "train" and not scoring:
        raise ValueError(f"the room model is fitted on the train split only, not {split!r}.")
    env = gym.make("VLNCE-Waypoint-v0", split=split, sensor={"width": resolution, "height": resolution}).unwrapped
    describer = SemanticDescriber()
    assert describer.room_model is None  # the features and the prior's answers, not a model's
    rng = np.random.default_rng(seed)
    rows: dict[str, list] = {"candidate": [], "here": []}
    for i in tqdm(range(start, start + episodes), desc=f"{split} episodes", disable=not progress):
        obs, info = env.reset(options={"episode_index": i})
        layout = env.house.layout
        for _ in range(steps):
            pose = info["agent_pose"]
            room = layout.room_at(pose[0], pose[1])
            here = describer.describe_here(obs)
            if room is not None:
                rows["here"].append((here.features, room.room_type, env.house.scene_id, here.room))
            ends = to_world(pose, obs["candidates"])
            for d in describer.describe(obs, here):
                room = layout.room_at(float(ends[d.index][0]), float(ends[d.index][1]))
                if room is not None:
                    rows["candidate"].append((d.features, room.room_type, env.house.scene_id, d.room))
            valid = np.flatnonzero(valid_mask(obs["candidates"]))
            if not len(valid):
                break
            obs, _, terminated, truncated, info = env.step(int(rng.choice(valid)) + 1)
            if terminated or truncated:
                break
    env.close()
    return rows


def score(named: list[str], truth: list[str]) -> dict:
    """Shares of rows named right, named wrong and 'unknown'."""
    n = max(1, len(truth))
    right = sum(a == b for a, b in zip(named, truth))
    unknown = sum(a == "unknown" for a in named)
    return {"right": round(right / n, 3), "wrong": round((n - right - unknown) / n, 3), "unknown": round(unknown / n, 3)}


def fit_part(rows: list, rooms: list[str], held_houses: set[str]) -> tuple[RoomClassifier, dict]:
    """Fit on the other houses, choose the confidence on ``held_houses``, refit on all."""
    x = np.stack([r[0] for r in rows])
    y = np.array([rooms.index(r[1]) for r in rows])
    held = np.array([r[2] in held_houses for r in rows])
    w = fit(x[~held], y[~held], len(rooms))
    clf = RoomClassifier(w, rooms, 0.0)
    probs = np.stack([clf.probabilities(v) for v in x[held]])
    clf.threshold = choose_threshold(probs, y[held])
    truth = [rooms[k] for k in y[held]]
    report = {"rows": int(len(rows)), "held_out_rows": int(held.sum()), "threshold": clf.threshold,
              "learned": score([clf.room(v)[0] for v in x[held]], truth),
              "prior": score([r[3] for r, h in zip(rows, held) if h], truth)}
    return RoomClassifier(fit(x, y, len(rooms)), rooms, clf.threshold), report


def score_model(args) -> int:
    """The model's and the counted prior's rooms against the house labels on the same walks."""
    model = RoomModel.load(args.score)
    rows = collect(args.split, args.start, args.episodes, args.steps, args.resolution, args.seed,
                   not args.quiet, scoring=True)
    out = {"split": args.split, "episodes": [args.start, args.start + args.episodes], "model": args.score}
    for kind, clf in (("candidate", model.candidate), ("here", model.here)):
        truth = [r[1] for r in rows[kind]]
        out[kind] = {"rows": len(truth), "learned": score([clf.room(r[0])[0] for r in rows[kind]], truth),
                     "prior": score([r[3] for r in rows[kind]], truth)}
    print(json.dumps(out, indent=1))
    return 0


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--split", default="train")
    p.add_argument("--start", type=int, default=2000, help="first train episode walked")
    p.add_argument("--episodes", type=int, default=200)
    p.add_argument("--steps", type=int, default=8, help="random moves per episode")
    p.add_argument("--resolution", type=int, default=64)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default=str(ROOM_MODEL))
    p.add_argument("--quiet", action="store_true")
    p.add_argument("--score", metavar="MODEL", default=None,
                   help="score this model file (and the counted prior) on --split's walks instead of fitting")
    args = p.parse_args(argv)
    from agents.cog_ga.describer import OBJECT_NAMES, ROOM_NAMES

    if args.score:
        return score_model(args)
    try:
        rows = collect(args.split, args.start, args.episodes, args.steps, args.resolution, args.seed, not args.quiet)
    except ValueError as err:
        print(f"fit_room_model: {err}", file=sys.stderr)
        return 2
    houses = sorted({r[2] for r in rows["candidate"]})
    held = set(houses[int(0.8 * len(houses)):])
    rooms = list(ROOM_NAMES)
    parts, reports = {}, {}
    for kind in ("candidate", "here"):
        parts[kind], reports[kind] = fit_part(rows[kind], rooms, held)
    fitted_on = {"split": args.split, "episodes": [args.start, args.start + args.episodes], "steps": args.steps,
                 "resolution": args.resolution, "houses": len(houses), "held_out_houses": len(held),
                 "report": reports}
    RoomModel(feature_names(OBJECT_NAMES), parts["candidate"], parts["here"], fitted_on).save(args.out)
    print(json.dumps(fitted_on, indent=1), f"-> {args.out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
