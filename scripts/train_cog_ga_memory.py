"""Learn Cog-GA's reflection memory on the train split (online reflection, privileged reference paths).

    python -m scripts.train_cog_ga_memory --episodes 150 --out agents/cog_ga/data/memory.json

Runs Cog-GA with ``reflection="online"`` on the first N train episodes; after every episode the
memory stream is saved (atomically) to ``--out``, and per-episode results go to ``--work`` — so an
interrupted run resumes where it stopped, with the memory it had. Evaluation then loads the file
read-only (the default ``reflection="frozen"``).
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """Command-line options."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--split", default="train", help="never a validation split: reference paths are privileged")
    p.add_argument("--episodes", type=int, default=150)
    p.add_argument("--llm", default="embedded")
    p.add_argument("--out", default="agents/cog_ga/data/memory.json")
    p.add_argument("--work", default="runs/cog_ga_memory")
    p.add_argument("--resolution", type=int, default=96)
    p.add_argument("--agent-kwargs", default="{}", help="extra JSON kwargs for the agent")
    p.add_argument("--quiet", action="store_true")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    """Train the memory; exit code 2 on bad input."""
    from agents.runner import evaluate

    args = parse_args(argv)
    if args.split.startswith("val") or args.split == "test":
        print(f"train_cog_ga_memory: reflection reads reference paths; learn on 'train', not {args.split!r}.",
              file=sys.stderr)
        return 2
    out = Path(args.out)
    kwargs = dict(json.loads(args.agent_kwargs), llm=args.llm, reflection="online", memory_out=str(out),
                  memory=str(out) if out.exists() else None)
    env = {"sensor": {"width": args.resolution, "height": args.resolution}}
    summary = evaluate("cog-ga", args.work, args.split, args.episodes, 1, env, kwargs, progress=not args.quiet)
    n = len(json.loads(out.read_text())["memories"]) if out.exists() else 0
    print(f"memory: {n} experiences in {out}; train SR during learning {summary.get('sr', 0):.3f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
