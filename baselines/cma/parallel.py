"""Rollouts on several worker processes, each with its own env (for ``vlnce-train-cma --workers``).

Each worker builds one rendering env and one policy at start-up, then runs chunks of episodes
with the weights it is sent. The episode list is cut into contiguous chunks; the trainer orders
episodes by house, so a worker rebuilds few scenes. Each chunk draws its teacher/learner mix from
its own generator seeded by (seed, chunk), so a run is reproducible for a given worker count
(the serial path, ``workers=1``, keeps :func:`baselines.cma.bc.rollout`'s single generator).
Workers start with forkserver (right for Vulkan) and one torch thread each.
"""

from __future__ import annotations

import multiprocessing as mp

import numpy as np

_STATE: dict = {}


def make_env(split: str, resolution: int):
    """The rendering training/validation env of the CMA trainer (RGB + depth, no semantics)."""
    import gymnasium as gym

    import vlnce_gym  # noqa: F401

    return gym.make(
        "VLNCE-Waypoint-v0",
        split=split,
        render=True,
        teacher=True,  # DAgger labels every visited state with info["oracle_action"]
        sensor={"width": resolution, "height": resolution, "semantic": False},
    )


def _init(splits: tuple[str, ...], resolution: int, config: dict) -> None:
    import torch

    from baselines.cma.checkpoint import build_policy

    torch.set_num_threads(1)
    _STATE["envs"] = {s: make_env(s, resolution) for s in splits}
    _STATE["policy"] = build_policy(**{**config, "embedding_init": "random"})  # weights come from the parent


def _run(job: tuple) -> tuple[dict, dict]:
    from baselines.cma.bc import Buffer, rollout

    split, weights, indices, beta, size, seed, label = job
    policy = _STATE["policy"]
    policy.load_state_dict(weights)
    buffer = Buffer() if label else None
    stats = rollout(
        _STATE["envs"][split],
        policy,
        indices,
        beta,
        size,
        np.random.default_rng(seed),
        buffer,
        progress=False,
    )
    return stats, (buffer.arrays() if buffer is not None else {})


class RolloutPool:
    """``workers`` processes that each hold an env per split and a policy of ``config``.

    Args:
        workers: Number of processes (>= 2; use :func:`baselines.cma.bc.rollout` for one).
        splits: Splits each worker opens an env for (e.g. ``("train", "val_unseen")``).
        resolution: Render size in pixels.
        config: :func:`baselines.cma.checkpoint.build_policy` keyword arguments.
    """

    def __init__(
        self, workers: int, splits: tuple[str, ...], resolution: int, config: dict
    ) -> None:
        if workers < 2:
            raise ValueError(
                f"RolloutPool needs at least 2 workers, got {workers}; "
                "call baselines.cma.bc.rollout directly for one."
            )
        self.workers = workers
        self.pool = mp.get_context("forkserver").Pool(
            workers, _init, (tuple(splits), resolution, config)
        )

    def rollout(
        self,
        split: str,
        policy,
        indices: list[int],
        beta: float,
        size: int,
        seed: int,
        label: bool = True,
    ) -> tuple[dict, dict[str, np.ndarray]]:
        """Like :func:`~baselines.cma.bc.rollout` over the workers; returns (stats, labelled arrays)."""
        weights = {k: v.detach().cpu() for k, v in policy.state_dict().items()}
        chunks = [
            list(c) for c in np.array_split(np.asarray(indices, dtype=int), self.workers) if len(c)
        ]
        jobs = [
            (split, weights, [int(i) for i in c], beta, size, seed * 1000 + j, label)
            for j, c in enumerate(chunks)
        ]
        results = self.pool.map(_run, jobs)
        episodes = sum(s["episodes"] for s, _ in results)
        stats = {"episodes": episodes}
        for key in ("env_steps", "learner_steps"):
            stats[key] = sum(s[key] for s, _ in results)
        for key in ("sr", "spl", "ne"):
            stats[key] = sum(s[key] * s["episodes"] for s, _ in results) / max(1, episodes)
        parts = [a for _, a in results if a]
        arrays = {k: np.concatenate([a[k] for a in parts]) for k in parts[0]} if parts else {}
        return stats, arrays

    def close(self) -> None:
        """Stop the workers."""
        self.pool.close()
        self.pool.join()
