"""`vlnce-eval`: evaluate agents on a split and print the VLN metrics table.

    vlnce-eval --agent random,oracle --split val_unseen --episodes 20 --out runs/demo
    vlnce-eval --agent my_pkg.agent:MyAgent --agent-kwargs '{"temperature": 0.1}' --out runs/mine
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """Command-line options."""
    from scripts.compare import add_env_args

    p = argparse.ArgumentParser(prog="vlnce-eval", description=__doc__.splitlines()[0])
    p.add_argument("--agent", required=True,
                   help="comma-separated registered names (random, oracle, forward, ...) or import paths")
    p.add_argument("--agent-kwargs", default="{}", help="JSON keyword arguments for the agent(s)")
    p.add_argument("--llm", default=None,
                   help="LLM backend for LLM agents (cog-ga): embedded, scripted, hf:<path>, "
                        "openai:<model>[@<base_url>]; same as --agent-kwargs '{\"llm\": ...}'")
    p.add_argument("--checkpoint", default=None,
                   help="checkpoint file for learned agents (cma); same as --agent-kwargs '{\"checkpoint\": ...}'")
    p.add_argument("--split", default="val_unseen")
    p.add_argument("--episodes", type=int, default=20, help="first N episodes of the split")
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--out", required=True, help="output folder (re-running resumes)")
    add_env_args(p)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    return p.parse_args(argv)


def main(argv: list[str] | None = None) -> int:
    """Run the evaluation; exit code 0 on success, 2 on bad input."""
    from agents.runner import evaluate, format_table

    from scripts.compare import env_kwargs_from

    args = parse_args(argv)
    try:
        env_kwargs = env_kwargs_from(args)
        agent_kwargs = json.loads(args.agent_kwargs)
    except (json.JSONDecodeError, ValueError) as err:
        print(f"vlnce-eval: --env-kwargs/--agent-kwargs must be JSON objects ({err}).", file=sys.stderr)
        return 2
    if args.llm:
        agent_kwargs["llm"] = args.llm
    if args.checkpoint:
        agent_kwargs["checkpoint"] = args.checkpoint
    agents = [a.strip() for a in args.agent.split(",") if a.strip()]
    summaries = []
    try:
        for agent in agents:
            out = Path(args.out) / agent.replace(":", "_").replace("/", "_") if len(agents) > 1 else Path(args.out)
            summaries.append(evaluate(agent, out, args.split, args.episodes, args.workers, env_kwargs,
                                      agent_kwargs, args.seed, progress=not args.quiet))
    except (ValueError, TypeError) as err:
        print(f"vlnce-eval: {err}", file=sys.stderr)
        return 2
    table = format_table(summaries)
    print(table)
    Path(args.out).mkdir(parents=True, exist_ok=True)
    (Path(args.out) / "table.md").write_text(table + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
