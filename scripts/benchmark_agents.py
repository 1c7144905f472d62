"""Agent benchmark: episodes/minute per agent, per-step time split, and the --workers speed-up.

    python scripts/benchmark_agents.py --agents random,forward,oracle --episodes 12 --resolution 224
    python scripts/benchmark_agents.py --agents cog-ga --llm embedded --speedup-agent forward

For each agent, one in-process run (``--workers 1``) over the same episodes gives episodes per
minute and the time per step split into rendering, candidate prediction, decision (policy or LLM)
and the rest of the env. Then ``--speedup-agent`` runs the same episodes with 1 and with 2 worker
processes, back to back in this one invocation, and the speed-up is the ratio of episodes/minute.
Steady-state figures leave out each process's first episode (which compiles the shaders);
wall-clock figures include start-up. The output goes to OUT/benchmark.md and OUT/benchmark.json.
"""

from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from pathlib import Path


def steady_rate(records: list[dict], workers: int) -> float:
    """Episodes per minute between the moment every worker finished its first episode and the end."""
    ok = sorted((r for r in records if "error" not in r), key=lambda r: r["finished_at"])
    firsts = {}
    for r in ok:
        firsts.setdefault(r.get("worker"), r["finished_at"])
    t0 = max(firsts.values()) if len(firsts) >= workers else ok[0]["finished_at"]
    after = [r for r in ok if r["finished_at"] > t0]
    span = (after[-1]["finished_at"] - t0) if after else 0.0
    return 60.0 * len(after) / span if span > 0 else float("nan")


def _records(run: Path) -> list[dict]:
    from agents.runner import load_records

    return list(load_records(run / "episodes.jsonl").values())


def bench_agent(agent: str, out: Path, args, env_kwargs: dict, kwargs: dict) -> dict:
    """One serial run; returns episodes/minute and the per-step split."""
    from agents.runner import evaluate

    run = out / f"{agent.replace(':', '_')}_w1"
    shutil.rmtree(run, ignore_errors=True)
    s = evaluate(agent, run, args.split, args.episodes, 1, env_kwargs, kwargs, progress=not args.quiet)
    recs = [r for r in _records(run) if "error" not in r]
    warm = recs[1:] or recs  # the first episode compiles shaders
    steps = max(1, sum(r["steps"] for r in warm))
    split = {k: sum(r["timing"][k] for r in warm) / steps for k in ("render", "candidates", "decision", "env")}
    return {"agent": agent, "episodes": len(recs), "steps_per_episode": s.get("steps", 0.0),
            "episodes_per_minute_wall": s.get("episodes_per_minute", 0.0),
            "episodes_per_minute": 60.0 * len(warm) / max(1e-9, sum(r["seconds"] for r in warm)),
            "seconds_per_step": sum(r["seconds"] for r in warm) / steps,
            **{f"{k}_s": v for k, v in split.items()}}


def bench_speedup(agent: str, out: Path, args, env_kwargs: dict, kwargs: dict) -> dict:
    """The same episodes with 1 and 2 worker processes, back to back."""
    from agents.runner import evaluate

    import gc

    from agents import runner

    res = {"agent": agent, "episodes": args.speedup_episodes}
    for w in (1, 2):
        runner._WORKER.clear()  # workers 1 starts cold too (a new env compiles its shaders again)
        gc.collect()
        run = out / f"{agent.replace(':', '_')}_speedup_w{w}"
        shutil.rmtree(run, ignore_errors=True)
        t = time.perf_counter()
        evaluate(agent, run, args.split, args.speedup_episodes, w, env_kwargs, kwargs, progress=not args.quiet)
        wall = time.perf_counter() - t
        res[f"w{w}_wall_s"] = wall
        res[f"w{w}_episodes_per_minute_wall"] = 60.0 * args.speedup_episodes / wall
        res[f"w{w}_episodes_per_minute"] = steady_rate(_records(run), w)
    res["speedup_wall"] = res["w2_episodes_per_minute_wall"] / res["w1_episodes_per_minute_wall"]
    res["speedup"] = res["w2_episodes_per_minute"] / res["w1_episodes_per_minute"]
    return res


def to_markdown(rows: list[dict], sp: dict | None, header: str) -> str:
    """The two tables of the benchmark."""
    lines = [header, "", "| agent | episodes | episodes/min | s/step | render | candidates | decision | "
             "env other | steps/episode |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(f"| {r['agent']} | {r['episodes']} | {r['episodes_per_minute']:.1f} | "
                     f"{r['seconds_per_step']:.3f} | {r['render_s']:.3f} | {r['candidates_s']:.3f} | "
                     f"{r['decision_s']:.4f} | {r['env_s']:.3f} | {r['steps_per_episode']:.2f} |")
    if sp:
        lines += ["", "| agent | episodes | workers 1 ep/min | workers 2 ep/min | speed-up | "
                  "speed-up incl. start-up (wall 1 / 2) |", "|---|---|---|---|---|---|",
                  f"| {sp['agent']} | {sp['episodes']} | {sp['w1_episodes_per_minute']:.1f} | "
                  f"{sp['w2_episodes_per_minute']:.1f} | {sp['speedup']:.2f}x | {sp['speedup_wall']:.2f}x "
                  f"({sp['w1_wall_s']:.0f} s / {sp['w2_wall_s']:.0f} s) |"]
    return "\n".join(lines)


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and write OUT/benchmark.md and OUT/benchmark.json."""
    from scripts.compare import agent_kwargs_for

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--agents", default="random,forward,oracle")
    p.add_argument("--agent-kwargs", default="{}")
    p.add_argument("--llm", default=None)
    p.add_argument("--checkpoint", default=None)
    p.add_argument("--split", default="val_unseen")
    p.add_argument("--episodes", type=int, default=12, help="episodes per agent (serial)")
    p.add_argument("--resolution", type=int, default=224)
    p.add_argument("--shader", default="raster", choices=("auto", "rt", "raster"))
    p.add_argument("--speedup-agent", default="forward", help="'' to skip the workers 1 vs 2 run")
    p.add_argument("--speedup-episodes", type=int, default=24)
    p.add_argument("--out", default="runs/bench_agents")
    p.add_argument("--quiet", action="store_true")
    args = p.parse_args(argv)
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    env_kwargs = {"sensor": {"width": args.resolution, "height": args.resolution, "shader": args.shader}}
    agents = [a.strip() for a in args.agents.split(",") if a.strip()]
    try:
        kwargs = agent_kwargs_for(agents + [args.speedup_agent] if args.speedup_agent else agents,
                                  json.loads(args.agent_kwargs), args.llm, args.checkpoint)
        rows = [bench_agent(a, out, args, env_kwargs, kwargs[a]) for a in agents]
        sp = bench_speedup(args.speedup_agent, out, args, env_kwargs, kwargs[args.speedup_agent]) \
            if args.speedup_agent else None
    except (ValueError, TypeError, json.JSONDecodeError) as err:
        print(f"benchmark_agents: {err}", file=sys.stderr)
        return 2
    header = (f"`python scripts/benchmark_agents.py {' '.join(argv if argv is not None else sys.argv[1:])}` "
              f"({args.split}, {args.resolution}x{args.resolution} {args.shader}; seconds per step, "
              "steady state without each process's first episode)")
    md = to_markdown(rows, sp, header)
    (out / "benchmark.md").write_text(md + "\n")
    (out / "benchmark.json").write_text(json.dumps({"agents": rows, "speedup": sp}, indent=2))
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
