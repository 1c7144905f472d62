"""Run back-ends behind one interface: serial, local processes, Ray actors.

A back-end runs episode indices and hands every finished record to ``record`` (in any order).
They share the bookkeeping: an exception inside an episode is retried once by the worker
itself; a worker that dies (crash, ``os._exit``, OOM kill) has its episode retried once on a
fresh worker, then recorded as failed; an episode past its wall-clock budget
(``episode_timeout``) is recorded as failed with that cause, its worker replaced, and the run
goes on.
"""

from __future__ import annotations

import multiprocessing as mp
import os
import signal
import threading
import time
from contextlib import contextmanager
from dataclasses import dataclass
from multiprocessing.connection import wait
from typing import Callable, Protocol

from agents.runner.worker import (
    CHILD_ENVIRON,
    EpisodeTimeout,
    EpisodeWorker,
    WorkerSpec,
    error_line,
    failed_record,
    process_main,
)
from vlnce_gym.registry import Registry

Record = Callable[[dict], None]
BACKENDS = Registry("run back-end")


def register_backend(name: str):
    """Class decorator: make a back-end available to :func:`make_backend` under ``name``."""
    return BACKENDS.register(name)


def make_backend(name: str, **kwargs) -> Backend:
    """A registered back-end by name ('serial', 'processes', 'ray'); an unknown name lists them."""
    return BACKENDS.get(name)(**kwargs)


class Backend(Protocol):
    """Runs episodes and hands each finished (or failed) record to ``record``."""

    name: str

    def run(self, todo: list[int], record: Record) -> None:
        """Run every index in ``todo``."""


class WorkerStartupError(RuntimeError):
    """A worker could not build its env or agent (the cause is the same for every episode)."""


def timeout_record(index: int, seconds: float) -> dict:
    """The record of an episode stopped by its wall-clock budget."""
    return failed_record(index, f"EpisodeTimeout: the episode ran past its {seconds:g} s budget "
                                "(--episode-timeout); the agent or its LLM server may hang", 1)


@dataclass
class CrashBook:
    """Counts worker deaths per episode: the first is retried, the second recorded as failed."""

    tries: int = 2

    def __post_init__(self) -> None:
        self.crashes: dict[int, int] = {}

    def crashed(self, index: int, cause: str) -> dict | None:
        """A failed record once ``index`` has crashed ``tries`` times, else None (retry it)."""
        n = self.crashes[index] = self.crashes.get(index, 0) + 1
        return failed_record(index, f"worker crashed: {cause}", n) if n >= self.tries else None


# ----------------------------------------------------------------- serial
@register_backend("serial")
class SerialBackend:
    """One env and agent in this process. The budget is enforced with SIGALRM (main thread only)."""

    name = "serial"

    def __init__(self, spec: WorkerSpec, workers: int = 1, episode_timeout: float | None = None) -> None:
        self.spec, self.timeout = spec, episode_timeout

    def run(self, todo: list[int], record: Record) -> None:
        """Run the episodes one after the other."""
        try:
            worker = EpisodeWorker(self.spec)
        except Exception as err:  # noqa: BLE001 - the same cause would fail every episode
            raise WorkerStartupError(error_line(err)) from err
        try:
            for i in todo:
                try:
                    with _alarm(self.timeout):
                        r = worker.run(i)
                except EpisodeTimeout:
                    r = timeout_record(i, self.timeout)
                record(r)
        finally:
            worker.close()


@contextmanager
def _alarm(seconds: float | None):
    usable = seconds and threading.current_thread() is threading.main_thread() and hasattr(signal, "setitimer")
    if not usable:
        yield
        return

    def ring(signum, frame):
        raise EpisodeTimeout()

    old = signal.signal(signal.SIGALRM, ring)
    signal.setitimer(signal.ITIMER_REAL, float(seconds))
    try:
        yield
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)


# ----------------------------------------------------------------- local processes
@contextmanager
def _child_environ(values: dict):
    """Set environment variables only for processes started inside the block."""
    old = {k: os.environ.get(k) for k in values}
    os.environ.update({k: v for k, v in values.items() if k not in os.environ})  # the user's own win
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


