"""How far the embedded SmolLM2-135M goes on Cog-GA's two LLM jobs: splitting and choosing.

    python -m scripts.probe_embedded_llm --split-cases 4 --choice-cases 30

Splitting: generate numbered steps for real val_seen instructions and check them with
``faithful_split`` (the instruction's rooms and objects once each, in order). Choosing: synthetic
4-way "go into the <room>" cases scored by mean option log-likelihood and by PMI (minus the
options' log-likelihood after a neutral prompt). Prints accuracies and seconds per case.
"""

from __future__ import annotations

import argparse
import re
import sys
import time

import numpy as np


def main(argv: list[str] | None = None) -> int:
    """Run both probes."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--split-cases", type=int, default=4)
    p.add_argument("--choice-cases", type=int, default=30)
    p.add_argument("--seed", type=int, default=0)
    args = p.parse_args(argv)

    import gymnasium as gym

    import vlnce_gym  # noqa: F401
    from agents.cog_ga import prompts
    from agents.cog_ga.describer import DIRECTIONS
    from agents.cog_ga.instruction import faithful_split
    from agents.cog_ga.llm.embedded import make_embedded
    from vlnce_gym.scene.objects import ROOM_FURNITURE

    llm = make_embedded()
    env = gym.make("VLNCE-Waypoint-v0", split="val_seen", render=False)
    ok, secs = 0, []
    for i in range(args.split_cases):
        obs, _ = env.reset(options={"episode_index": i})
        t = time.perf_counter()
        text = llm.complete([{"role": "user", "content": prompts.SPLIT.format(instruction=obs["instruction"])}],
                            max_tokens=96).text
        secs.append(time.perf_counter() - t)
        steps = [re.sub(r"^\s*(\d+[.)]|[-*])\s*", "", line).strip(" .") for line in text.splitlines()
                 if re.match(r"^\s*(\d+[.)]|[-*])\s*\S", line)]
        ok += faithful_split(steps, obs["instruction"])
        print(f"--- {obs['instruction']}\n{text}\nfaithful: {faithful_split(steps, obs['instruction'])}")
    if args.split_cases:
        print(f"split: {ok}/{args.split_cases} faithful, median {np.median(secs):.1f} s per instruction")

    rng = np.random.default_rng(args.seed)
    rooms = list(ROOM_FURNITURE)
    hits = {"mean log-likelihood": 0, "PMI": 0}
    t0 = time.perf_counter()
    for _ in range(args.choice_cases):
        picks = rng.choice(len(rooms), 4, replace=False)
        options = []
        for k, r in enumerate(picks):
            objs = [c for c, q in ROOM_FURNITURE[rooms[r]] if q >= 0.5][:2]
            desc = f"In {DIRECTIONS[rng.integers(8)]}, See: {', '.join(objs)}, Is: {rooms[r]}"
            options.append(prompts.CANDIDATE_OPTION.format(index=k + 1, description=desc))
        target = int(rng.integers(4))
        room = rooms[picks[target]]
        prompt = prompts.PLAN_SHORT.format(sub_instruction=f"Go into the {room}.", guidance=prompts.guidance(room, ""))
        cond, _ = llm.option_logprobs_shared_prefix(prompt, options)
        neutral, _ = llm.option_logprobs_shared_prefix("Which waypoint do you go to next?", options)
        hits["mean log-likelihood"] += int(np.argmax(cond) == target)
        hits["PMI"] += int(np.argmax(np.subtract(cond, neutral)) == target)
    if args.choice_cases:
        n = args.choice_cases
        print("choice: " + ", ".join(f"{k} {v / n:.2f}" for k, v in hits.items()) +
              f" (chance 0.25), {(time.perf_counter() - t0) / n:.1f} s per case (two scorings)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
