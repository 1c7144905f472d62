"""Run agents over episodes: one JSON line per finished episode, resumable, optionally parallel.

Results go to ``OUT/episodes.jsonl`` as each episode finishes (so an interrupted run loses at
most the episodes in flight) and ``OUT/summary.json`` at the end; when a run completes, the
JSON lines are rewritten in episode order, one line per episode. Running again with the same
``OUT`` skips the episodes already recorded there (failed ones are tried again).

Backends: in-process (``workers=1``), ``workers=N`` local processes (one env + agent each), or
Ray actors (``ray=True`` / an address). A worker's exception or crash retries the episode once,
then records it as failed with its error. Each record keeps the per-step story for pictures:
``poses`` (x, y, yaw after each step, index 0 = start), ``offered`` (the candidates offered at
each step in world coordinates, None where invalid), ``actions`` and ``timing`` (seconds spent
rendering, predicting candidates, deciding (the agent's reset and act calls), and in the rest of
the env).
"""

from __future__ import annotations

import json
import multiprocessing as mp
import os
import sys
import time
import traceback
from concurrent.futures import FIRST_COMPLETED, ProcessPoolExecutor, wait
from pathlib import Path

import gymnasium as gym
import numpy as np
from tqdm import tqdm

import vlnce_gym  # noqa: F401  (registers the env)
from agents.base import make_agent, resolve_agent_class
from vlnce_gym.metrics import METRIC_KEYS, summarize

_WORKER: dict = {}
TIMING_KEYS = ("render", "candidates", "decision", "env")


class _TimedPredictor:
    """Wraps a waypoint predictor and adds the seconds spent in ``predict`` to a clock."""

    def __init__(self, inner, clock: dict) -> None:
        self.inner, self.clock = inner, clock

    def predict(self, *args, **kwargs):
        t = time.perf_counter()
        try:
            return self.inner.predict(*args, **kwargs)
        finally:
            self.clock["candidates"] += time.perf_counter() - t

    def __getattr__(self, name):
        return getattr(self.inner, name)


def _instrument(env: gym.Env) -> dict:
    """A clock of render / candidate-prediction seconds for a VLNCEWaypointEnv (once per env)."""
    raw = env.unwrapped
    clock = getattr(raw, "_runner_clock", None)
    if clock is not None:
        return clock
    clock = {"observe": 0.0, "candidates": 0.0}
    raw._runner_clock = clock
    if hasattr(raw, "predictor") and hasattr(raw, "_observe"):
        raw.predictor = _TimedPredictor(raw.predictor, clock)
        observe = raw._observe

        def timed_observe():
            t = time.perf_counter()
            try:
                return observe()
            finally:
                clock["observe"] += time.perf_counter() - t

        raw._observe = timed_observe
    return clock


def _world_candidates(pose, candidates) -> list:
    x, y, yaw = (float(v) for v in pose[:3])
    out = []
    for heading, dist, valid in np.asarray(candidates, dtype=float):
        if valid < 0.5:
            out.append(None)
        else:
            a = yaw + heading
            out.append([round(x + dist * np.cos(a), 3), round(y + dist * np.sin(a), 3)])
    return out


