"""The evaluation command line: ``vlnce-compare`` and ``vlnce-eval`` (the same command).

    vlnce-compare --agents random,forward,oracle --split val_unseen --episodes 100 --out runs/compare
    vlnce-compare --agents cog-ga,cma --llm embedded --workers 2 --episode-timeout 300 --out runs/c2
    vlnce-compare --agents random,oracle --ray --workers 2 --out runs/ray     # a local Ray instance
    vlnce-eval --agent my_pkg.agent:MyAgent --agent-kwargs '{"temperature": 0.1}' --out runs/mine

``vlnce-eval`` is ``vlnce-compare`` with ``--agent`` for ``--agents`` and no report by default.
Both write OUT/<agent>/episodes.jsonl (one JSON line per episode, resumable), OUT/table.md,
OUT/table.html, OUT/summary.json and, with ``--report-episodes N``, OUT/report/index.html.

Exit codes: 0 every episode finished; 1 an episode failed (``--allow-failures`` turns this into
0) or the run could not go on (the cause in one line); 2 bad options; 130 interrupted (Ctrl-C:
the finished episodes are on disk and the same command resumes).
"""

from __future__ import annotations

import argparse
import html
import inspect
import json
import sys
from pathlib import Path


def _int_at_least(low: int, high: int | None = None):
    def parse(text: str) -> int:
        try:
            value = int(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}") from None
        if value < low or (high is not None and value > high):
            raise argparse.ArgumentTypeError(
                f"must be {low}-{high}, got {value}" if high is not None else f"must be >= {low}, got {value}")
        return value
    return parse


def _positive_seconds(text: str) -> float:
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected seconds, got {text!r}") from None
    if not value > 0 or value != value:
        raise argparse.ArgumentTypeError(f"must be > 0 seconds, got {text}")
    return value


def add_env_args(p: argparse.ArgumentParser) -> None:
    """The env options :func:`env_kwargs_from` reads."""
    p.add_argument("--resolution", type=_int_at_least(8, 2048), default=None,
                   help="panorama view size in pixels (8-2048)")
    p.add_argument("--shader", default=None, choices=("auto", "rt", "raster"))
    p.add_argument("--no-render", action="store_true", help="skip rendering (agents that ignore images)")
    p.add_argument("--env-kwargs", default="{}", help="JSON EnvConfig overrides")
    p.add_argument("--scenes-dir", default=None,
                   help="folder holding mp3d/<scan>/<scan>.glb for an episode file's mesh scenes")


def env_kwargs_from(args: argparse.Namespace) -> dict:
    """EnvConfig overrides from --env-kwargs, --resolution, --shader, --no-render, --scenes-dir."""
    env_kwargs = json.loads(args.env_kwargs)
    if not isinstance(env_kwargs, dict):
        raise ValueError("--env-kwargs must be a JSON object, e.g. '{\"max_steps\": 20}'.")
    sensor = dict(env_kwargs.pop("sensor", {}))
    if args.resolution is not None:
        sensor.update(width=args.resolution, height=args.resolution)
    if args.shader:
        sensor["shader"] = args.shader
    if sensor:
        env_kwargs["sensor"] = sensor
    if args.no_render:
        env_kwargs["render"] = False
    if args.scenes_dir:
        env_kwargs["scenes_dir"] = args.scenes_dir
    return env_kwargs


def parse_agents(text: str) -> dict[str, str]:
    """'random,cma-seed1=cma' -> {name: agent spec} in order; a repeated name is refused."""
    out: dict[str, str] = {}
    for item in (a.strip() for a in text.split(",")):
        if not item:
            continue
        name, sep, spec = item.partition("=")
        name, spec = (name.strip(), spec.strip()) if sep else (item, item)
        if not name or not spec:
            raise ValueError(f"agent {item!r} must be a name or NAME=AGENT, e.g. cma-seed1=cma.")
        if name in out:
            raise ValueError(f"agent name {name!r} appears twice; give each run its own NAME=AGENT.")
        out[name] = spec
    return out


