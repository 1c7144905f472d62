"""``evaluate``: one agent over the first N episodes of a split, resumable, on any back-end.

Results go to ``OUT/episodes.jsonl`` as each episode finishes (an interrupted run loses at most
the episodes in flight) and ``OUT/summary.json`` at the end, computed from the records on disk;
when a run completes, the JSON lines are rewritten in episode order, one line per episode.
Running again with the same ``OUT`` skips the episodes recorded there (failed ones are tried
again). Everything that can be checked before a worker starts is checked here, in this process,
so a bad split, key or file is one sentence, not one "worker crashed" per episode.
"""

from __future__ import annotations

import inspect
import json
import time
from pathlib import Path

from tqdm import tqdm

from agents.base import resolve_agent_class, weights_fingerprint
from agents.runner.backends import WorkerStartupError, make_backend
from agents.runner.episode import TIMING_KEYS
from agents.runner.records import RECORDS, RecordFile, load_records, write_json_atomic, write_trace
from agents.runner.worker import WorkerSpec
from vlnce_gym.metrics import METRIC_KEYS, summarize

SYSTEMIC_FAILURES = 3
"""Stop a run when its first this-many finished episodes all failed with the same error and none
succeeded: the cause (no Vulkan device, an LLM server that is down, ...) would fail every one."""


class RunAborted(RuntimeError):
    """The run stopped early: its episodes fail for one shared cause (named in the message)."""


def check_agent(agent_spec: str, agent_kwargs: dict):
    """The agent class, after checking ``agent_kwargs`` against its constructor (a clear error)."""
    cls = resolve_agent_class(agent_spec)
    try:
        sig = inspect.signature(cls)
    except (TypeError, ValueError):
        return cls
    kwargs = dict(agent_kwargs)
    if "seed" in sig.parameters:
        kwargs.setdefault("seed", 0)
    try:
        sig.bind(**kwargs)
    except TypeError as err:
        takes = [p for p in sig.parameters if p != "self"]
        raise ValueError(f"agent {agent_spec!r} does not take {sorted(agent_kwargs)} ({err}); "
                         f"its options are {takes}.") from None
    return cls


def check_same_run(out: Path, settings: dict) -> None:
    """Refuse to resume a run folder whose episodes were run with other settings or weights (a
    clear sentence naming what differs); a run.json without a weights entry (older runs) is
    compared on its settings only."""
    path = out / "run.json"
    if not path.is_file():
        return
    before = json.loads(path.read_text())
    differ = [k for k in ("agent", "agent_kwargs", "split", "env_kwargs", "seed")
              if k in before and before[k] != settings[k]]
    if before.get("weights") and settings["weights"] and before["weights"] != settings["weights"]:
        differ.append("weights (the checkpoint, adapter or memory files changed since)")
    if differ:
        raise ValueError(f"{out} holds episodes run with other settings ({', '.join(differ)}); resuming "
                         "would mix the two in one result. Use another --out, or delete the folder to start over.")


def check_env(env_kwargs: dict, episodes: int, records: dict[int, dict] | None = None,
              out: Path | None = None) -> int:
    """Build the env once without rendering (split, keys, values, episode file); its episode count.

    With the ``records`` of a run folder, the first few recorded episodes must still be the
    split's (same scene id and instruction): a bare split name means the benchmark's current
    generator version, so a folder run on an older version is refused rather than mixed.
    """
    from vlnce_gym.env import VLNCEWaypointEnv

    env = VLNCEWaypointEnv(**{**env_kwargs, "render": False})
    try:
        n = len(env.episodes)
        where = env_kwargs.get("dataset_path") or f"split {env_kwargs.get('split')!r}"
        if episodes > n:
            raise ValueError(f"--episodes {episodes} is more than the {n} episodes of {where}.")
        for i in sorted(i for i, r in (records or {}).items() if "scene_id" in r and i < n)[:3]:
            episode, record = env.episodes[i], records[i]
            if record["scene_id"] != episode.scene_id or \
                    record.get("instruction", episode.instruction_text) != episode.instruction_text:
                raise ValueError(
                    f"{out} holds episode {i} as {record['scene_id']} with another instruction than "
                    f"{where} gives now ({episode.scene_id}): the generator version or the episode "
                    "file changed since. Name the version the folder was run on (e.g. --split "
                    "test@v2), use another --out, or delete the folder to start over.")
    finally:
        env.close()
    return n


def _check_counts(episodes, workers, episode_timeout, start=0) -> None:
    for name, value in (("episodes", episodes), ("workers", workers)):
        if isinstance(value, bool) or not isinstance(value, int) or value < 1:
            raise ValueError(f"--{name} must be a whole number >= 1, got {value!r}.")
    if isinstance(start, bool) or not isinstance(start, int) or not 0 <= start < episodes:
        raise ValueError(f"--start must be a whole number from 0 to --episodes - 1 ({episodes - 1}), got {start!r}.")
    if episode_timeout is not None and not (isinstance(episode_timeout, (int, float)) and episode_timeout > 0):
        raise ValueError(f"--episode-timeout must be a number of seconds > 0, got {episode_timeout!r}.")


