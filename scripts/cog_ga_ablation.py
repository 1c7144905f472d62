"""Reproduce the paper's ablation table on our benchmark: full Cog-GA, -reflection, -rationalization,
-cognitive map, the rules baseline ``cog-ga-rules`` (labelled as such) and the random agent for
scale, on the same episodes.

    python -m scripts.cog_ga_ablation --split val_unseen --episodes 50 --out runs/ablation

The ablations are of the LLM planner (agent ``cog-ga``) and change what the LLM reads:
(-) cognitive map = no history/observation chains, (-) reflection = no memories, (-)
rationalization = the raw sub-instruction (``--agent cog-ga-rules`` ablates the rules baseline).

Each variant's episodes land in OUT/<variant>/ (resumable); the table goes to OUT/ablation.md.
By default every variant runs the shipped adapter (trained with random section dropout); with
``--variant-adapters '{"rationalization": "runs/planner/rat/adapter"}'`` a variant runs the
adapter trained on its own ablated prompt (``train_planner train --ablate rationalization``),
and ``--variants full,rationalization`` runs only those rows.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

VARIANTS: dict[str, dict] = {
    "Cog-GA (full)": {},
    "(-) reflection": {"reflection": "off"},
    "(-) rationalization": {"rationalization": False},
    "(-) cognitive map": {"cognitive_map": False},
}
KEYS = dict(zip(("full", "reflection", "rationalization", "cognitive_map"), VARIANTS))  # short name -> row


def variant_plan(variants: str, variant_adapters: str) -> list[tuple[str, dict]]:
    """(row name, agent kwargs) of each variant to run, from ``--variants`` and ``--variant-adapters``."""
    names = [v.strip() for v in variants.split(",") if v.strip()] if variants else list(KEYS)
    adapters = json.loads(variant_adapters or "{}")
    for key in [*names, *adapters]:
        if key not in KEYS:
            raise ValueError(f"unknown variant {key!r}; use one of {sorted(KEYS)}.")
    plan = []
    for key in names:
        kw = dict(VARIANTS[KEYS[key]])
        name = KEYS[key]
        if key in adapters:
            kw["adapter"] = adapters[key]
            name += " [own adapter]" if key != "full" else ""
        plan.append((name, kw))
    return plan


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """Command-line options."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--split", default="val_unseen")
    p.add_argument("--episodes", type=int, default=50)
    p.add_argument("--llm", default="embedded")
    p.add_argument("--resolution", type=int, default=96)
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--out", default="runs/ablation")
    p.add_argument("--agent-kwargs", default="{}", help="JSON kwargs shared by every variant")
    p.add_argument("--agent", default="cog-ga", help="the agent whose components are ablated")
    p.add_argument("--full-run", default=None,
                   help="the full agent's run folder to pair each variant with (default OUT/Cog-GA_full, if run)")
    p.add_argument("--variants", default="", help="comma-separated subset of full,reflection,rationalization,"
                                                  "cognitive_map (default: all)")
    p.add_argument("--variant-adapters", default="{}",
                   help='JSON {variant: adapter folder}: that variant runs its own adapter, e.g. one trained '
                        'with `train_planner train --ablate rationalization`')
    p.add_argument("--no-rules", action="store_true", help="skip the cog-ga-rules baseline row")
    p.add_argument("--no-random", action="store_true", help="skip the random-agent row")
    p.add_argument("--quiet", action="store_true")
    return p.parse_args(argv)


def cache_hits_per_step(folder: Path) -> float | None:
    """Prompt-cache hits per step in a run folder (variants share prompts, so later ones hit more)."""
    from agents.runner import load_records

    rows = [r for r in load_records(folder / "episodes.jsonl").values() if "error" not in r]
    if not rows or not all("cache_hits" in r for r in rows):
        return None
    return sum(r["cache_hits"] for r in rows) / max(1, sum(r["steps"] for r in rows))


def table(rows: list[tuple[str, dict, float | None]]) -> str:
    """Markdown: SR / OSR / SPL as in the paper, plus NE, TL, steps, LLM calls and cache hits per step."""
    lines = ["| method | episodes | SR | OSR | SPL | NE | TL | steps | LLM calls/step | cache hits/step |",
             "|---|" + "---|" * 9]
    for name, s, hits in rows:
        calls = s.get("llm_calls_per_step")
        lines.append(f"| {name} | {s.get('episodes', 0)} | {100 * s.get('sr', 0):.1f} | {100 * s.get('osr', 0):.1f} | "
                     f"{100 * s.get('spl', 0):.1f} | {s.get('ne', 0):.2f} | {s.get('tl', 0):.2f} | "
                     f"{s.get('steps', 0):.2f} | {'-' if calls is None else f'{calls:.2f}'} | "
                     f"{'-' if hits is None else f'{hits:.2f}'} |")
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run every variant and print the table."""
    from agents.runner import evaluate

    args = parse_args(argv)
    shared = dict(json.loads(args.agent_kwargs), llm=args.llm)
    env = {"sensor": {"width": args.resolution, "height": args.resolution}}
    out = Path(args.out)
    try:
        plan = variant_plan(args.variants, args.variant_adapters)
    except ValueError as e:
        print(f"cog_ga_ablation: {e}", file=sys.stderr)
        return 2
    rows, folders = [], []
    for name, kw in plan:
        folder = out / name.replace(" [own adapter]", "_own").strip("()- ").replace(" ", "_").replace("(", "").replace(")", "")
        folders.append(folder)
        label = name if args.agent == "cog-ga" else f"{name} [{args.agent}]"
        rows.append((label, evaluate(args.agent, folder, args.split, args.episodes, args.workers, env,
                                     dict(shared, **kw), progress=not args.quiet), cache_hits_per_step(folder)))
    if not args.no_rules and args.agent != "cog-ga-rules":
        rows.append(("rules baseline (cog-ga-rules)", evaluate(
            "cog-ga-rules", out / "rules", args.split, args.episodes, args.workers, env, shared,
            progress=not args.quiet), cache_hits_per_step(out / "rules")))
    if not args.no_random:
        rows.append(("random", evaluate("random", out / "random", args.split, args.episodes, args.workers, env,
                                        {}, progress=not args.quiet), None))
    text = table(rows)
    full = Path(args.full_run) if args.full_run else out / "Cog-GA_full"
    variants = [f for f in folders if f != full]
    if (full / "episodes.jsonl").exists() and variants:
        from scripts.pair_runs import pair_table

        text += "\n\nPaired with the full agent:\n\n" + pair_table([full, *variants])
    out.mkdir(parents=True, exist_ok=True)
    (out / "ablation.md").write_text(text + "\n")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