def agent_kwargs_for(agents, raw: dict, llm: str | None, checkpoint: str | None) -> dict:
    """Per-agent kwargs: a mapping keyed by agent names, or one object shared by all.

    ``--llm`` / ``--checkpoint`` go only to agents whose constructor takes them, so one command
    line serves a mix of agents; any other option an agent does not take is refused by the runner.
    """
    from agents.base import resolve_agent_class

    specs = agents if isinstance(agents, dict) else {a: a for a in agents}
    per_agent = bool(raw) and all(k in specs and isinstance(v, dict) for k, v in raw.items())
    out = {}
    for a, spec in specs.items():
        kw = dict(raw.get(a, {}) if per_agent else raw)
        try:
            params = inspect.signature(resolve_agent_class(spec)).parameters
        except (TypeError, ValueError):
            params = {}
        takes_any = any(p.kind is inspect.Parameter.VAR_KEYWORD for p in params.values())
        for key, value in (("llm", llm), ("checkpoint", checkpoint)):
            if value and (key in params or takes_any):
                kw.setdefault(key, value)
        out[a] = kw
    return out


def build_parser(prog: str) -> argparse.ArgumentParser:
    """The options of both commands (``vlnce-eval`` names the agent flag ``--agent``)."""
    eval_cmd = prog == "vlnce-eval"
    p = argparse.ArgumentParser(prog=prog, description=__doc__.splitlines()[0])
    p.add_argument("--agent" if eval_cmd else "--agents", dest="agents", required=True,
                   help="comma-separated registered names (random, forward, oracle, cma, cog-ga, "
                        "cog-ga-rules) or import paths 'package.module:Class'; NAME=AGENT runs an agent "
                        "under its own name (cma-seed1=cma), so one agent can appear with several kwargs")
    p.add_argument("--agent-kwargs", default="{}",
                   help="JSON object for every agent, or a mapping agent -> object, e.g. "
                        "'{\"random\": {\"stop_probability\": 0.1}}'")
    p.add_argument("--llm", default=None,
                   help="LLM backend for the agents that take one (cog-ga): embedded, scripted, hf:<path>, "
                        "openai:<model>[@<base_url>]")
    p.add_argument("--checkpoint", default=None, help="checkpoint for the agents that take one (cma)")
    p.add_argument("--split", default="val_unseen")
    p.add_argument("--episodes", type=_int_at_least(1), default=20, help="first N episodes of the split")
    p.add_argument("--start", type=_int_at_least(0), default=0,
                   help="begin at this episode: run episodes START .. EPISODES-1 (e.g. the part of a split no "
                        "choice was made on)")
    p.add_argument("--workers", type=_int_at_least(1), default=1, help="local processes (or Ray actors with --ray)")
    p.add_argument("--ray", nargs="?", const=True, default=None, metavar="ADDRESS",
                   help="run on Ray: no address = start a local instance; 'auto' or ray://host:port")
    p.add_argument("--episode-timeout", type=_positive_seconds, default=None, metavar="SECONDS",
                   help="wall-clock budget per episode; past it the episode is recorded as failed")
    p.add_argument("--allow-failures", action="store_true",
                   help="exit 0 even when some episodes failed (they are still reported)")
    p.add_argument("--out", required=True, help="output folder (re-running resumes)")
    add_env_args(p)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--report-episodes", type=_int_at_least(0), default=0 if eval_cmd else 10,
                   help="episode pages in OUT/report (0 = no report)")
    p.add_argument("--report-resolution", type=_int_at_least(8, 2048), default=96,
                   help="view size of the report's strips")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    return p


