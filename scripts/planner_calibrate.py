"""STOP's score offset for the planner adapter (``train_planner calibrate``), chosen on held-out
*train* rows, never on validation or test."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from scripts.planner_layers import top_scores
from scripts.train_planner import _backend, build_cache


def calibrate(args) -> int:
    """Choose the score head's STOP offset on held-out train rows (never val/test): the offset
    added to STOP's score that maximises STOP's F1 there (STOP is ~1 step in 9 and decides
    success; teacher agreement alone is maximised by never stopping). Written into the adapter's
    score_head.safetensors as ``stop_bias``."""
    import torch
    from peft import PeftModel
    from safetensors.torch import load_file, save_file

    torch.set_num_threads(args.threads)
    rows = [json.loads(line) for p in args.data for line in Path(p).read_text().splitlines() if line.strip()]
    held_out = range(args.holdout_from, args.holdout_to)
    all_rows, rows = rows, [r for r in rows if r["episode_index"] in held_out]
    if not rows:
        print(f"train_planner: no rows of train episodes {args.holdout_from}-{args.holdout_to - 1} to calibrate on.",
              file=sys.stderr)
        return 2
    work = Path(args.work)
    backend = _backend()
    adapter_dir = work / "adapter"
    model = PeftModel.from_pretrained(backend.model, str(adapter_dir), is_trainable=False)
    model.eval()
    head_path = adapter_dir / "score_head.safetensors"
    head = load_file(str(head_path))
    args.views, args.objective = 1, "score"
    if args.cache:  # the training run's cache (same rows and settings): the held-out rows are in it
        examples = [e for e in build_cache(args, backend, all_rows, Path(args.cache))
                    if e["episode_index"] in held_out]
    else:
        examples = build_cache(args, backend, rows, work / "cache")
    with torch.inference_mode():
        scores = [top_scores(model, e["h"], e["positions"], {k: head[k] for k in ("weight", "bias")}, args.layers)
                  for e in examples]
    teach = [e["teacher"] for e in examples]
    steps = [(r["episode_index"], r["t"]) for r in rows]
    table = []
    for bias in np.arange(-2.0, 6.01, 0.25):
        pred = [int((sc + torch.tensor([bias] + [0.0] * (len(sc) - 1))).argmax()) for sc in scores]
        tp = sum(p == t == 0 for p, t in zip(pred, teach))
        recall, precision = tp / max(1, teach.count(0)), tp / max(1, pred.count(0))
        f1 = 2 * recall * precision / max(1e-9, recall + precision)
        acc = sum(p == t for p, t in zip(pred, teach)) / len(pred)
        table.append({"stop_bias": float(bias), "f1": round(f1, 4), "recall": round(recall, 4),
                      "precision": round(precision, 4), "acc": round(acc, 4),
                      "first_stop": round(first_stop_right(steps, pred, teach), 4)})
    key = "first_stop" if args.criterion == "episode" else "f1"
    best = max(table, key=lambda r: (r[key], -abs(r["stop_bias"])))
    head["stop_bias"] = torch.tensor(best["stop_bias"])
    save_file(head, str(head_path))
    (work / "calibration.json").write_text(json.dumps({"rows": len(rows), "best": best, "table": table}, indent=1))
    print(json.dumps({"rows": len(rows), "best": best, "at_zero": next(r for r in table if r["stop_bias"] == 0.0)}))
    return 0


def first_stop_right(steps: list[tuple[int, int]], pred: list[int], teach: list[int]) -> float:
    """Share of episodes whose first predicted STOP, along the collected steps in order, falls on a
    step where the teacher stops (an episode with no predicted STOP counts as wrong): an episode
    ends at its first STOP, so this is closer to success than per-step F1."""
    first: dict[int, tuple[int, bool]] = {}
    for (episode, t), p, y in zip(steps, pred, teach):
        first.setdefault(episode, (10**9, False))
        if p == 0 and t < first[episode][0]:
            first[episode] = (t, y == 0)
    return sum(ok for _, ok in first.values()) / max(1, len(first))
