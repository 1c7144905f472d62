"""`vlnce-train-cma`: train the CMA baseline by DAgger (then optional PPO), resumable.

    vlnce-train-cma --out runs/cma_train --resolution 32 --seed 0
    vlnce-train-cma --out runs/cma_train --resume          # continue an interrupted run

Round 0 is behaviour cloning on teacher rollouts (beta = 1); each later round rolls out a mix of
learner and teacher (beta from --betas), labels every visited state with the teacher's action and
refits on all data so far. After each round: a CSV row (OUT/log.csv), the training curve
(OUT/curve.png: loss and val SR), the resumable state (OUT/state.pt, data shards in OUT/data/) and
the best-by-val-SR policy written to --checkpoint.
"""

from __future__ import annotations

import argparse
import csv
import sys
import time
from pathlib import Path

import numpy as np

CSV_FIELDS = ["round", "beta", "episodes", "train_steps", "env_steps", "samples", "loss", "accuracy", "rollout_sr",
              "val_sr", "val_spl", "val_ne", "wall_s", "rollout_s", "fit_s", "val_s"]


def parse_args(argv: list[str] | None = None) -> argparse.Namespace:
    """Command-line options."""
    p = argparse.ArgumentParser(prog="vlnce-train-cma", description=__doc__.splitlines()[0])
    p.add_argument("--out", default="runs/cma_train", help="run folder (log, curve, state, data)")
    p.add_argument("--checkpoint", default=None,
                   help="where the best policy (by val SR) is written (default OUT/best.pt; the "
                        "shipped baselines/cma/checkpoints/cma.pt is replaced only by hand)")
    p.add_argument("--resolution", type=int, default=32, help="render and policy input size, pixels")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--betas", default="1,0.5,0.25,0", help="teacher probability per round (round 0 = BC)")
    p.add_argument("--episodes", default="250,150,150,150",
                   help="train episodes per round (one number, or one per round)")
    p.add_argument("--epochs", default="6,4,4,4", help="BC epochs per round (one, or one per round)")
    p.add_argument("--batch-size", type=int, default=64)
    p.add_argument("--lr", type=float, default=1e-3)
    p.add_argument("--hidden", type=int, default=96)
    p.add_argument("--stop-weight", type=float, default=1.0,
                   help="loss weight of STOP-labelled states in BC (STOP is a small share of the labels)")
    p.add_argument("--model", default="cma", choices=("cma", "seq2seq"),
                   help="cma: cross-modal attention; seq2seq: instruction GRU + view CNN, no attention")
    p.add_argument("--embedding-init", default="random", choices=("minilm", "random"),
                   help="initial WordPiece embedding rows: MiniLM's word embeddings by PCA, or N(0, 0.1)")
    p.add_argument("--train-split", default="train",
                   help="split the rollouts come from ('train' is the benchmark's version; 'train@v2' pins one)")
    p.add_argument("--val-split", default="val_unseen")
    p.add_argument("--val-start", type=int, default=200,
                   help="first validation episode (200+ keeps clear of the first 100 that are reported)")
    p.add_argument("--val-episodes", type=int, default=30)
    p.add_argument("--ppo-steps", type=int, default=0, help="optional PPO fine-tuning steps after DAgger")
    p.add_argument("--workers", type=int, default=1,
                   help="rollout processes, each with its own env (1 = in this process)")
    p.add_argument("--until-round", type=int, default=None,
                   help="stop after this round (continue later with --resume)")
    p.add_argument("--resume", action="store_true", help="continue from OUT/state.pt")
    p.add_argument("--quiet", action="store_true", help="no progress bars")
    return p.parse_args(argv)


def _per_round(text: str, rounds: int, cast=float) -> list:
    vals = [cast(v) for v in str(text).split(",") if v.strip()]
    if len(vals) == 1:
        vals = vals * rounds
    if len(vals) != rounds:
        raise ValueError(f"give one value or {rounds} comma-separated values (one per round), got {text!r}.")
    return vals


def _train_indices(n_total: int, count: int, rng: np.random.Generator, houses: int) -> list[int]:
    """A random sample of train episodes, ordered by house so each house's scene is built once."""
    picked = rng.choice(n_total, size=min(count, n_total), replace=False)
    return sorted((int(i) for i in picked), key=lambda i: (i % houses, i))


def _write_log(path: Path, rows: list[dict]) -> None:
    """Rewrite the CSV log with ``rows`` (atomically)."""
    tmp = path.with_suffix(".tmp")
    with open(tmp, "w", newline="") as f:
        writer = csv.DictWriter(f, CSV_FIELDS)
        writer.writeheader()
        writer.writerows(rows)
    tmp.replace(path)


def _make_env(split: str, res: int):
    from baselines.cma.parallel import make_env

    return make_env(split, res)


