"""DAgger rows for Cog-GA's planner adapter (``python -m scripts.train_planner collect``).

The agent (``--policy model``) or the rules baseline (``--policy rules``) drives on the train split;
every visited step is written with the planner prompt's sections, the teacher's option
(``info["oracle_action"]``) and the goal's geodesic after each option (``info["oracle_distances"]``),
both privileged, which is why only ``train`` is accepted. With probability ``--beta`` the
teacher's action is executed instead of the policy's. Resumable: finished episodes are skipped.
"""

from __future__ import annotations

import functools
import json
import sys
import time
from pathlib import Path

import numpy as np


def collect(args) -> int:
    """Roll the agent out on train, label every step with the teacher's option."""
    import gymnasium as gym

    import vlnce_gym  # noqa: F401
    from agents.cog_ga.agent import CogGAAgent
    from agents.cog_ga.planner_llm import option_of_action

    from vlnce_gym.episodes.splits import parse_split

    try:
        base = parse_split(args.split)[0]
    except ValueError as err:
        print(f"train_planner: {err}", file=sys.stderr)
        return 2
    if base != "train":  # 'train@v1' is the same routes worded by generator version 1
        print(f"train_planner: the teacher's labels are privileged; collect on 'train' (or 'train@v1', "
              f"'train@v2'), not {args.split!r}.", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    done = set()
    if out.exists():
        old = [json.loads(line) for line in out.read_text().splitlines() if line.strip()]
        other = {r.get("split", "train") for r in old} - {args.split}  # rows before the key: plain 'train'
        if any(parse_split(o) != parse_split(args.split) for o in other):
            # resuming goes by episode index, so another wording's rows would skip these episodes
            print(f"train_planner: {out} holds rows of split {sorted(other)}, not {args.split!r}; "
                  "give each split its own --out.", file=sys.stderr)
            return 2
        done = {r["episode_index"] for r in old}
    env = gym.make("VLNCE-Waypoint-v0", split=args.split, resolution=args.resolution, teacher=True)
    agent = CogGAAgent(llm="embedded" if args.policy == "model" else "scripted", planner="model",
                       adapter=args.adapter if args.policy == "model" else None, cache=None, trace=False,
                       candidate_line=args.candidate_line, rooms=args.rooms)
    rng = np.random.default_rng(args.seed)
    t0, n_steps = time.time(), 0
    for index in range(args.start, args.start + args.episodes):
        if index in done:
            continue
        obs, info = env.reset(options={"episode_index": index})
        agent.reset(obs, info)
        rows, agree = [], 0
        while True:
            step = agent.prepare(obs, info)
            descs = step["descs"]
            teacher = int(info["oracle_action"])
            if not descs:
                decision = agent.decide(step)
                action = 0
            else:
                inputs = agent.planner_inputs(step)
                if args.policy == "model":
                    decision = agent.decide(step)
                else:
                    decision = agent.planner.decide(**agent.rules_args(step))
                t_opt = option_of_action(teacher, descs)
                action = teacher if rng.random() < args.beta else decision.action
                agree += int(decision.action == teacher)
                if t_opt is not None:
                    rows.append({"episode_index": index, "split": args.split, "t": agent._t,
                                 "instruction": inputs.instruction,
                                 "sub_text": inputs.sub_text, "sub_raw": inputs.sub.text,
                                 "guidance": inputs.sub.guidance(), "step": inputs.step, "steps": inputs.steps,
                                 "is_last": inputs.sub.is_last, "here": inputs.here, "history": inputs.history,
                                 "observations": inputs.observations, "memories": inputs.memories,
                                 "options": inputs.options(), "candidate_line": args.candidate_line, "rooms": args.rooms,
                                 "teacher": t_opt,
                                 "policy": option_of_action(decision.action, descs),
                                 "distances": option_distances(info["oracle_distances"], descs)})
            agent.commit(step, decision, action)
            obs, _, terminated, truncated, info = env.step(action)
            if terminated or truncated:
                break
        n_steps += len(rows)
        with out.open("a") as f:
            for r in rows:
                f.write(json.dumps(r) + "\n")
        if not args.quiet:
            print(f"episode {index}: {len(rows)} steps, policy agreed with teacher {agree}, "
                  f"sr {info['vln']['sr']:.0f}, {time.time() - t0:.0f} s", flush=True)
    env.close()
    print(json.dumps({"steps": n_steps, "seconds": round(time.time() - t0, 1), "out": str(out)}))
    return 0


def add_parser(sub) -> None:
    """The ``collect`` sub-command's options."""
    from agents.cog_ga.prompts import CANDIDATE_LINES

    c = sub.add_parser("collect")
    c.add_argument("--split", default="train",
                   help="'train', or 'train@v1' / 'train@v2' for the same routes in another generator wording")
    c.add_argument("--start", type=int, default=0)
    c.add_argument("--episodes", type=int, default=100)
    c.add_argument("--policy", choices=("rules", "model"), default="rules")
    c.add_argument("--adapter", default=None)
    c.add_argument("--beta", type=float, default=0.5, help="probability of executing the teacher's action")
    c.add_argument("--candidate-line", choices=CANDIDATE_LINES, default="plain",
                   help="how candidate options read: 'plain' (In Left Front, See ...) or 'distance' (also the "
                        "waypoint's metres and the step's target object's depth); kept in each row")
    c.add_argument("--rooms", default="learned",
                   help="the describer's room inference: 'prior', 'learned' (agents/cog_ga/data/room_model.json) or a file")
    c.add_argument("--resolution", type=int, default=96)
    c.add_argument("--seed", type=int, default=0)
    c.add_argument("--out", required=True)
    c.add_argument("--quiet", action="store_true")


def candidate_line_of(rows: list[dict]) -> str:
    """The one candidate-line format of the rows ('plain' for rows written before the setting)."""
    lines = {r.get("candidate_line", "plain") for r in rows}
    if len(lines) > 1:
        raise ValueError(f"the rows mix candidate-line formats {sorted(lines)}; train on rows collected with one "
                         "--candidate-line (collect the others again).")
    return lines.pop() if lines else "plain"


def option_distances(distances: list, descriptions: list) -> list:
    """The env's per-action geodesic distances (``info["oracle_distances"]``) in option order:
    STOP first, then each described candidate's (None where the env masked it)."""
    return [distances[0]] + [distances[d.index + 1] if d.index + 1 < len(distances) else None
                             for d in descriptions]


@functools.lru_cache(maxsize=None)
def own_room(text: str) -> str:
    """The room a row's step names in its own words (``row["sub_raw"]``), read as the default
    agent reads it; '' when it names none (``train_planner --stop-line room_named``)."""
    from agents.cog_ga.instruction import parse_targets

    return parse_targets(text, _finder()).where


@functools.lru_cache(maxsize=1)
def _finder():
    """The default agent's mention finder (MiniLM, the learned reading)."""
    from agents.cog_ga.embeddings import make_embedder
    from agents.cog_ga.mentions import MentionFinder
    from agents.cog_ga.reading import load_reader

    return MentionFinder(make_embedder("minilm"), reader=load_reader("learned"))