@contextmanager
def _sigint_ignored_by_children():
    """Start processes with SIGINT ignored from their first instruction.

    A spawned child imports the package before ``process_main`` can ignore SIGINT; a Ctrl-C
    in that window printed the child's KeyboardInterrupt traceback. An ignored disposition
    survives exec and Python keeps it, so the child never sees the signal. The parent ignores
    it too for the few milliseconds the start takes (a Ctrl-C inside them is lost: press again).
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


class _Slot:
    """One child process and the episode it is running."""

    def __init__(self, ctx, spec: WorkerSpec) -> None:
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=process_main, args=(child, spec, os.getpid()), daemon=True)
        with _child_environ(CHILD_ENVIRON), _sigint_ignored_by_children():
            self.proc.start()
        child.close()
        self.ready = False
        self.index: int | None = None
        self.started = 0.0

    def give(self, index: int) -> None:
        self.conn.send(index)
        self.index, self.started = index, time.monotonic()

    def stop(self) -> None:
        """Ask the worker to close its env and end; kill it if it does not within 10 s."""
        try:
            self.conn.send(None)
        except OSError:
            pass
        self.proc.join(10)
        self.kill()

    def kill(self) -> None:
        if self.proc.is_alive():
            self.proc.kill()
        self.proc.join(5)
        self.conn.close()


@register_backend("processes")
class ProcessBackend:
    """``workers`` spawned processes, one env + agent each, one episode in flight each.

    Spawned (not forked: Vulkan and SAPIEN are not fork-safe), each with one torch and one
    lavapipe thread, each ending when this process ends, even by SIGKILL.
    """

    name = "processes"

    def __init__(self, spec: WorkerSpec, workers: int = 2, episode_timeout: float | None = None) -> None:
        self.spec, self.workers, self.timeout = spec, max(1, workers), episode_timeout

    def run(self, todo: list[int], record: Record) -> None:
        """Run the episodes on the worker processes."""
        ctx = mp.get_context("spawn")
        pending, book = list(todo), CrashBook()
        slots = [_Slot(ctx, self.spec) for _ in range(min(self.workers, len(pending)))]
        try:
            while slots:
                for s in list(slots):
                    if s.ready and s.index is None:
                        if pending:
                            s.give(pending.pop(0))
                        else:
                            s.stop()
                            slots.remove(s)
                if not slots:
                    break
                ready = wait([s.conn for s in slots] + [s.proc.sentinel for s in slots], timeout=self._poll())
                for s in list(slots):
                    if self._serve(s, ready, record, book, pending):
                        continue
                    s.kill()
                    slots.remove(s)
                    if pending:
                        slots.append(_Slot(ctx, self.spec))
        finally:
            for s in slots:
                s.kill()

    def _serve(self, s: _Slot, ready: list, record: Record, book: CrashBook, pending: list[int]) -> bool:
        """Handle one slot's message, death or overrun; False when its process must be replaced."""
        if s.conn in ready:
            try:
                msg = s.conn.recv()
            except (EOFError, OSError):
                msg = None
            if msg is not None:
                if msg[0] == "startup_error":
                    raise WorkerStartupError(msg[1])
                if msg[0] == "ready":
                    s.ready = True
                else:
                    s.index = None
                    record(msg[1])
                return True
        elif s.proc.sentinel not in ready:
            if s.index is not None and self.timeout and time.monotonic() - s.started > self.timeout:
                record(timeout_record(s.index, self.timeout))
                s.index = None
                return False
            return True
        # the process ended
        s.proc.join(5)
        if not s.ready:
            raise WorkerStartupError(f"a worker process died while starting (exit code {s.proc.exitcode}); "
                                     "run with --workers 1 to see its error")
        if s.index is not None:
            failed = book.crashed(s.index, f"the process ended with exit code {s.proc.exitcode}")
            if failed is None:
                pending.insert(0, s.index)
            else:
                record(failed)
            s.index = None
        return False

    def _poll(self) -> float | None:
        return None if not self.timeout else min(1.0, self.timeout / 4)


# ----------------------------------------------------------------- Ray
@register_backend("ray")
class RayBackend:
    """The same work as Ray actors (one env + agent each), on a local instance or a cluster."""

    name = "ray"

    def __init__(self, spec: WorkerSpec, workers: int = 2, episode_timeout: float | None = None,
                 address: str | None = None) -> None:
        self.spec, self.workers, self.timeout, self.address = spec, max(1, workers), episode_timeout, address

    def run(self, todo: list[int], record: Record) -> None:
        """Run the episodes on Ray actors; a dead or overdue actor is replaced."""
        try:
            import ray
        except ImportError as err:
            raise ValueError("--ray needs Ray: pip install 'vlnce_gym[ray]' (or pip install ray).") from err
        if not ray.is_initialized():
            if self.address:
                ray.init(address=self.address, ignore_reinit_error=True, log_to_driver=False)
            else:
                ray.init(num_cpus=self.workers, include_dashboard=False, log_to_driver=False)
        actor_cls = ray.remote(num_cpus=1, max_restarts=0)(EpisodeWorker)
        idle = [actor_cls.remote(self.spec) for _ in range(self.workers)]
        pending, book, running = list(todo), CrashBook(), {}  # ref -> (actor, index, started)
        try:
            while pending or running:
                while pending and idle:
                    actor, i = idle.pop(), pending.pop(0)
                    running[actor.run.remote(i)] = (actor, i, time.monotonic())
                ready, _ = ray.wait(list(running), num_returns=1, timeout=self._poll())
                for ref in ready:
                    actor, i, _ = running.pop(ref)
                    try:
                        record(ray.get(ref))
                        idle.append(actor)
                    except Exception as err:  # noqa: BLE001 - RayActorError, worker died
                        ray.kill(actor)
                        idle.append(actor_cls.remote(self.spec))
                        failed = book.crashed(i, error_line(err))
                        if failed is None:
                            pending.insert(0, i)
                        else:
                            record(failed)
                now = time.monotonic()
                for ref, (actor, i, started) in list(running.items()):
                    if self.timeout and now - started > self.timeout:
                        running.pop(ref)
                        ray.kill(actor)
                        idle.append(actor_cls.remote(self.spec))
                        record(timeout_record(i, self.timeout))
        finally:
            for actor in idle + [a for a, _, _ in running.values()]:
                ray.kill(actor)

    def _poll(self) -> float | None:
        return None if not self.timeout else min(1.0, self.timeout / 4)
