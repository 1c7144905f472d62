"""The evaluation runner: per-step records, worker processes, crashes, kill + resume, Ray."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest
from agents.base import AgentBase, make_agent
from agents.runner import evaluate, load_records, run_episode

ROOT = Path(__file__).resolve().parents[1]
FAST = {"render": False}


class CrashAgent(AgentBase):
    """Kills its process (``mode="exit"``) or raises (``mode="raise"``) on the named episodes."""

    def __init__(self, crash_on: tuple = (1,), mode: str = "exit", while_file: str | None = None) -> None:
        self.crash_on, self.mode, self._moves = set(crash_on), mode, 0
        self.while_file = while_file  # crash only while this file exists (a transient failure)

    def reset(self, obs, info) -> None:
        self._moves = 0
        if info["episode_index"] in self.crash_on and (self.while_file is None or os.path.exists(self.while_file)):
            if self.mode == "exit":
                os._exit(3)
            raise RuntimeError("boom on purpose")

    def act(self, obs) -> int:
        self._moves += 1
        valid = np.flatnonzero(obs["action_mask"][1:])
        return 0 if self._moves > 2 or len(valid) == 0 else int(valid[0]) + 1


def test_record_has_per_step_story() -> None:
    """Poses after every step, candidates offered in world coordinates, actions, timing split."""
    env = gym.make("VLNCE-Waypoint-v0", split="val_unseen", teacher=True, **FAST)
    r = run_episode(env, make_agent("oracle"), 2)
    steps = r["steps"]
    assert len(r["poses"]) == steps + 1 and len(r["offered"]) == steps == len(r["actions"])
    assert r["actions"][-1] == 0 or steps == env.unwrapped.config.max_steps
    assert np.allclose(r["poses"][-1][:2], r["path"][-1], atol=1e-2)
    moved_to_offer = 0
    for t, a in enumerate(r["actions"]):
        if a == 0:
            assert r["poses"][t + 1] == r["poses"][t]
            continue
        target = r["offered"][t][a - 1]
        assert target is not None  # the oracle only picks valid candidates
        # the walk ends at the waypoint unless it bumped into something on the way
        moved_to_offer += np.linalg.norm(np.subtract(target, r["poses"][t + 1][:2])) < 0.3
    assert moved_to_offer >= 1
    assert set(r["timing"]) == {"render", "candidates", "decision", "env"}
    assert r["timing"]["candidates"] > 0 and sum(r["timing"].values()) <= r["seconds"] + 1e-4  # 5-decimal rounding
    json.dumps(r)  # JSON-safe


def test_workers_match_serial_and_merge_in_order(tmp_path) -> None:
    """Two processes give the same records as one, and the file ends in episode order."""
    s1 = evaluate("forward", tmp_path / "one", episodes=4, env_kwargs=FAST, progress=False)
    s2 = evaluate("forward", tmp_path / "two", episodes=4, workers=2, env_kwargs=FAST, progress=False)
    assert s2["backend"] == "processes" and s1["episodes"] == s2["episodes"] == 4
    a = [json.loads(x) for x in (tmp_path / "one" / "episodes.jsonl").read_text().splitlines()]
    b = [json.loads(x) for x in (tmp_path / "two" / "episodes.jsonl").read_text().splitlines()]
    assert [r["episode_index"] for r in b] == [0, 1, 2, 3]
    for x, y in zip(a, b):
        assert x["poses"] == y["poses"] and x["spl"] == y["spl"]


def test_crashed_worker_retried_once_then_failed(tmp_path) -> None:
    """A worker that dies on one episode: that episode fails after 2 tries, no other is lost."""
    s = evaluate("test_runner:CrashAgent", tmp_path, episodes=4, workers=2, env_kwargs=FAST,
                 agent_kwargs={"crash_on": [1]}, progress=False)
    recs = load_records(tmp_path / "episodes.jsonl")
    assert sorted(recs) == [0, 1, 2, 3]
    assert "worker crashed" in recs[1]["error"] and recs[1]["attempts"] == 2
    assert all("error" not in recs[i] for i in (0, 2, 3))
    assert s["failed"] == 1 and s["episodes"] == 3


def test_raising_agent_recorded_then_retried_on_resume(tmp_path) -> None:
    """An exception is recorded with its message; a later run retries it and keeps one line."""
    marker = tmp_path / "still_broken"
    marker.touch()
    kwargs = {"crash_on": [0], "mode": "raise", "while_file": str(marker)}
    evaluate("test_runner:CrashAgent", tmp_path, episodes=2, env_kwargs=FAST, agent_kwargs=kwargs, progress=False)
    recs = load_records(tmp_path / "episodes.jsonl")
    assert "boom on purpose" in recs[0]["error"] and recs[0]["attempts"] == 2 and "error" not in recs[1]
    marker.unlink()  # the cause is gone; the same run, resumed, retries the failed episode
    evaluate("test_runner:CrashAgent", tmp_path, episodes=2, env_kwargs=FAST, agent_kwargs=kwargs, progress=False)
    lines = (tmp_path / "episodes.jsonl").read_text().splitlines()
    assert [json.loads(x)["episode_index"] for x in lines] == [0, 1]
    assert "error" not in json.loads(lines[0])


def test_resuming_with_other_settings_or_weights_is_refused(tmp_path) -> None:
    """A run folder resumed with other agent options, or after the checkpoint behind the same path
    changed, is refused in one sentence instead of mixing two agents' episodes."""
    import shutil

    from baselines.cma.checkpoint import DEFAULT_CHECKPOINT

    evaluate("forward", tmp_path / "a", episodes=1, env_kwargs=FAST, progress=False)
    with pytest.raises(ValueError, match="other settings .*env_kwargs"):
        evaluate("forward", tmp_path / "a", episodes=2, env_kwargs={**FAST, "max_steps": 3}, progress=False)
    ckpt = tmp_path / "cma.pt"
    shutil.copy(DEFAULT_CHECKPOINT, ckpt)
    small = {"sensor": {"width": 16, "height": 16}, "max_steps": 2}
    evaluate("cma", tmp_path / "b", episodes=1, env_kwargs=small, agent_kwargs={"checkpoint": str(ckpt)},
             progress=False)
    run = json.loads((tmp_path / "b" / "run.json").read_text())
    assert run["weights"] and len(run["weights"]) == 16
    with ckpt.open("ab") as f:  # the "retrained" file behind the same path
        f.write(b"\0")
    with pytest.raises(ValueError, match="weights"):
        evaluate("cma", tmp_path / "b", episodes=2, env_kwargs=small, agent_kwargs={"checkpoint": str(ckpt)},
                 progress=False)
    assert len((tmp_path / "b" / "episodes.jsonl").read_text().splitlines()) == 1


