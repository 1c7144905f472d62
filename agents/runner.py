"""Run agents over episodes: one JSON line per finished episode, resumable, optionally parallel.

Results go to ``OUT/episodes.jsonl`` as each episode finishes (so an interrupted run loses at
most the episodes in flight) and ``OUT/summary.json`` at the end. Running again with the same
``OUT`` skips the episodes already recorded there.
"""

from __future__ import annotations

import json
import multiprocessing as mp
import time
import traceback
from pathlib import Path

import gymnasium as gym
from tqdm import tqdm

import vlnce_gym  # noqa: F401  (registers the env)
from agents.base import make_agent
from vlnce_gym.metrics import METRIC_KEYS, summarize

_WORKER: dict = {}


def run_episode(env: gym.Env, agent, episode_index: int) -> dict:
    """Run one episode to its end; returns the JSON-safe record with ``info["vln"]`` metrics."""
    t0 = time.perf_counter()
    obs, info = env.reset(options={"episode_index": episode_index})
    agent.reset(obs, info)
    privileged = bool(getattr(agent, "privileged", False))
    decide = 0.0
    while True:
        t = time.perf_counter()
        action = agent.act(obs, info) if privileged else agent.act(obs)
        decide += time.perf_counter() - t
        obs, _, terminated, truncated, info = env.step(action)
        if terminated or truncated:
            break
    raw = env.unwrapped
    record = {
        "episode_index": episode_index,
        "episode_id": info["episode_id"],
        "scene_id": info["scene_id"],
        **info["vln"],
        "invalid_actions": info["invalid_actions"],
        "seconds": time.perf_counter() - t0,
        "decision_seconds": decide,
        "path": [[round(float(p[0]), 3), round(float(p[1]), 3)] for p in raw.trajectory],
    }
    stats = getattr(agent, "episode_stats", None)
    if callable(stats):
        record.update(stats())
    trace = getattr(agent, "episode_trace", None)
    if callable(trace):
        record["_trace"] = trace()  # written to OUT/traces/, not into the JSON lines
    return record


def _init_worker(env_kwargs: dict, agent_spec: str, agent_kwargs: dict, seed: int) -> None:
    try:
        import torch

        torch.set_num_threads(1)
    except ImportError:  # pragma: no cover
        pass
    _WORKER["env"] = gym.make("VLNCE-Waypoint-v0", **env_kwargs)
    _WORKER["agent"] = make_agent(agent_spec, agent_kwargs, seed=seed)


def _run_in_worker(index: int) -> dict:
    for attempt in (1, 2):  # one retry, then the error is recorded
        try:
            return run_episode(_WORKER["env"], _WORKER["agent"], index)
        except Exception as err:  # noqa: BLE001 - recorded, never lost
            error = f"{type(err).__name__}: {err}"
            trace = traceback.format_exc(limit=5)
    return {"episode_index": index, "error": error, "traceback": trace, "attempts": attempt}


def write_trace(out: Path, record: dict, trace: dict) -> Path:
    """An agent's per-episode trace (prompts, answers, choices...) as OUT/traces/<index>.json."""
    folder = out / "traces"
    folder.mkdir(exist_ok=True)
    path = folder / f"{int(record['episode_index']):05d}.json"
    tmp = path.with_suffix(".tmp")
    tmp.write_text(json.dumps({"episode_id": record.get("episode_id"), **trace}, indent=1, default=str))
    tmp.replace(path)
    record["trace"] = str(path.relative_to(out))
    return path


def load_records(path: Path) -> dict[int, dict]:
    """Records already in a JSONL file, by episode index (a torn last line is ignored)."""
    records: dict[int, dict] = {}
    if path.exists():
        for line in path.read_text().splitlines():
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                continue
            records[int(r["episode_index"])] = r
    return records


def evaluate(agent_spec: str, out_dir: str | Path, split: str = "val_unseen", episodes: int = 20,
             workers: int = 1, env_kwargs: dict | None = None, agent_kwargs: dict | None = None,
             seed: int = 0, progress: bool = True) -> dict:
    """Evaluate one agent on the first ``episodes`` episodes of a split (resumable).

    Returns:
        The summary: metric means over the successful runs, episode and failure counts.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    env_kwargs = dict(env_kwargs or {}, split=split)
    lines = out / "episodes.jsonl"
    done = {i: r for i, r in load_records(lines).items() if "error" not in r}
    todo = [i for i in range(episodes) if i not in done]
    bar = tqdm(total=episodes, initial=episodes - len(todo), desc=f"{agent_spec}", disable=not progress,
               unit="ep")
    with lines.open("a") as f:
        def record(r: dict) -> None:
            trace = r.pop("_trace", None)
            if trace is not None:
                write_trace(out, r, trace)
            done[r["episode_index"]] = r
            f.write(json.dumps(r) + "\n")
            f.flush()
            bar.update(1)
            ok = [d for d in done.values() if "error" not in d]
            if ok:
                bar.set_postfix(SR=f"{sum(d['sr'] for d in ok) / len(ok):.2f}")

        if workers <= 1:
            _init_worker(env_kwargs, agent_spec, agent_kwargs or {}, seed)
            for i in todo:
                record(_run_in_worker(i))
        else:
            ctx = mp.get_context("forkserver")
            with ctx.Pool(workers, _init_worker, (env_kwargs, agent_spec, agent_kwargs or {}, seed)) as pool:
                for r in pool.imap_unordered(_run_in_worker, todo):
                    record(r)
    bar.close()
    rows = [done[i] for i in range(episodes) if i in done]
    ok = [r for r in rows if "error" not in r]
    summary = {"agent": agent_spec, "split": split, "failed": len(rows) - len(ok)}
    if ok:
        summary.update(summarize([{k: r[k] for k in METRIC_KEYS} for r in ok]))
        summary["seconds_per_step"] = sum(r["seconds"] for r in ok) / max(1, sum(r["steps"] for r in ok))
        for key in ("llm_calls", "prompt_tokens"):
            if all(key in r for r in ok):
                summary[f"{key}_per_step"] = sum(r[key] for r in ok) / max(1, sum(r["steps"] for r in ok))
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


TABLE_KEYS = ("ne", "tl", "sr", "osr", "spl", "ndtw", "sdtw", "steps", "seconds_per_step")


def format_table(summaries: list[dict]) -> str:
    """A Markdown table, one row per agent."""
    head = "| agent | episodes | " + " | ".join(k.upper() if k not in ("steps", "seconds_per_step")
                                                else k for k in TABLE_KEYS) + " |"
    sep = "|" + "---|" * (len(TABLE_KEYS) + 2)
    rows = [head, sep]
    for s in summaries:
        vals = []
        for k in TABLE_KEYS:
            v = s.get(k)
            vals.append("-" if v is None else (f"{v:.2f}" if k in ("ne", "tl", "steps") else f"{v:.3f}"))
        rows.append(f"| {s['agent']} | {s.get('episodes', 0)} | " + " | ".join(vals) + " |")
    return "\n".join(rows)
