"""CMA training throughput: DAgger rollout env steps/s with 1 and with 2 rollout workers.

    python scripts/benchmark_train_cma.py --episodes 40 --repeats 3

What ``vlnce-train-cma`` does in a round, timed on the same train episodes both ways: the
learner acts (``--beta 0``, as in 18 of the capacity recipe's 24 rounds; 1 = the teacher acts;
the learner is ``--checkpoint``, a trained policy, so episodes have their usual length), every
visited state is rendered and labelled with the teacher's action. One worker is
:func:`baselines.cma.bc.rollout` in this process (what the trainer's ``--workers 1`` runs); two
is :class:`baselines.cma.parallel.RolloutPool` (its ``--workers 2``). Each timing follows a warm-up pass on
other episodes (imports, SAPIEN, first renders, so start-up is not counted; it is reported
apart), and the repeats alternate which mode goes first. Medians; run it on an idle machine.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
if str(ROOT) not in sys.path:  # run as a file (python scripts/benchmark_train_cma.py)
    sys.path.insert(0, str(ROOT))


def timed_rollouts(workers: int, indices: list[int], warm: list[int], beta: float, checkpoint: str) -> dict:
    """Start-up seconds, env steps and seconds of one rollout pass over ``indices``."""
    import numpy as np
    import torch

    from baselines.cma.bc import Buffer, rollout
    from baselines.cma.checkpoint import load_policy, policy_config
    from baselines.cma.parallel import RolloutPool, make_env

    torch.manual_seed(0)
    policy, meta = load_policy(checkpoint)
    resolution = int(meta["resolution"])
    t0 = time.perf_counter()  # start-up: the env or the pool, then a warm-up pass
    if workers == 1:
        env = make_env("train", resolution)

        def run(episodes: list[int], seed: int) -> dict:
            return rollout(env, policy, episodes, beta, resolution, np.random.default_rng(seed), Buffer(),
                           progress=False)
        close = env.close
    else:
        pool = RolloutPool(workers, ("train",), resolution, policy_config(policy))

        def run(episodes: list[int], seed: int) -> dict:
            return pool.rollout("train", policy, episodes, beta, resolution, seed)[0]
        close = pool.close
    run(warm, 0)
    start = time.perf_counter() - t0
    t1 = time.perf_counter()
    stats = run(indices, 1)
    seconds = time.perf_counter() - t1
    close()
    return {"start_s": start, "env_steps": stats["env_steps"], "seconds": seconds,
            "steps_per_s": stats["env_steps"] / max(seconds, 1e-9)}


def main(argv: list[str] | None = None) -> int:
    """Print the throughput table (markdown); exit code 0."""
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--episodes", type=int, default=40, help="timed train episodes per pass")
    p.add_argument("--checkpoint", default="baselines/cma/checkpoints/cma_cap_seed0.pt",
                   help="the learner (its resolution is the render size: 32 px for the capacity run's)")
    p.add_argument("--beta", type=float, default=0.0, help="teacher probability (0: the learner acts)")
    p.add_argument("--repeats", type=int, default=3, help="1-worker / 2-worker pairs (medians reported)")
    args = p.parse_args(argv)
    import torch

    torch.set_num_threads(1)  # as vlnce-train-cma runs
    indices = list(range(100, 100 + args.episodes))
    warm = list(range(4))
    runs: dict[int, list[dict]] = {1: [], 2: []}
    for r in range(args.repeats):
        for workers in ((1, 2) if r % 2 == 0 else (2, 1)):
            runs[workers].append(timed_rollouts(workers, indices, warm, args.beta, args.checkpoint))

    def med(workers: int, key: str) -> float:
        return statistics.median(x[key] for x in runs[workers])

    print(f"`python scripts/benchmark_train_cma.py --episodes {args.episodes} --checkpoint "
          f"{args.checkpoint} --beta {args.beta:g} --repeats {args.repeats}` (train episodes "
          f"100-{99 + args.episodes}; DAgger rollouts: render, act, label; medians over repeats)\n")
    print("| rollout workers | env steps | seconds | env steps/s | speed-up | start-up s (not counted) |")
    print("|---|---|---|---|---|---|")
    for w in runs:
        print(f"| {w} | {runs[w][0]['env_steps']} | {med(w, 'seconds'):.1f} | {med(w, 'steps_per_s'):.2f} | "
              f"{med(w, 'steps_per_s') / med(1, 'steps_per_s'):.2f}x | {med(w, 'start_s'):.1f} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