def test_folder_run_on_an_older_generator_version_is_refused(tmp_path) -> None:
    """Records made when the bare split name meant v2 (same settings, other episodes) are refused
    in one sentence that names the fix; naming the version resumes them."""
    evaluate("forward", tmp_path / "a", split="val_unseen@v2", episodes=1, env_kwargs=FAST, progress=False)
    run = json.loads((tmp_path / "a" / "run.json").read_text())
    run["split"] = run["env_kwargs"]["split"] = "val_unseen"  # as a run before the switch recorded it
    (tmp_path / "a" / "run.json").write_text(json.dumps(run))
    with pytest.raises(ValueError, match=r"episode 0 as procedural-v2/house_10000 .*\(procedural-v3/house_10000\)"):
        evaluate("forward", tmp_path / "a", split="val_unseen", episodes=2, env_kwargs=FAST, progress=False)
    assert len(load_records(tmp_path / "a" / "episodes.jsonl")) == 1
    evaluate("forward", tmp_path / "b", split="val_unseen@v2", episodes=1, env_kwargs=FAST, progress=False)
    evaluate("forward", tmp_path / "b", split="val_unseen@v2", episodes=2, env_kwargs=FAST, progress=False)
    assert sorted(load_records(tmp_path / "b" / "episodes.jsonl")) == [0, 1]


