"""The fault matrix (docs/reliability.md): each wrong input or failure, and the sentence the user sees.

Every test here asserts the message (or the exit code and the one-line cause), so no row of the
matrix can regress into a traceback, a hang, or exit code 0 with failed episodes.
"""

from __future__ import annotations

import dataclasses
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

import vlnce_gym  # noqa: F401
from agents.base import AgentBase
from agents.cli import eval_main
from agents.runner import RunFolderBusy, evaluate, load_records, repair_torn_tail
from agents.runner.records import RecordFile
from vlnce_gym.checkpoints import load_weights
from vlnce_gym.episodes.schema import read_episodes, write_episodes
from vlnce_gym.spaces import clean_instruction

ROOT = Path(__file__).resolve().parents[1]
FAST = {"render": False}


def _make(**kw):
    return gym.make("VLNCE-Waypoint-v0", **{**FAST, **kw})


# ----------------------------------------------------------------- agents the matrix uses
class HangAgent(AgentBase):
    """Never returns from ``act`` on the listed episodes (an agent or LLM server that stalls)."""

    def __init__(self, hang_on: tuple = (1,)) -> None:
        self.hang_on, self.t = set(hang_on), 0

    def reset(self, obs, info) -> None:
        self.index, self.t = info["episode_index"], 0

    def act(self, obs) -> int:
        while self.index in self.hang_on:
            time.sleep(0.05)
        self.t += 1
        return 0 if self.t > 1 else int(np.argmax(obs["action_mask"][1:])) + 1


class BrokenAgent(AgentBase):
    """Cannot be built (a missing model file, say)."""

    def __init__(self) -> None:
        raise FileNotFoundError("model file /nowhere/model.gguf is missing")


class FailingAgent(AgentBase):
    """Raises on every episode, always with the same cause."""

    def act(self, obs) -> int:
        raise ConnectionError("LLM server at 127.0.0.1:9 refused the connection")


class InfoSpy(AgentBase):
    """Reports which info keys its reset saw (through the record's episode stats)."""

    def reset(self, obs, info) -> None:
        self.keys = sorted(info)

    def act(self, obs) -> int:
        return 0

    def episode_stats(self) -> dict:
        return {"info_keys": self.keys}


class Crafted:
    """A pickle that would run a command when unpickled."""

    def __init__(self, marker: Path) -> None:
        self.marker = marker

    def __reduce__(self):
        return (os.system, (f"touch {self.marker}",))


# ----------------------------------------------------------------- configuration
@pytest.mark.parametrize("kwargs, error, words", [
    ({"colour": 1}, TypeError, "unknown VLNCE-Waypoint-v0 option(s) ['colour']; valid options are"),
    ({"sensor": {"width": "abc"}}, TypeError, "sensor option 'width' must be a whole number, got 'abc'"),
    ({"render": "no"}, TypeError, "option 'render' must be true or false, got 'no'"),
    ({"success_distance": float("nan")}, ValueError, "'success_distance' must be a finite number"),
    ({"step_penalty": float("nan")}, ValueError, "'step_penalty' must be a finite number"),
    ({"max_steps": 2.5}, TypeError, "'max_steps' must be a whole number, got 2.5"),
    ({"num_candidates": 0}, ValueError, "num_candidates must be 1-32"),
    ({"sensor": 3}, TypeError, "sensor must be a dict of sensor options"),
    ({"sensor": {"width": 0}}, ValueError, "sensor width/height must be 8-2048 pixels"),
    ({"split": "tset"}, ValueError, "unknown split 'tset'; choose one of"),
])
def test_bad_config_names_the_field(kwargs, error, words) -> None:
    """A wrong key, type or value names the field and what it must be."""
    with pytest.raises(error) as e:
        _make(**kwargs)
    assert words in str(e.value)


@pytest.mark.parametrize("options, words", [
    ({"episode_index": 1.7}, "episode_index must be a whole number, got 1.7"),
    ({"episode_index": 10**6}, "episode_index=1000000 is out of range: this split holds episodes 0..329"),
    ({"episode": 3}, "unknown reset option(s) ['episode']"),
])
def test_bad_reset_options(options, words) -> None:
    """Reset refuses fractional, out-of-range and unknown options with a sentence."""
    env = _make()
    with pytest.raises(ValueError) as e:
        env.reset(options=options)
    assert words in str(e.value)