def run_episode(env: gym.Env, agent, episode_index: int) -> dict:
    """Run one episode to its end; returns the JSON-safe record with ``info["vln"]`` metrics."""
    clock = _instrument(env)
    c0 = dict(clock)
    t0 = time.perf_counter()
    obs, info = env.reset(options={"episode_index": episode_index})
    t = time.perf_counter()
    agent.reset(obs, info)  # counted as decision time (an LLM agent may plan here)
    decide = time.perf_counter() - t
    privileged = bool(getattr(agent, "privileged", False))
    poses = [[round(float(v), 4) for v in info["agent_pose"]]]
    offered, actions = [], []
    while True:
        offered.append(_world_candidates(info["agent_pose"], obs["candidates"]))
        t = time.perf_counter()
        action = agent.act(obs, info) if privileged else agent.act(obs)
        decide += time.perf_counter() - t
        actions.append(int(action))
        obs, _, terminated, truncated, info = env.step(action)
        poses.append([round(float(v), 4) for v in info["agent_pose"]])
        if terminated or truncated:
            break
    seconds = time.perf_counter() - t0
    raw = env.unwrapped
    observe = clock["observe"] - c0["observe"]
    cands = clock["candidates"] - c0["candidates"]
    timing = {"render": max(0.0, observe - cands), "candidates": cands, "decision": decide}
    timing["env"] = max(0.0, seconds - sum(timing.values()))
    record = {
        "episode_index": episode_index,
        "episode_id": info["episode_id"],
        "scene_id": info["scene_id"],
        "instruction": info.get("instruction"),
        **info["vln"],
        "invalid_actions": info["invalid_actions"],
        "seconds": seconds,
        "finished_at": time.time(),
        "worker": os.getpid(),
        "decision_seconds": decide,
        "timing": {k: round(v, 5) for k, v in timing.items()},
        "path": [[round(float(p[0]), 3), round(float(p[1]), 3)] for p in raw.trajectory],
        "poses": poses,
        "offered": offered,
        "actions": actions,
    }
    stats = getattr(agent, "episode_stats", None)
    if callable(stats):
        record.update(stats())
    trace = getattr(agent, "episode_trace", None)
    if callable(trace):
        record["_trace"] = trace()  # written to OUT/traces/, not into the JSON lines
    return record


def _init_worker(env_kwargs: dict, agent_spec: str, agent_kwargs: dict, seed: int) -> None:
    # One thread per worker: set before torch is first imported (an agent importing it later
    # reads OMP_NUM_THREADS), and directly when it already is (importing it costs ~3 s).
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(1)
    _WORKER["env"] = gym.make("VLNCE-Waypoint-v0", **env_kwargs)
    _WORKER["agent"] = make_agent(agent_spec, agent_kwargs, seed=seed)
    if "torch" in sys.modules:
        sys.modules["torch"].set_num_threads(1)


def _init_pool_worker(*init_args) -> None:
    """A pool process: like :func:`_init_worker`, and lavapipe rasterises on one thread.

    Mesa's CPU Vulkan driver spreads each render over every core; with one worker per core that
    oversubscribes the machine (2 workers gave 1.57x of 1 on 2 cores), so each worker keeps one.
    """
    os.environ.setdefault("LP_NUM_THREADS", "1")
    _init_worker(*init_args)


def _run_in_worker(index: int) -> dict:
    for attempt in (1, 2):  # one retry, then the error is recorded
        try:
            return run_episode(_WORKER["env"], _WORKER["agent"], index)
        except Exception as err:  # noqa: BLE001 - recorded, never lost
            error = f"{type(err).__name__}: {err}"
            trace = traceback.format_exc(limit=5)
    return {"episode_index": index, "error": error, "traceback": trace, "attempts": attempt}


def _failed(index: int, err: BaseException, attempts: int) -> dict:
    return {"episode_index": index, "error": f"worker crashed: {type(err).__name__}: {err}",
            "traceback": "".join(traceback.format_exception_only(type(err), err)), "attempts": attempts}


def _run_processes(todo: list[int], workers: int, init_args: tuple, record) -> None:
    """``workers`` local processes, one episode in flight each; a crash retries once.

    When a worker process dies, every episode in flight is suspect: each is retried alone,
    so a second crash is its own, and only then is it recorded as failed.
    """
    ctx = mp.get_context("forkserver")
    try:
        ctx.set_forkserver_preload(["agents.runner", "vlnce_gym.env"])
    except (AttributeError, ValueError):  # pragma: no cover
        pass
    crashes = {i: 0 for i in todo}
    pending = list(todo)
    solo: set[int] = set()
    while pending:
        with ProcessPoolExecutor(workers, mp_context=ctx, initializer=_init_pool_worker,
                                 initargs=init_args) as ex:
            running: dict = {}
            broken = False
            while (pending and not broken) or running:
                while pending and not broken and len(running) < workers:
                    if running and (pending[0] in solo or solo & set(running.values())):
                        break  # a suspect runs alone
                    i = pending.pop(0)
                    running[ex.submit(_run_in_worker, i)] = i
                finished, _ = wait(running, return_when=FIRST_COMPLETED)
                crashed = []
                for fut in finished:
                    i = running.pop(fut)
                    try:
                        record(fut.result())
                    except Exception as err:  # noqa: BLE001 - BrokenProcessPool and the like
                        broken = True
                        crashed.append((i, err))
                for i, err in sorted(crashed):
                    crashes[i] += 1
                    if crashes[i] >= 2:
                        record(_failed(i, err, crashes[i]))
                    else:
                        solo.add(i)
                        pending.insert(0, i)
                pending.sort(key=lambda j: (j not in solo, j))


