"""Agent benchmark: episodes/minute per agent, per-step time split, and the --workers speed-up.

    python scripts/benchmark_agents.py --agents random,forward,oracle --episodes 12 --resolution 224
    python scripts/benchmark_agents.py --agents cog-ga --llm embedded --speedup-agent forward
    python scripts/benchmark_agents.py --agents forward --episodes 4 --speedup-episodes 60 \
        --speedup-resolutions 64,128,224 --repeats 3

For each agent, an in-process run (``--workers 1``) over the same episodes gives episodes per
minute and the time per step split into rendering, candidate prediction, decision (policy or LLM)
and the rest of the env; with ``--repeats N`` it runs N times and reports medians (each run's
seconds per step beside them), e.g. the Cog-GA speed figure of docs/cog_ga.md:
``--agents cog-ga --llm embedded --agent-kwargs '{"cache": null}' --episodes 4 --resolution 96
--speedup-agent '' --repeats 3``. Then ``--speedup-agent`` runs the same episodes with 1 and with 2 worker
processes, back to back in this one invocation (``--repeats`` pairs per resolution in
``--speedup-resolutions``), and the speed-up is the ratio of episodes/minute. Steady-state figures
leave out the time until every process has finished its first episode (process start, imports,
the first scene and render); wall-clock figures include it. The output goes to OUT/benchmark.md and OUT/benchmark.json.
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
    from agents.runner.records import RECORDS

    return list(load_records(run / RECORDS).values())


def median_row(runs: list[dict]) -> dict:
    """One agent's row from repeated serial runs: the median of every number, each run's s/step kept."""
    import statistics

    row = {k: (statistics.median(r[k] for r in runs) if isinstance(v, (int, float)) else v)
           for k, v in runs[0].items()}
    row["repeats"] = len(runs)
    row["seconds_per_step_runs"] = [round(r["seconds_per_step"], 3) for r in runs]
    return row


def bench_agent(agent: str, out: Path, args, env_kwargs: dict, kwargs: dict, rep: int = 0) -> dict:
    """One serial run; returns episodes/minute and the per-step split."""
    from agents.runner import evaluate

    run = out / (f"{agent.replace(':', '_')}_w1" + (f"_{rep}" if rep else ""))
    shutil.rmtree(run, ignore_errors=True)
    s = evaluate(agent, run, args.split, args.episodes, 1, env_kwargs, kwargs, progress=not args.quiet)
    recs = [r for r in _records(run) if "error" not in r]
    warm = recs[1:] or recs  # the first episode includes the process's first render
    steps = max(1, sum(r["steps"] for r in warm))
    split = {k: sum(r["timing"][k] for r in warm) / steps for k in ("render", "candidates", "decision", "env")}
    return {"agent": agent, "episodes": len(recs), "steps_per_episode": s.get("steps", 0.0),
            "episodes_per_minute_wall": s.get("episodes_per_minute", 0.0),
            "episodes_per_minute": 60.0 * len(warm) / max(1e-9, sum(r["seconds"] for r in warm)),
            "seconds_per_step": sum(r["seconds"] for r in warm) / steps,
            **{f"{k}_s": v for k, v in split.items()}}


def bench_speedup(agent: str, out: Path, args, env_kwargs: dict, kwargs: dict) -> dict:
    """The same episodes with 1 and 2 worker processes, back to back, ``--repeats`` times.

    Repeats alternate workers 1 and 2, so a burst of load from another tenant of the machine
    hits both; the figures are medians over the repeats (each repeat's own ratio is kept too).
    """
    import gc
    import statistics

    from agents.runner import evaluate

    width = env_kwargs["sensor"]["width"]
    tries: list[dict] = []
    for rep in range(args.repeats):
        one = {}
        for w in (1, 2):
            gc.collect()  # every evaluate() builds and closes its own workers and envs
            run = out / f"{agent.replace(':', '_')}_r{width}_speedup_w{w}_{rep}"
            shutil.rmtree(run, ignore_errors=True)
            t = time.perf_counter()
            evaluate(agent, run, args.split, args.speedup_episodes, w, env_kwargs, kwargs,
                     progress=not args.quiet)
            wall = time.perf_counter() - t
            one[f"w{w}_wall_s"] = wall
            one[f"w{w}_episodes_per_minute_wall"] = 60.0 * args.speedup_episodes / wall
            one[f"w{w}_episodes_per_minute"] = steady_rate(_records(run), w)
        one["speedup_wall"] = one["w2_episodes_per_minute_wall"] / one["w1_episodes_per_minute_wall"]
        one["speedup"] = one["w2_episodes_per_minute"] / one["w1_episodes_per_minute"]
        tries.append(one)
    res = {k: statistics.median(t[k] for t in tries) for k in tries[0]}
    res.update(agent=agent, episodes=args.speedup_episodes, resolution=width, repeats=len(tries),
               speedups=[round(t["speedup"], 3) for t in tries],
               speedups_wall=[round(t["speedup_wall"], 3) for t in tries])
    return res


def to_markdown(rows: list[dict], speedups: list[dict], header: str) -> str:
    """The two tables of the benchmark."""
    lines = [header, "", "| agent | episodes | episodes/min | s/step | render | candidates | decision | "
             "env other | steps/episode |", "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        each = ("" if r.get("repeats", 1) == 1 else
                " (" + " / ".join(f"{v:.3f}" for v in r["seconds_per_step_runs"]) + ")")
        lines.append(f"| {r['agent']} | {r['episodes']} | {r['episodes_per_minute']:.1f} | "
                     f"{r['seconds_per_step']:.3f}{each} | {r['render_s']:.3f} | {r['candidates_s']:.3f} | "
                     f"{r['decision_s']:.4f} | {r['env_s']:.3f} | {r['steps_per_episode']:.2f} |")
    if speedups:
        lines += ["", "| agent | pixels | episodes x repeats | workers 1 ep/min | workers 2 ep/min | "
                  "speed-up (each repeat) | speed-up incl. start-up (wall 1 / 2) |",
                  "|---|---|---|---|---|---|---|"]
        for sp in speedups:
            each = ", ".join(f"{v:.2f}" for v in sp["speedups"])
            lines.append(
                f"| {sp['agent']} | {sp['resolution']} | {sp['episodes']} x {sp['repeats']} | "
                f"{sp['w1_episodes_per_minute']:.1f} | {sp['w2_episodes_per_minute']:.1f} | "
                f"{sp['speedup']:.2f}x ({each}) | {sp['speedup_wall']:.2f}x "
                f"({sp['w1_wall_s']:.0f} s / {sp['w2_wall_s']:.0f} s) |")
        lines += ["", "Speed-ups are medians over the repeats; steady state leaves out the time until "
                  "every worker has finished its first episode."]
    return "\n".join(lines)


def _resolutions(text: str) -> list[int]:
    try:
        values = [int(v) for v in text.split(",") if v.strip()]
    except ValueError:
        raise ValueError(f"--speedup-resolutions takes pixel sizes like 64,224, got {text!r}.") from None
    if not values:
        raise ValueError("--speedup-resolutions needs at least one pixel size, e.g. 224.")
    return values


def main(argv: list[str] | None = None) -> int:
    """Run the benchmark and write OUT/benchmark.md and OUT/benchmark.json."""
    from agents.cli import agent_kwargs_for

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
    p.add_argument("--speedup-resolutions", default=None,
                   help="comma-separated pixel sizes for the workers 1 vs 2 run (default: --resolution)")
    p.add_argument("--repeats", type=int, default=1, help="serial runs per agent, and workers 1 / 2 pairs per resolution "
                        "(medians; each run's s/step shown)")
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
        if args.repeats < 1:
            raise ValueError(f"--repeats must be at least 1, got {args.repeats}.")
        sizes = _resolutions(args.speedup_resolutions or str(args.resolution))
        rows = [median_row([bench_agent(a, out, args, env_kwargs, kwargs[a], rep) for rep in range(args.repeats)])
                for a in agents]
        speedups = [bench_speedup(args.speedup_agent, out, args,
                                  {"sensor": {**env_kwargs["sensor"], "width": n, "height": n}},
                                  kwargs[args.speedup_agent])
                    for n in sizes] if args.speedup_agent else []
    except (ValueError, TypeError, json.JSONDecodeError) as err:
        print(f"benchmark_agents: {err}", file=sys.stderr)
        return 2
    header = (f"`python scripts/benchmark_agents.py {' '.join(argv if argv is not None else sys.argv[1:])}` "
              f"({args.split}, {args.resolution}x{args.resolution} {args.shader}; seconds per step, "
              "steady state without each process's first episode)")
    md = to_markdown(rows, speedups, header)
    (out / "benchmark.md").write_text(md + "\n")
    (out / "benchmark.json").write_text(json.dumps({"agents": rows, "speedup": speedups}, indent=2))
    print(md)
    return 0


if __name__ == "__main__":
    sys.exit(main())