def test_bad_actions() -> None:
    """An action outside the space and a step after the end say what to do."""
    env = _make()
    env.reset(options={"episode_index": 0})
    with pytest.raises(ValueError, match="outside Discrete"):
        env.step(99)
    env.step(0)
    with pytest.raises(RuntimeError, match="call reset"):
        env.step(0)


def test_unreachable_goal_refused_at_reset(tmp_path) -> None:
    """An episode whose start is outside the house fails at reset, naming the episode, not at its end."""
    ep = _make().unwrapped.episodes[0]
    far = dataclasses.replace(ep, episode_id=77, start_position=[500.0, 500.0, 0.0])
    path = tmp_path / "far.json.gz"
    write_episodes(path, [far])
    env = _make(dataset_path=str(path))
    with pytest.raises(ValueError, match="episode 77 .*cannot be reached"):
        env.reset(options={"episode_index": 0})


def test_non_ascii_letters_are_folded_not_dropped() -> None:
    """NFKD folding: 'Küche' reads 'Kuche', curly quotes become straight ones."""
    assert clean_instruction("Geh in die Küche \u2014 \u2018links\u2019, Straße") == "Geh in die Kuche - 'links', Strasse"


# ----------------------------------------------------------------- checkpoints
def test_crafted_pickle_in_a_checkpoint_runs_nothing(tmp_path) -> None:
    """Every loader goes through load_weights (weights_only=True): the command never runs."""
    import torch

    from baselines.cma.checkpoint import load_policy
    from vlnce_gym.waypoints.model import load_checkpoint

    marker = tmp_path / "pwned"
    bad = tmp_path / "bad.pt"
    torch.save({"config": {}, "state_dict": Crafted(marker)}, bad)
    for load in (load_weights, load_checkpoint, load_policy):
        with pytest.raises(ValueError, match="refusing to load .*bad.pt"):
            load(bad)
    assert not marker.exists()
    with pytest.raises(FileNotFoundError, match="does not exist"):
        load_weights(tmp_path / "missing.pt")


def test_no_source_file_loads_pickles_unrestricted() -> None:
    """No module of the project calls torch.load with weights_only=False."""
    offenders = [str(p.relative_to(ROOT)) for d in ("vlnce_gym", "agents", "baselines", "scripts")
                 for p in (ROOT / d).rglob("*.py") if "weights_only=False" in p.read_text()]
    assert offenders == []


# ----------------------------------------------------------------- records on disk
def test_second_writer_on_one_folder_is_refused(tmp_path) -> None:
    """While one run holds OUT, another is refused with a sentence naming the holder."""
    with RecordFile(tmp_path):
        with pytest.raises(RunFolderBusy, match=r"in use by another run \(pid \d+"):
            evaluate("forward", tmp_path, episodes=1, env_kwargs=FAST, progress=False)
    s = evaluate("forward", tmp_path, episodes=2, env_kwargs=FAST, progress=False)
    assert s["episodes"] == 2  # the lock went with its holder


def test_concurrent_cli_runs_lose_nothing(tmp_path) -> None:
    """Two vlnce-eval processes on one --out: the second exits 1 with the cause; the file equals the summary."""
    cmd = [sys.executable, "-m", "scripts.evaluate", "--agent", "forward", "--no-render", "--quiet",
           "--out", str(tmp_path)]
    first = subprocess.Popen(cmd + ["--episodes", "25"], cwd=ROOT, stdout=subprocess.DEVNULL,
                             stderr=subprocess.DEVNULL)
    lock = tmp_path / "forward" / ".lock"
    deadline = time.time() + 60
    while time.time() < deadline and not (lock.exists() and lock.read_text().strip()):
        time.sleep(0.05)
    second = subprocess.run(cmd + ["--episodes", "20"], cwd=ROOT, capture_output=True, text=True)
    first.wait(120)
    assert second.returncode == 1 and "in use by another run" in second.stderr
    recs = load_records(tmp_path / "forward" / "episodes.jsonl")
    summary = json.loads((tmp_path / "forward" / "summary.json").read_text())
    lines = (tmp_path / "forward" / "episodes.jsonl").read_text().splitlines()
    assert sorted(recs) == list(range(25)) and len(lines) == 25 and summary["episodes"] == 25