def _run_ray(todo: list[int], workers: int, init_args: tuple, record, address: str | None) -> None:
    """The same work as Ray actors (one env + agent each); a dead actor retries its episode once."""
    os.environ.setdefault("RAY_AUTH_MODE", "disabled")
    try:
        import ray
    except ImportError as err:
        raise ValueError("--ray needs Ray: pip install 'vlnce_gym[ray]' (or pip install ray).") from err
    if not ray.is_initialized():
        if address:
            ray.init(address=address, ignore_reinit_error=True, log_to_driver=False)
        else:
            ray.init(num_cpus=max(1, workers), include_dashboard=False, log_to_driver=False)

    class _Worker:
        def __init__(self, *args) -> None:
            _init_worker(*args)

        def run(self, index: int) -> dict:
            return _run_in_worker(index)

    actor_cls = ray.remote(num_cpus=1, max_restarts=0)(_Worker)
    actors = [actor_cls.remote(*init_args) for _ in range(max(1, workers))]
    crashes = {i: 0 for i in todo}
    pending = list(todo)
    running: dict = {}  # ref -> (actor, index)
    try:
        while pending or running:
            while pending and actors:
                actor, i = actors.pop(), pending.pop(0)
                running[actor.run.remote(i)] = (actor, i)
            ready, _ = ray.wait(list(running), num_returns=1)
            for ref in ready:
                actor, i = running.pop(ref)
                try:
                    record(ray.get(ref))
                    actors.append(actor)
                except Exception as err:  # noqa: BLE001 - RayActorError, worker died
                    ray.kill(actor)
                    actors.append(actor_cls.remote(*init_args))
                    crashes[i] += 1
                    if crashes[i] >= 2:
                        record(_failed(i, err, crashes[i]))
                    else:
                        pending.insert(0, i)
    finally:
        for actor in actors + [a for a, _ in running.values()]:
            ray.kill(actor)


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
    """Records already in a JSONL file, by episode index (the latest line wins; a torn line is ignored)."""
    records: dict[int, dict] = {}
    if path.exists():
        for line in path.read_text().splitlines():
            try:
                r = json.loads(line)
            except json.JSONDecodeError:
                continue
            records[int(r["episode_index"])] = r
    return records


def _compact(path: Path) -> None:
    """Rewrite the JSON lines in episode order, one line per episode (atomically)."""
    records = load_records(path)
    tmp = path.with_suffix(".jsonl.tmp")
    tmp.write_text("".join(json.dumps(records[i]) + "\n" for i in sorted(records)))
    tmp.replace(path)