def _ppo_finetune(policy, args, log) -> None:
    """PPO with the env reward, starting from the DAgger weights (in-policy mask)."""
    from stable_baselines3 import PPO

    from baselines.cma.checkpoint import policy_config
    from baselines.cma.obs import CMAObservation
    from baselines.cma.policy import CMAPolicy

    cfg = policy_config(policy)
    env = CMAObservation(_make_env(args.train_split, args.resolution), size=cfg["size"])
    from baselines.cma.checkpoint import _extractors

    kwargs = {"features_extractor_class": _extractors()[cfg["model"]],
              "features_extractor_kwargs": {k: cfg[k] for k in ("hidden", "embed", "view_dim")}}
    model = PPO(CMAPolicy, env, n_steps=128, batch_size=64, n_epochs=4, learning_rate=1e-4,
                policy_kwargs=kwargs, seed=args.seed, verbose=0, device="cpu")
    model.policy.load_state_dict(policy.state_dict())
    model.learn(args.ppo_steps, progress_bar=not args.quiet)
    policy.load_state_dict(model.policy.state_dict())
    log(f"PPO fine-tuning: {args.ppo_steps} env steps")


def main(argv: list[str] | None = None) -> int:
    """Run (or resume) the training; exit code 0 on success, 2 on bad input."""
    args = parse_args(argv)
    from vlnce_gym.episodes.splits import parse_split

    betas = [float(b) for b in args.betas.split(",") if b.strip()]
    try:
        episodes = _per_round(args.episodes, len(betas), int)
        epochs = _per_round(args.epochs, len(betas), int)
        if parse_split(args.train_split)[0] != "train":
            raise ValueError(f"--train-split {args.train_split!r} is refused: rollouts come from the "
                             "train split only (e.g. 'train' or 'train@v2')")
        if parse_split(args.val_split)[0] == "test":
            raise ValueError("--val-split test is refused: choices (the best checkpoint) are made on "
                             "train/val splits only; use val_unseen or val_seen")
    except ValueError as err:
        print(f"vlnce-train-cma: {err}", file=sys.stderr)
        return 2
    import torch

    from baselines.cma.bc import Buffer, rollout, train_epochs
    from baselines.cma.checkpoint import build_policy, safe_load, save_policy
    from baselines.cma.plot import plot_curve

    torch.set_num_threads(1)
    out = Path(args.out)
    (out / "data").mkdir(parents=True, exist_ok=True)
    log_file = open(out / "train.log", "a")

    def log(msg: str) -> None:
        line = f"[{time.strftime('%H:%M:%S')}] {msg}"
        print(line, flush=True)
        log_file.write(line + "\n")
        log_file.flush()

    torch.manual_seed(args.seed)
    rng = np.random.default_rng(args.seed)
    policy = build_policy(args.resolution, hidden=args.hidden, model=args.model,
                          embedding_init=args.embedding_init)
    optimizer = torch.optim.Adam(policy.parameters(), lr=args.lr)
    buffer, rows, start_round, wall0, best = Buffer(), [], 0, 0.0, -1.0
    state_path = out / "state.pt"
    # the generator version is explicit, so a resumed run keeps its text when the default changes
    splits = ["{}@v{}".format(*parse_split(args.train_split)), "{}@v{}".format(*parse_split(args.val_split))]
    checkpoint = Path(args.checkpoint) if args.checkpoint else out / "best.pt"
    if args.resume and state_path.is_file():
        state = safe_load(state_path)  # weights_only=True: plain tensors and numbers, no pickled code
        if state.get("splits", splits) != splits:
            log_file.close()
            print(f"vlnce-train-cma: {out} was trained on {state['splits']} but this command names "
                  f"{splits}; pass the same --train-split / --val-split to resume, or a new --out.",
                  file=sys.stderr)
            return 2
        policy.load_state_dict(state["policy"])
        optimizer.load_state_dict(state["optimizer"])
        rng.bit_generator.state = state["rng"]
        if "torch_rng" in state:  # states written before it was saved lack it
            torch.set_rng_state(state["torch_rng"])
        start_round, wall0, best = state["round"] + 1, state["wall_s"], state["best"]
        for r in range(start_round):
            with np.load(out / "data" / f"round_{r}.npz") as shard:
                buffer.extend({k: shard[k] for k in shard.files})
        with open(out / "log.csv") as f:  # drop a row a kill left after the last saved state
            rows = [row for row in csv.DictReader(f) if int(row["round"]) < start_round]
        _write_log(out / "log.csv", rows)
        log(f"resumed after round {start_round - 1}: {len(buffer)} samples")
    else:  # a fresh run (also --resume with nothing saved yet): a new log
        with open(out / "log.csv", "w", newline="") as f:
            csv.DictWriter(f, CSV_FIELDS).writeheader()
    t0 = time.perf_counter() - wall0
    env = _make_env(args.train_split, args.resolution)
    val_env = _make_env(args.val_split, args.resolution)
    n_train = len(env.unwrapped.episodes)
    spec = getattr(env.unwrapped.episodes, "spec", None)
    houses = len(spec.house_seeds) if spec is not None else 1  # episode i is in house i % houses
    env_steps = int(rows[-1]["env_steps"]) if rows else 0
    train_steps = int(rows[-1]["train_steps"]) if rows else 0
    val_idx = list(range(args.val_start, args.val_start + args.val_episodes))
    pool = None
    if args.workers > 1:
        from baselines.cma.checkpoint import policy_config
        from baselines.cma.parallel import RolloutPool

        pool = RolloutPool(args.workers, (args.train_split, args.val_split), args.resolution, policy_config(policy))
    last = len(betas) - 1 if args.until_round is None else min(len(betas) - 1, args.until_round)
    for r in range(start_round, last + 1):
        shard = Buffer()
        idx = _train_indices(n_train, episodes[r], rng, houses)
        t_roll = time.perf_counter()
        if pool is None:
            roll = rollout(env, policy, idx, betas[r], args.resolution, rng, shard, not args.quiet,
                           desc=f"round {r} rollouts (beta {betas[r]})")
        else:
            roll, arrays = pool.rollout(args.train_split, policy, idx, betas[r], args.resolution,
                                        args.seed * 100_003 + r)
            shard.extend(arrays)
        t_fit = time.perf_counter()
        env_steps += roll["env_steps"]
        train_steps += roll["env_steps"]
        np.savez(out / "data" / f"round_{r}.npz", episode_indices=np.array(idx), **shard.arrays())
        buffer.extend(shard.arrays())
        fit = train_epochs(policy, buffer.arrays(), optimizer, epochs[r], args.batch_size, rng,
                           not args.quiet, stop_weight=args.stop_weight)
        t_val = time.perf_counter()
        if pool is None:
            val = rollout(val_env, policy, val_idx, 0.0, args.resolution, rng, None, not args.quiet,
                          desc="validation")
        else:
            val, _ = pool.rollout(args.val_split, policy, val_idx, 0.0, args.resolution, 0, label=False)
        env_steps += val["env_steps"]
        times = {"rollout_s": round(t_fit - t_roll, 1), "fit_s": round(t_val - t_fit, 1),
                 "val_s": round(time.perf_counter() - t_val, 1)}
        row = {"round": r, "beta": betas[r], "episodes": roll["episodes"], "train_steps": train_steps,
               "env_steps": env_steps,
               "samples": len(buffer), "loss": round(fit["loss"], 4), "accuracy": round(fit["accuracy"], 4),
               "rollout_sr": round(roll["sr"], 4), "val_sr": round(val["sr"], 4),
               "val_spl": round(val["spl"], 4), "val_ne": round(val["ne"], 3),
               "wall_s": round(time.perf_counter() - t0, 1), **times}
        rows.append(row)
        with open(out / "log.csv", "a", newline="") as f:
            csv.DictWriter(f, CSV_FIELDS).writerow(row)
        plot_curve(rows, out / "curve.png")
        meta = {"seed": args.seed, "resolution": args.resolution, "round": r, "env_steps": env_steps,
                "samples": len(buffer), "val_sr": val["sr"], "val_split": args.val_split,
                "val_episodes": val_idx, "wall_s": row["wall_s"], "args": vars(args)}
        save_policy(policy, out / "last.pt", meta)
        save_policy(policy, out / "rounds" / f"round_{r}.pt", meta)  # the curve, re-measurable later
        if val["sr"] >= best:
            best = val["sr"]
            save_policy(policy, checkpoint, meta)
        tmp = state_path.with_suffix(".tmp")
        torch.save({"policy": policy.state_dict(), "optimizer": optimizer.state_dict(),
                    "rng": rng.bit_generator.state, "torch_rng": torch.get_rng_state(), "round": r,
                    "wall_s": row["wall_s"], "best": best, "splits": splits}, tmp)
        tmp.replace(state_path)  # atomic: a kill mid-save leaves the previous round's state
        log(" ".join(f"{k}={v}" for k, v in row.items()))
    if pool is not None:
        pool.close()
    if args.ppo_steps > 0:
        _ppo_finetune(policy, args, log)
        save_policy(policy, out / "ppo.pt", {"seed": args.seed, "ppo_steps": args.ppo_steps})
    log(f"done: {env_steps} env steps, {time.perf_counter() - t0:.0f} s; best val SR {best:.3f} "
        f"-> {checkpoint}")
    log_file.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