def test_torn_line_is_cut_before_the_resumed_record(tmp_path) -> None:
    """A half-written last line is removed, the episode re-run, and the summary equals the file."""
    evaluate("forward", tmp_path, episodes=3, env_kwargs=FAST, progress=False)
    f = tmp_path / "episodes.jsonl"
    text = f.read_text().splitlines(keepends=True)
    f.write_text("".join(text[:2]) + text[2][: len(text[2]) // 2])  # episode 2 torn mid-write
    s = evaluate("forward", tmp_path, episodes=3, env_kwargs=FAST, progress=False)
    lines = f.read_text().splitlines()
    assert [json.loads(x)["episode_index"] for x in lines] == [0, 1, 2]
    assert s["episodes"] == 3 == len(lines) and s["episodes_run"] == 1
    f.write_text(f.read_text() + '{"episode_ind')
    assert repair_torn_tail(f) == len('{"episode_ind') and f.read_text().endswith("}\n")


# ----------------------------------------------------------------- hangs and failures
def test_hanging_agent_times_out_serial_and_the_run_goes_on(tmp_path, capsys) -> None:
    """--episode-timeout ends a stalled episode as failed with its cause; the others finish; rc 1."""
    rc = eval_main(["--agent", "test_hardening:HangAgent", "--episodes", "3", "--no-render", "--quiet",
                    "--episode-timeout", "2", "--out", str(tmp_path)])
    err = capsys.readouterr().err
    recs = load_records(tmp_path / "test_hardening_HangAgent" / "episodes.jsonl")
    assert rc == 1 and "1 of 3 episodes failed; first: episode 1: EpisodeTimeout" in err
    assert "error" not in recs[0] and "error" not in recs[2] and "2 s budget" in recs[1]["error"]


def test_hanging_agent_times_out_in_a_worker_process(tmp_path) -> None:
    """With --workers 2 the stalled worker is killed and replaced; no other episode is lost."""
    s = evaluate("test_hardening:HangAgent", tmp_path, episodes=4, workers=2, env_kwargs=FAST,
                 agent_kwargs={"hang_on": [1]}, progress=False, episode_timeout=3)
    recs = load_records(tmp_path / "episodes.jsonl")
    assert s["failed"] == 1 and s["episodes"] == 3 and "EpisodeTimeout" in recs[1]["error"]


def test_every_episode_failing_stops_early_with_rc_1(tmp_path, capsys) -> None:
    """The same error on the first 3 episodes stops the run with that cause in one line, rc 1."""
    rc = eval_main(["--agent", "test_hardening:FailingAgent", "--episodes", "10", "--no-render", "--quiet",
                    "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and err[-1].startswith("vlnce-eval: stopped: the first 3 episodes all failed with "
                                          "ConnectionError: LLM server at 127.0.0.1:9 refused")
    s = json.loads((tmp_path / "test_hardening_FailingAgent" / "summary.json").read_text())
    assert s["failed"] == 3 and s["episodes"] == 0 and "ConnectionError" in s["first_error"]


def test_failed_episodes_give_rc_1_unless_allowed(tmp_path, capsys) -> None:
    """A failed column in the table, rc 1; --allow-failures gives rc 0 with the same report."""
    args = ["--agent", "test_hardening:HangAgent", "--episodes", "2", "--no-render", "--quiet",
            "--episode-timeout", "1", "--agent-kwargs", '{"hang_on": [0]}']
    assert eval_main(args + ["--out", str(tmp_path / "a")]) == 1
    out = capsys.readouterr().out
    assert "| failed |" in out.splitlines()[0] and "| test_hardening:HangAgent | 1 | 1 |" in out
    assert eval_main(args + ["--out", str(tmp_path / "b"), "--allow-failures"]) == 0


@pytest.mark.parametrize("extra, words", [
    (["--split", "tset"], "unknown split 'tset'"),
    (["--env-kwargs", '{"colour": 1}'], "unknown VLNCE-Waypoint-v0 option(s) ['colour']"),
    (["--episodes", "400"], "--episodes 400 is more than the 330 episodes of split 'val_unseen'"),
    (["--agent-kwargs", '{"speed": 2}'], "agent 'forward' does not take ['speed']"),
])
def test_startup_errors_are_one_line_with_two_workers(tmp_path, capsys, extra, words) -> None:
    """Checked in the parent before any worker starts: rc 2 and one sentence, not a crash per episode."""
    rc = eval_main(["--agent", "forward", "--workers", "2", "--no-render", "--quiet", "--out", str(tmp_path)]
                   + extra)
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and len(err) == 1 and words in err[0] and "BrokenProcessPool" not in err[0]


def test_agent_that_cannot_start_is_one_line(tmp_path, capsys) -> None:
    """A worker whose agent cannot be built stops the run with that cause: rc 1, one line."""
    rc = eval_main(["--agent", "test_hardening:BrokenAgent", "--workers", "2", "--episodes", "3", "--no-render",
                    "--quiet", "--out", str(tmp_path)])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 1 and err == ["vlnce-eval: test_hardening:BrokenAgent: a worker could not start: "
                               "FileNotFoundError: model file /nowhere/model.gguf is missing"]


@pytest.mark.parametrize("flag, value, words", [
    ("--resolution", "0", "must be 8-2048, got 0"),
    ("--episodes", "0", "must be >= 1, got 0"),
    ("--episodes", "-3", "must be >= 1, got -3"),
    ("--workers", "0", "must be >= 1, got 0"),
    ("--workers", "-2", "must be >= 1, got -2"),
    ("--episode-timeout", "-1", "must be > 0 seconds"),
    ("--episodes", "x", "expected a whole number, got 'x'"),
])
def test_bad_cli_flags(tmp_path, capsys, flag, value, words) -> None:
    """Flags out of range exit 2 with the flag named (argparse's usage line + the reason)."""
    with pytest.raises(SystemExit) as e:
        eval_main(["--agent", "forward", "--out", str(tmp_path), flag, value])
    assert e.value.code == 2 and f"argument {flag}: {words}" in capsys.readouterr().err


def test_no_vulkan_device_fails_the_run(tmp_path) -> None:
    """With no usable Vulkan driver a rendering run exits 1 naming the renderer's error."""
    env = {**os.environ, "VK_ICD_FILENAMES": str(tmp_path / "none.json"), "VK_DRIVER_FILES": str(tmp_path / "none.json")}
    r = subprocess.run([sys.executable, "-m", "scripts.evaluate", "--agent", "forward", "--episodes", "5",
                        "--resolution", "16", "--quiet", "--out", str(tmp_path / "run")],
                       cwd=ROOT, env=env, capture_output=True, text=True, timeout=240)
    last = r.stderr.strip().splitlines()[-1]
    assert r.returncode == 1 and last.startswith("vlnce-eval: stopped: the first 3 episodes all failed with"), last


# ----------------------------------------------------------------- processes and privileges
def test_killed_parent_leaves_no_workers(tmp_path) -> None:
    """kill -9 of a --workers 2 run: its worker processes end too (parent-death signal)."""
    cmd = [sys.executable, "-m", "scripts.evaluate", "--agent", "forward", "--episodes", "300", "--workers", "2",
           "--no-render", "--quiet", "--out", str(tmp_path)]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    lines = tmp_path / "forward" / "episodes.jsonl"
    deadline = time.time() + 90
    while time.time() < deadline and (not lines.exists() or len(lines.read_text().splitlines()) < 2):
        time.sleep(0.05)
    children = _children(proc.pid)
    assert len(children) >= 2, "the run should have started its workers"
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    deadline = time.time() + 10
    while time.time() < deadline and any(_alive(p) for p in children):
        time.sleep(0.1)
    assert not [p for p in children if _alive(p)]


def test_pool_workers_ignore_sigint_from_their_first_instruction() -> None:
    """A worker still importing the package when Ctrl-C lands printed a KeyboardInterrupt
    traceback (CI, a loaded machine): workers start with SIGINT ignored, not caught, and the
    child's Python keeps it ignored once it has started."""
    import multiprocessing as mp

    from agents.runner.backends import _sigint_ignored_by_children

    def masks(pid: int) -> tuple[int, int]:
        with open(f"/proc/{pid}/status") as f:
            rows = dict(line.split(":", 1) for line in f)
        return int(rows["SigIgn"], 16), int(rows["SigCgt"], 16)

    def child_python_ignores() -> bool:  # read by the child's own Python, after its start-up
        code = "import signal; print(signal.getsignal(signal.SIGINT) is signal.SIG_IGN)"
        return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True).stdout.strip() == "True"

    bit = 1 << (signal.SIGINT - 1)
    ctx = mp.get_context("spawn")
    seen, kept = {}, {}
    outer = signal.signal(signal.SIGINT, signal.default_int_handler)  # as in a terminal, even under `make &`
    try:
        for guarded in (False, True):
            proc = ctx.Process(target=time.sleep, args=(20,), daemon=True)
            if guarded:
                with _sigint_ignored_by_children():
                    proc.start()
                    kept[guarded] = child_python_ignores()
            else:
                proc.start()
                kept[guarded] = child_python_ignores()
            try:
                deadline = time.time() + 20
                while time.time() < deadline and not any(m & bit for m in masks(proc.pid)):
                    time.sleep(0.02)  # until the child has a SIGINT disposition of its own
                seen[guarded] = masks(proc.pid)
            finally:
                proc.kill()
                proc.join(5)
        restored = signal.getsignal(signal.SIGINT)
    finally:
        signal.signal(signal.SIGINT, outer)
    assert seen[True][0] & bit and not seen[True][1] & bit  # ignored from the start, never caught
    assert kept[True]  # and a child's Python does not replace the inherited SIG_IGN with its own handler
    assert seen[False][1] & bit and not kept[False]  # the control: a plain start catches it (KeyboardInterrupt)
    assert restored is signal.default_int_handler  # the parent's own Ctrl-C handling is back


def test_ctrl_c_ends_a_pooled_run_at_once_and_it_resumes(tmp_path) -> None:
    """SIGINT to the process group (a terminal's Ctrl-C) of a --workers 2 run: exit 130 within
    seconds with one line, no worker left, every saved line whole, and the rerun completes."""
    cmd = [sys.executable, "-m", "scripts.evaluate", "--agent", "forward", "--episodes", "300", "--workers", "2",
           "--no-render", "--quiet", "--out", str(tmp_path)]
    # as from a terminal: a background `make test` inherits SIGINT ignored, which Python keeps
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
                            start_new_session=True, preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    lines = tmp_path / "forward" / "episodes.jsonl"
    deadline = time.time() + 90
    while time.time() < deadline and (not lines.exists() or len(lines.read_text().splitlines()) < 2):
        time.sleep(0.05)
    children = _children(proc.pid)
    t0 = time.time()
    os.killpg(proc.pid, signal.SIGINT)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 130 and time.time() - t0 < 10
    assert err.strip().splitlines()[-1].startswith("vlnce-eval: interrupted; every finished episode is saved")
    assert "Traceback" not in err
    deadline = time.time() + 10
    while time.time() < deadline and any(_alive(p) for p in children):
        time.sleep(0.1)
    assert not [p for p in children if _alive(p)]
    saved = [json.loads(line) for line in lines.read_text().splitlines()]
    assert 2 <= len(saved) < 300
    n = max(r["episode_index"] for r in saved) + 3
    r = subprocess.run(cmd[:6] + [str(n)] + cmd[7:], cwd=ROOT, capture_output=True, text=True, timeout=240)
    assert r.returncode == 0
    indices = [json.loads(line)["episode_index"] for line in lines.read_text().splitlines()]
    assert sorted(indices) == list(range(n))  # resumed: every index once


def _children(pid: int) -> list[int]:
    out = subprocess.run(["ps", "-o", "pid=", "--ppid", str(pid)], capture_output=True, text=True).stdout
    return [int(x) for x in out.split()]


def _alive(pid: int) -> bool:
    try:
        with open(f"/proc/{pid}/stat") as f:
            return f.read().split()[2] != "Z"
    except FileNotFoundError:
        return False


def test_evaluated_agents_never_see_privileged_info(tmp_path) -> None:
    """The runner strips oracle_action, agent_pose and reference_path for non-privileged agents."""
    from vlnce_gym.env import PRIVILEGED_INFO_KEYS

    evaluate("test_hardening:InfoSpy", tmp_path, episodes=2, env_kwargs=FAST, progress=False)
    for r in load_records(tmp_path / "episodes.jsonl").values():
        assert not set(r["info_keys"]) & set(PRIVILEGED_INFO_KEYS) and "instruction" in r["info_keys"]
    env = _make()
    _, info = env.reset(options={"episode_index": 0})
    assert "oracle_action" not in info  # computed only with teacher=True
    _, info = _make(teacher=True).reset(options={"episode_index": 0})
    assert info["oracle_action"] in range(6) and "oracle_distances" in PRIVILEGED_INFO_KEYS
    dist = info["oracle_distances"]  # the teacher's pick is the candidate ending nearest the goal
    assert len(dist) == 6 and dist[info["oracle_action"]] == min(d for d in dist[1:] if d is not None)


def test_episode_file_round_trip_still_reads(tmp_path) -> None:
    """The episode writer and reader used by the matrix agree (a sanity row for the file cases)."""
    eps = [_make().unwrapped.episodes[i] for i in range(2)]
    write_episodes(tmp_path / "two.json.gz", eps)
    assert [e.episode_id for e in read_episodes(tmp_path / "two.json.gz")] == [e.episode_id for e in eps]
