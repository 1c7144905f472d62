"""Score a waypoint predictor against the oracle ground truth: |Delta|, %Open, d_C, d_H, time.

Example::

    .venv/bin/python -m scripts.eval_waypoints --predictor learned --split val_unseen \
        --poses 30 --out runs/waypoint_eval/learned.json
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path

from vlnce_gym.waypoints import make_predictor
from vlnce_gym.waypoints.evaluation import benchmark_predictor, evaluate_waypoints


def main(argv: list[str] | None = None) -> None:
    """CLI entry point."""
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--predictor", default="learned", help="registered predictor name")
    p.add_argument("--kwargs", default="{}", help="JSON keyword arguments for the predictor")
    p.add_argument("--split", default="val_unseen")
    p.add_argument("--houses", type=int, default=0, help="first N houses of the split (0 = all)")
    p.add_argument(
        "--house-seeds", default="", help="comma-separated house seeds instead of the split's"
    )
    p.add_argument("--poses", type=int, default=30, help="poses per house")
    p.add_argument("--k", type=int, default=5, help="candidates per pose")
    p.add_argument("--resolution", type=int, default=64)
    p.add_argument("--threads", type=int, default=1, help="torch threads")
    p.add_argument(
        "--bench",
        type=int,
        default=0,
        help="time N repeated predictions on one panorama (skips the metrics when --poses 0)",
    )
    p.add_argument("--out", default=None, help="write the figures to this JSON file")
    args = p.parse_args(argv)
    os.environ.setdefault("OMP_NUM_THREADS", str(args.threads))
    import torch

    torch.set_num_threads(args.threads)
    predictor = make_predictor(args.predictor, **json.loads(args.kwargs))
    seeds = tuple(int(x) for x in args.house_seeds.split(",") if x) or None
    figures = {}
    if args.poses > 0:
        figures.update(
            evaluate_waypoints(
                predictor, args.split, args.houses, args.poses, args.k, args.resolution, seeds=seeds
            )
        )
    if args.bench > 0:
        figures.update(
            benchmark_predictor(predictor, args.split, args.k, args.resolution, args.bench)
        )
    figures.update(
        predictor=args.predictor,
        kwargs=json.loads(args.kwargs),
        split=args.split,
        house_seeds=args.house_seeds,
        k=args.k,
        resolution=args.resolution,
        threads=args.threads,
    )
    text = json.dumps(figures, indent=1)
    print(text)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(text + "\n")


if __name__ == "__main__":
    main()
