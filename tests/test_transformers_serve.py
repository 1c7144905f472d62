"""A real ``transformers serve`` on a loopback port serves the local model folder to ``openai:``.

The server is started as README's "OpenAI-compatible servers" section says (one thread, offline,
the converted SmolLM2-135M-Instruct folder on the command line) and one short Cog-GA episode runs
through ``openai:<folder>@http://127.0.0.1:PORT/v1``. The server ignores ``response_format`` and
``logprobs``, so every answer is read from its text; an unreadable one is a counted fallback.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import gymnasium as gym
import pytest

import vlnce_gym  # noqa: F401
from agents.base import make_agent
from agents.cog_ga.llm.embedded import converted_model_dir
from agents.runner import run_episode

pytestmark = [pytest.mark.slow, pytest.mark.render]
START_TIMEOUT_S = 120.0


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def serve_command(folder: str, port: int) -> list[str]:
    """README's command, with the ``transformers`` console script of this interpreter's environment."""
    cli = Path(sys.executable).parent / "transformers"
    if not cli.exists():
        pytest.fail(f"no transformers console script next to {sys.executable}; run make setup.")
    return [str(cli), "serve", folder, "--host", "127.0.0.1", "--port", str(port)]


def stop_session(proc: subprocess.Popen, grace_s: float = 15.0) -> None:
    """SIGTERM the server's session (its model process too); SIGKILL it if anything is left after ``grace_s``.

    A served-from server sometimes lingers after uvicorn's "Finished server process", so the
    whole process group is watched, not only the process started.
    """
    for sig in (signal.SIGTERM, signal.SIGKILL):
        deadline = time.monotonic() + grace_s
        try:
            os.killpg(proc.pid, sig)
            while time.monotonic() < deadline:
                proc.poll()  # reap the leader, whose zombie would keep the group alive
                os.killpg(proc.pid, 0)  # ProcessLookupError once no process of the group is left
                time.sleep(0.2)
        except ProcessLookupError:
            return


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    """(model folder, base URL, server log path) of a running ``transformers serve``; stopped after."""
    from transformers.utils.import_utils import is_serve_available

    if not is_serve_available():
        pytest.fail("transformers serve needs fastapi and uvicorn (the llm extra): run make setup.")
    folder, port = str(converted_model_dir()), _free_port()
    log_path = tmp_path_factory.mktemp("serve") / "server.log"
    env = dict(os.environ, OMP_NUM_THREADS="1", HF_HUB_OFFLINE="1", TRANSFORMERS_OFFLINE="1",
               PYTHONUNBUFFERED="1")  # its access log is read by the test
    with open(log_path, "w") as log:
        proc = subprocess.Popen(serve_command(folder, port), stdout=log, stderr=subprocess.STDOUT, env=env,
                                start_new_session=True)
    try:
        t0, url = time.perf_counter(), f"http://127.0.0.1:{port}"
        while True:
            if proc.poll() is not None:
                pytest.fail(f"transformers serve exited with code {proc.returncode}:\n{log_path.read_text()[-4000:]}")
            try:
                with urllib.request.urlopen(f"{url}/v1/models", timeout=2) as r:
                    if r.status == 200 and folder in r.read().decode():
                        break
            except OSError:
                pass
            if time.perf_counter() - t0 > START_TIMEOUT_S:
                pytest.fail(f"transformers serve did not answer on {url} within {START_TIMEOUT_S:.0f} s:\n"
                            f"{log_path.read_text()[-4000:]}")
            time.sleep(0.25)
        print(f"transformers serve answered after {time.perf_counter() - t0:.1f} s")
        yield folder, f"{url}/v1", log_path
    finally:
        stop_session(proc)


def served_requests(log_path: Path) -> int:
    """Chat completions the server answered with 200, from its access log."""
    return log_path.read_text().count('"POST /v1/chat/completions HTTP/1.1" 200')


def test_one_cog_ga_episode_through_transformers_serve(served):
    folder, base_url, log_path = served
    env = gym.make("VLNCE-Waypoint-v0", split="val_seen", resolution=32, max_steps=3)
    try:
        agent = make_agent("cog-ga", {"llm": f"openai:{folder}@{base_url}", "embedder": "hash", "cache": None,
                                      "memory": None})
        t0 = time.perf_counter()
        rec = run_episode(env, agent, 3)
        seconds = time.perf_counter() - t0
    finally:
        env.close()
    trace = rec.pop("_trace")
    steps = trace["steps"]
    assert "error" not in rec and 1 <= rec["steps"] <= 3 and "spl" in rec  # the episode ran to its end
    assert len(steps) == rec["steps"] == len(rec["actions"])
    # one planner call per step, plus the instruction split and rationalizations (complete calls)
    assert rec["llm_calls"] > rec["steps"] and rec["prompt_tokens"] > 100 * rec["steps"]
    expected, deadline = rec["llm_calls"] + rec["retries"], time.monotonic() + 5
    while (requests := served_requests(log_path)) < expected and time.monotonic() < deadline:
        time.sleep(0.1)  # an access-log line may trail its response
    assert requests == expected  # every call, re-asks included, reached this server
    fallbacks = 0
    for s, action, offered in zip(steps, rec["actions"], rec["offered"]):
        assert s["choice"] == s["action"] == action
        if s["reason"] == "llm":  # the model's answer is the action (0 = STOP)
            k = s["llm_choice"]
            valid = [i + 1 for i, c in enumerate(offered) if c is not None]
            assert 0 <= k < len(s["options"]) and (k == 0) == (action == 0) and (k == 0 or valid[k - 1] == action)
        else:
            assert s["reason"] == "fallback: LLM answer unreadable" and s["llm_choice"] is None
            fallbacks += 1
    assert rec["unreadable_answers"] == fallbacks == rec["parse_failures"]
    print(f"{rec['steps']} steps, {rec['llm_calls']} calls ({requests} requests), {seconds:.1f} s, "
          f"{rec['llm_seconds'] / rec['llm_calls']:.2f} s/call, {fallbacks} unreadable")