def evaluate(agent_spec: str, out_dir: str | Path, split: str = "val_unseen", episodes: int = 20,
             workers: int = 1, env_kwargs: dict | None = None, agent_kwargs: dict | None = None,
             seed: int = 0, progress: bool = True, ray: bool | str | None = None,
             episode_timeout: float | None = None, name: str | None = None, start: int = 0) -> dict:
    """Evaluate one agent on the first ``episodes`` episodes of a split (resumable).

    Args:
        agent_spec: Registered agent name or 'package.module:ClassName'.
        out_dir: Output folder; re-running with the same folder resumes. One run per folder.
        split: Episode split.
        episodes: Evaluate episodes 0 .. episodes - 1.
        workers: Parallel workers (processes, or Ray actors with ``ray``).
        env_kwargs: EnvConfig overrides.
        agent_kwargs: Keyword arguments for the agent.
        seed: Agent seed.
        progress: Show a progress bar.
        ray: True (start a local Ray instance) or an address ('auto', 'ray://host:10001') to
            run on Ray; None / False = local processes.
        episode_timeout: Wall-clock seconds an episode may take; past it the episode is
            recorded as failed with that cause and the run goes on.
        name: The agent's name in summaries and tables (default ``agent_spec``), e.g.
            ``cma-seed1`` for one of several checkpoints of the same agent.
        start: Evaluate episodes ``start`` .. ``episodes - 1`` only (e.g. the part of a split that
            no choice was made on); the summary covers that range.

    Returns:
        The summary: metric means over the finished episodes, failed count and first error.

    Raises:
        ValueError: bad options (named), RunFolderBusy: another run holds ``out_dir``,
        WorkerStartupError / RunAborted: every episode would fail for the cause named.
    """
    _check_counts(episodes, workers, episode_timeout, start)
    env_kwargs = dict(env_kwargs or {}, split=split)
    agent_kwargs = dict(agent_kwargs or {})
    cls = check_agent(agent_spec, agent_kwargs)
    out = Path(out_dir)
    check_env(env_kwargs, episodes, load_records(out / RECORDS) if out.is_dir() else None, out)
    spec = WorkerSpec(env_kwargs, agent_spec, agent_kwargs, seed)
    name = name or agent_spec
    if ray:
        backend = make_backend("ray", spec=spec, workers=workers, episode_timeout=episode_timeout,
                               address=ray if isinstance(ray, str) else None)
    else:
        backend = make_backend("serial" if workers <= 1 else "processes", spec=spec, workers=workers,
                               episode_timeout=episode_timeout)
    settings = {"agent": agent_spec, "name": name, "agent_kwargs": agent_kwargs, "split": split,
                "env_kwargs": env_kwargs, "seed": seed, "weights": weights_fingerprint(cls, agent_kwargs)}
    with RecordFile(out) as log:
        records = log.load()
        if records:
            check_same_run(out, settings)
        write_json_atomic(out / "run.json", settings, indent=1)
        done = {i: r for i, r in records.items() if "error" not in r}
        todo = [i for i in range(start, episodes) if i not in done]
        bar = tqdm(total=episodes - start, initial=episodes - start - len(todo), desc=name, disable=not progress,
                   unit="ep")
        finished: list[dict] = []

        def record(r: dict) -> None:
            trace = r.pop("_trace", None)
            if trace is not None:
                write_trace(out, r, trace)
            log.append(r)
            finished.append(r)
            bar.update(1)
            if "error" not in r:
                done[r["episode_index"]] = r
                bar.set_postfix(SR=f"{sum(d['sr'] for d in done.values()) / len(done):.2f}")
            first = finished[:SYSTEMIC_FAILURES]
            if (len(first) == SYSTEMIC_FAILURES and len(finished) == SYSTEMIC_FAILURES
                    and all("error" in f for f in first) and len({f["error"] for f in first}) == 1):
                raise RunAborted(f"stopped: the first {SYSTEMIC_FAILURES} episodes all failed with "
                                 f"{first[0]['error']}")

        t_start = time.perf_counter()
        try:
            backend.run(todo, record)
        except WorkerStartupError as err:
            raise WorkerStartupError(f"{name}: a worker could not start: {err}") from None
        finally:
            bar.close()
            wall = time.perf_counter() - t_start
            records = log.compact()
            rows = [records[i] for i in range(start, episodes) if i in records]
            summary = summarize_records(rows, name, split)
            summary.update(wall_seconds=wall, episodes_run=len(finished), workers=workers, backend=backend.name,
                           complete=len(rows) == episodes - start)
            if finished and wall > 0:
                summary["episodes_per_minute"] = 60.0 * len(finished) / wall
            write_json_atomic(out / "summary.json", summary)
    return summary


def summarize_records(rows: list[dict], agent: str = "", split: str = "") -> dict:
    """Metric means over the finished records; failed count and the first failure's cause."""
    ok = [r for r in rows if "error" not in r]
    bad = sorted((r for r in rows if "error" in r), key=lambda r: r["episode_index"])
    summary = {"agent": agent, "split": split, "failed": len(bad), "episodes": len(ok)}
    if bad:
        summary["first_error"] = f"episode {bad[0]['episode_index']}: {bad[0]['error']}"
    if ok:
        summary.update(summarize([{k: r[k] for k in METRIC_KEYS} for r in ok]))
        steps = max(1, sum(r["steps"] for r in ok))
        summary["seconds_per_step"] = sum(r["seconds"] for r in ok) / steps
        for key in ("llm_calls", "prompt_tokens", "unreadable_answers", "planner_fallbacks"):
            if all(key in r for r in ok):
                summary[f"{key}_per_step"] = sum(r[key] for r in ok) / steps
        if all("timing" in r for r in ok):
            for key in TIMING_KEYS:
                summary[f"{key}_seconds_per_step"] = sum(r["timing"][key] for r in ok) / steps
    return summary


def load_summary(out_dir: str | Path) -> dict:
    """A run folder's summary.json."""
    return json.loads((Path(out_dir) / "summary.json").read_text())