def write_tables(out: Path, summaries: list[dict], command: str, runs: dict[str, Path] | None = None) -> str:
    """OUT/table.md, OUT/table.html and OUT/summary.json; returns the Markdown tables.

    With ``runs`` (agent name -> run folder) the tables carry 95% bootstrap intervals for SR and
    SPL, paired tests between agents on their common episodes and seeds as mean +- sd
    (:func:`agents.tables.comparison_table`).
    """
    from agents.report import CSS, table_html, table_markdown
    from agents.runner import load_records
    from agents.runner.records import write_json_atomic
    from agents.tables import comparison_table, with_intervals

    if runs:
        records = {name: load_records(Path(run) / "episodes.jsonl") for name, run in runs.items()}
        summaries = with_intervals(summaries, records)
        md = comparison_table(summaries, records)
        body = comparison_table(summaries, records, fmt="html")
    else:
        md, body = table_markdown(summaries), table_html(summaries)
    (out / "table.md").write_text(md + "\n")
    (out / "table.html").write_text(
        f"<!DOCTYPE html><html><head><meta charset='utf-8'><title>vlnce-compare</title><style>{CSS}</style>"
        f"</head><body><h1>Comparison</h1><p><code>{html.escape(command)}</code></p>{body}"
        "<p><a href='report/index.html'>report</a></p></body></html>\n")
    write_json_atomic(out / "summary.json", {"command": command, "agents": summaries})
    return md


def run_dir(out: Path, agent: str) -> Path:
    """OUT/<agent> with the characters of an import path made file-name safe."""
    return out / agent.replace(":", "_").replace("/", "_")


def main(argv: list[str] | None = None, prog: str = "vlnce-compare") -> int:
    """Run the agents on the same episodes; see the module docstring for the exit codes."""
    from agents.runner import RunAborted, RunFolderBusy, WorkerStartupError, evaluate

    args = build_parser(prog).parse_args(argv)
    try:
        agents = parse_agents(args.agents)
    except ValueError as err:
        print(f"{prog}: {err}", file=sys.stderr)
        return 2
    if not agents:
        print(f"{prog}: no agent named; pass at least one, e.g. random,oracle.", file=sys.stderr)
        return 2
    try:
        raw = json.loads(args.agent_kwargs)
        if not isinstance(raw, dict):
            raise ValueError("--agent-kwargs must be a JSON object")
        env_kwargs = env_kwargs_from(args)
        kwargs = agent_kwargs_for(agents, raw, args.llm, args.checkpoint)
    except (json.JSONDecodeError, ValueError) as err:
        print(f"{prog}: bad option ({err}); --agent-kwargs and --env-kwargs take JSON objects.", file=sys.stderr)
        return 2
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    summaries = []
    try:
        for a, spec in agents.items():
            summaries.append(evaluate(spec, run_dir(out, a), args.split, args.episodes, args.workers, env_kwargs,
                                      kwargs[a], args.seed, progress=not args.quiet, ray=args.ray,
                                      episode_timeout=args.episode_timeout, name=a, start=args.start))
    except (ValueError, TypeError) as err:
        print(f"{prog}: {' '.join(str(err).split())}", file=sys.stderr)
        return 2
    except (RunFolderBusy, WorkerStartupError, RunAborted) as err:
        print(f"{prog}: {' '.join(str(err).split())}", file=sys.stderr)
        return 1
    except KeyboardInterrupt:
        print(f"{prog}: interrupted; every finished episode is saved in {out}, and the same command "
              "resumes from there.", file=sys.stderr)
        return 130
    command = f"{prog} " + " ".join(argv if argv is not None else sys.argv[1:])
    print(write_tables(out, summaries, command, {a: run_dir(out, a) for a in agents}))
    if args.report_episodes > 0:
        from agents.report import build_report

        index = build_report(out, out / "report", args.report_episodes, args.report_resolution,
                             progress=not args.quiet)
        print(f"report: {index}")
    failed = [s for s in summaries if s.get("failed")]
    for s in failed:
        print(f"{prog}: {s['agent']}: {s['failed']} of {s['failed'] + s['episodes']} episodes failed; first: "
              f"{s['first_error']}", file=sys.stderr)
    return 1 if failed and not args.allow_failures else 0


def eval_main(argv: list[str] | None = None) -> int:
    """``vlnce-eval``: the same command with ``--agent`` and no report unless asked."""
    return main(argv, prog="vlnce-eval")


if __name__ == "__main__":
    sys.exit(main())