def test_killed_run_resumes_without_loss_or_duplicates(tmp_path) -> None:
    """SIGKILL a vlnce-eval run after a few episodes; the rerun completes every index once."""
    out, n = tmp_path / "run", 8
    cmd = [sys.executable, "-m", "scripts.evaluate", "--agent", "forward", "--episodes", str(n),
           "--no-render", "--quiet", "--out", str(out)]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    lines = out / "forward" / "episodes.jsonl"
    deadline = time.time() + 40
    while time.time() < deadline and (not lines.exists() or len(lines.read_text().splitlines()) < 3):
        time.sleep(0.02)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    before = load_records(lines)
    assert 3 <= len(before) < n, "the run should have been killed part-way"
    subprocess.run(cmd, cwd=ROOT, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    indices = [json.loads(x)["episode_index"] for x in lines.read_text().splitlines()]
    assert indices == list(range(n))
    after = load_records(lines)
    for i, r in before.items():  # finished work is kept, not redone
        assert after[i]["seconds"] == r["seconds"]


def test_ray_backend_matches_serial_and_survives_a_dead_actor(tmp_path) -> None:
    """Ray actors on a local instance started here: serial's records, in order; a dead actor's
    episode is retried once on a new actor, then recorded as failed, and nothing else is lost."""
    os.environ["RAY_AUTH_MODE"] = "disabled"  # read when ray is imported
    import ray  # the ray extra, installed by scripts/setup.sh

    here = str(Path(__file__).parent)  # so the actors can import test_runner:CrashAgent
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False,
             runtime_env={"env_vars": {"PYTHONPATH": os.pathsep.join([here, str(ROOT)])}})
    kw = {"crash_on": [1]}
    try:
        s = evaluate("test_runner:CrashAgent", tmp_path / "ray", episodes=3, workers=2, env_kwargs=FAST,
                     agent_kwargs=kw, progress=False, ray=True)
    finally:
        ray.shutdown()
    serial = evaluate("test_runner:CrashAgent", tmp_path / "serial", episodes=3, env_kwargs=FAST,
                      agent_kwargs={"crash_on": []}, progress=False)
    assert s["backend"] == "ray" and s["episodes"] == 2 and s["failed"] == 1
    a = load_records(tmp_path / "ray" / "episodes.jsonl")
    b = load_records(tmp_path / "serial" / "episodes.jsonl")
    assert list(a) == [0, 1, 2] and a[1]["attempts"] == 2 and "worker crashed" in a[1]["error"]
    assert all(a[i]["poses"] == b[i]["poses"] for i in (0, 2)) and serial["failed"] == 0


def test_weight_files_name_what_each_agent_loads(tmp_path) -> None:
    """Cog-GA's hash covers its adapter (model planner only) and memory; the rules baseline's only
    the memory; a changed adapter file changes the hash."""
    import shutil

    from agents.base import weights_fingerprint
    from agents.cog_ga.agent import CogGAAgent, CogGARulesAgent
    from agents.cog_ga.llm.embedded import ADAPTER_DIR

    names = {p.name for p in CogGAAgent.weight_files({})}
    assert names == {"adapter_model.safetensors", "score_head.safetensors", "prompt.json", "memory.json",
                     "room_model.json",  # the describer's learned room classifier decides what the LLM reads
                     "reading.json"}  # and the learned reading which step targets it reads
    assert {p.name for p in CogGARulesAgent.weight_files({})} == names - {"adapter_model.safetensors",
                                                                           "score_head.safetensors", "prompt.json"}
    assert CogGAAgent.weight_files({"adapter": None, "memory": None, "rooms": "prior", "reading": "prototypes"}) == []
    assert [p.name for p in CogGAAgent.weight_files({"adapter": None, "memory": None, "reading": "prototypes"})] == \
        ["room_model.json"]
    assert CogGARulesAgent.weight_files({"reflection": "off", "rooms": "prior", "reading": "prototypes"}) == []  # (-) reflection
    folder = tmp_path / "adapter"
    shutil.copytree(ADAPTER_DIR, folder)
    kwargs = {"adapter": str(folder)}
    before = weights_fingerprint(CogGAAgent, kwargs)
    assert before == weights_fingerprint(CogGAAgent, {})  # the same bytes, another path
    with (folder / "score_head.safetensors").open("ab") as f:
        f.write(b"\0")
    assert weights_fingerprint(CogGAAgent, kwargs) != before


def test_start_runs_only_the_tail_and_resumes_into_the_whole(tmp_path) -> None:
    """``start`` runs episodes start .. episodes-1 only; a later run from 0 adds the head without re-running the tail."""
    tail = evaluate("forward", tmp_path / "a", episodes=4, start=2, env_kwargs=FAST, progress=False)
    assert sorted(load_records(tmp_path / "a" / "episodes.jsonl")) == [2, 3]
    assert tail["episodes"] == 2 and tail["complete"] and tail["episodes_run"] == 2
    whole = evaluate("forward", tmp_path / "a", episodes=4, env_kwargs=FAST, progress=False)
    assert whole["episodes_run"] == 2 and whole["episodes"] == 4 and whole["complete"]
    same = evaluate("forward", tmp_path / "b", episodes=4, env_kwargs=FAST, progress=False)
    assert whole["sr"] == same["sr"] and whole["spl"] == same["spl"]
    with pytest.raises(ValueError, match="--start"):
        evaluate("forward", tmp_path / "c", episodes=4, start=4, env_kwargs=FAST, progress=False)
