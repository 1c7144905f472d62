"""A worker: one env and one agent that it builds, runs episodes on, and closes.

The same class serves every back-end: in-process (serial), in a child process (``process_main``)
and as a Ray actor. An exception in an episode is retried once on the same worker, then returned
as a failed record carrying the error; a worker that dies is the back-end's business.
"""

from __future__ import annotations

import ctypes
import os
import signal
import sys
import threading
import time
import traceback
from dataclasses import dataclass, field


@dataclass(frozen=True)
class WorkerSpec:
    """What a worker builds: the env's keywords, the agent's name or path, its kwargs, a seed."""

    env_kwargs: dict = field(default_factory=dict)
    agent: str = "random"
    agent_kwargs: dict = field(default_factory=dict)
    seed: int = 0


def failed_record(index: int, error: str, attempts: int, trace: str = "") -> dict:
    """The record of an episode that did not finish."""
    return {"episode_index": index, "error": error, "traceback": trace, "attempts": attempts}


def error_line(err: BaseException) -> str:
    """``Type: message`` on one line."""
    return f"{type(err).__name__}: {' '.join(str(err).split())}"


class EpisodeWorker:
    """Builds the agent, then the env (with the teacher only for a privileged agent)."""

    def __init__(self, spec: WorkerSpec) -> None:
        import gymnasium as gym

        import vlnce_gym  # noqa: F401  (registers the env)
        from agents.base import make_agent
        from agents.runner.episode import wants_privileged

        self.agent = make_agent(spec.agent, spec.agent_kwargs, seed=spec.seed)
        env_kwargs = dict(spec.env_kwargs)
        if wants_privileged(self.agent):
            env_kwargs["teacher"] = True
        self.env = gym.make("VLNCE-Waypoint-v0", **env_kwargs)

    def run(self, index: int) -> dict:
        """Episode ``index``; an exception is retried once, then recorded with its error."""
        from agents.runner.episode import run_episode

        for attempt in (1, 2):
            try:
                return run_episode(self.env, self.agent, index)
            except EpisodeTimeout:
                raise
            except Exception as err:  # noqa: BLE001 - recorded, never lost
                error, trace = error_line(err), traceback.format_exc(limit=5)
        return failed_record(index, error, attempt, trace)

    def close(self) -> None:
        """Close the env (and the agent, when it has a close())."""
        self.env.close()
        closer = getattr(self.agent, "close", None)
        if callable(closer):
            closer()


class EpisodeTimeout(Exception):
    """An episode ran past its wall-clock budget."""


# ----------------------------------------------------------------- child processes
CHILD_ENVIRON = {"OMP_NUM_THREADS": "1", "MKL_NUM_THREADS": "1", "LP_NUM_THREADS": "1"}
"""Set in a pool worker's environment only (never in the caller's process): one thread each for
torch and Mesa's lavapipe, which would otherwise oversubscribe the cores (2 workers gave 1.57x of
1 with default threads on 2 cores, 1.67x with one each)."""


def die_with_parent(parent_pid: int) -> None:
    """Make this process end when ``parent_pid`` ends, even by SIGKILL.

    Linux: the kernel's parent-death signal. Everywhere: a daemon thread polling the parent.
    """
    try:
        libc = ctypes.CDLL("libc.so.6", use_errno=True)
        libc.prctl(1, signal.SIGKILL)  # PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass
    if os.getppid() != parent_pid:  # the parent died before the signal was armed
        os._exit(1)

    def watch() -> None:
        while True:
            time.sleep(1.0)
            if os.getppid() != parent_pid:
                os._exit(1)

    threading.Thread(target=watch, daemon=True, name="die-with-parent").start()


def process_main(conn, spec: WorkerSpec, parent_pid: int) -> None:
    """A pool worker: ("ready",) or ("startup_error", line, trace), then index -> ("record", r).

    Ctrl-C reaches the whole process group; the parent alone handles it (and ends its workers),
    so a worker ignores SIGINT instead of printing a traceback of its own.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    die_with_parent(parent_pid)
    try:
        worker = EpisodeWorker(spec)
        if "torch" in sys.modules:
            sys.modules["torch"].set_num_threads(1)
    except BaseException as err:  # noqa: BLE001 - reported to the parent in one line
        conn.send(("startup_error", error_line(err), traceback.format_exc(limit=8)))
        conn.close()
        return
    conn.send(("ready",))
    try:
        while True:
            index = conn.recv()
            if index is None:
                break
            conn.send(("record", worker.run(index)))
    except (EOFError, BrokenPipeError):
        pass
    finally:
        worker.close()