def evaluate(agent_spec: str, out_dir: str | Path, split: str = "val_unseen", episodes: int = 20,
             workers: int = 1, env_kwargs: dict | None = None, agent_kwargs: dict | None = None,
             seed: int = 0, progress: bool = True, ray: bool | str | None = None) -> dict:
    """Evaluate one agent on the first ``episodes`` episodes of a split (resumable).

    Args:
        agent_spec: Registered agent name or 'package.module:ClassName'.
        out_dir: Output folder; re-running with the same folder resumes.
        split: Episode split.
        episodes: Evaluate episodes 0 .. episodes - 1.
        workers: Parallel workers (processes, or Ray actors with ``ray``).
        env_kwargs: EnvConfig overrides.
        agent_kwargs: Keyword arguments for the agent.
        seed: Agent seed.
        progress: Show a progress bar.
        ray: True (start a local Ray instance) or an address ('auto', 'ray://host:10001') to
            run on Ray; None / False = local processes.

    Returns:
        The summary: metric means over the successful runs, episode and failure counts.
    """
    resolve_agent_class(agent_spec)  # a clear error for a bad name before any worker starts
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    env_kwargs = dict(env_kwargs or {}, split=split)
    agent_kwargs = dict(agent_kwargs or {})
    (out / "run.json").write_text(json.dumps({"agent": agent_spec, "agent_kwargs": agent_kwargs,
                                              "split": split, "env_kwargs": env_kwargs,
                                              "seed": seed}, indent=1, default=str))
    lines = out / "episodes.jsonl"
    done = {i: r for i, r in load_records(lines).items() if "error" not in r}
    todo = [i for i in range(episodes) if i not in done]
    bar = tqdm(total=episodes, initial=episodes - len(todo), desc=f"{agent_spec}", disable=not progress,
               unit="ep")
    init_args = (env_kwargs, agent_spec, agent_kwargs, seed)
    t_start = time.perf_counter()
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

        if ray:
            _run_ray(todo, workers, init_args, record, ray if isinstance(ray, str) else None)
        elif workers <= 1:
            _init_worker(*init_args)
            for i in todo:
                record(_run_in_worker(i))
        else:
            _run_processes(todo, workers, init_args, record)
    bar.close()
    wall = time.perf_counter() - t_start
    _compact(lines)
    summary = summarize_records([done[i] for i in range(episodes) if i in done], agent_spec, split)
    summary.update(wall_seconds=wall, episodes_run=len(todo), workers=workers,
                   backend="ray" if ray else ("processes" if workers > 1 else "serial"))
    if todo and wall > 0:
        summary["episodes_per_minute"] = 60.0 * len(todo) / wall
    (out / "summary.json").write_text(json.dumps(summary, indent=2))
    return summary


def summarize_records(rows: list[dict], agent: str = "", split: str = "") -> dict:
    """Metric means over the successful records, failure count, per-step costs."""
    ok = [r for r in rows if "error" not in r]
    summary = {"agent": agent, "split": split, "failed": len(rows) - len(ok), "episodes": len(ok)}
    if ok:
        summary.update(summarize([{k: r[k] for k in METRIC_KEYS} for r in ok]))
        steps = max(1, sum(r["steps"] for r in ok))
        summary["seconds_per_step"] = sum(r["seconds"] for r in ok) / steps
        for key in ("llm_calls", "prompt_tokens"):
            if all(key in r for r in ok):
                summary[f"{key}_per_step"] = sum(r[key] for r in ok) / steps
        if all("timing" in r for r in ok):
            for key in TIMING_KEYS:
                summary[f"{key}_seconds_per_step"] = sum(r["timing"][key] for r in ok) / steps
    return summary


TABLE_KEYS = ("ne", "tl", "sr", "osr", "spl", "ndtw", "sdtw", "steps", "llm_calls_per_step", "seconds_per_step")
_LOWER_KEYS = ("steps", "llm_calls_per_step", "seconds_per_step")


def format_table(summaries: list[dict]) -> str:
    """A Markdown table, one row per agent ('-' where a value does not apply, e.g. LLM calls)."""
    head = "| agent | episodes | " + " | ".join(k.upper() if k not in _LOWER_KEYS else k for k in TABLE_KEYS) + " |"
    sep = "|" + "---|" * (len(TABLE_KEYS) + 2)
    rows = [head, sep]
    for s in summaries:
        vals = []
        for k in TABLE_KEYS:
            v = s.get(k)
            vals.append("-" if v is None else (f"{v:.2f}" if k in ("ne", "tl", "steps", "llm_calls_per_step")
                                               else f"{v:.3f}"))
        rows.append(f"| {s['agent']} | {s.get('episodes', 0)} | " + " | ".join(vals) + " |")
    return "\n".join(rows)
