"""STOP's score offset for the planner adapter (``train_planner calibrate``), chosen on held-out
*train* rows, never on validation or test."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from scripts.planner_layers import top_scores
from scripts.train_planner import _add_stop_within, _backend, build_cache

#: fewer held-out STOP labels than this and the chosen offset moves with a few rows
FEW_STOP_LABELS = 30


def calibrate(args) -> int:
    """Choose the score head's STOP offset on held-out train rows (never val/test): the offset
    added to STOP's score that maximises STOP's F1 there (STOP is ~1 step in 9 and decides
    success; teacher agreement alone is maximised by never stopping). Written into the adapter's
    score_head.safetensors as ``stop_bias``."""
    import torch
    from peft import PeftModel
    from safetensors.torch import load_file, save_file

    low, high = args.offsets
    if not (low <= 0.0 <= high and (4 * low).is_integer() and (4 * high).is_integer()):
        print(f"train_planner: --offsets {low:g} {high:g} must be multiples of 0.25 from at most 0 to at least 0 "
              "(0 is the untouched head); e.g. --offsets -4 6.", file=sys.stderr)
        return 2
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
    for bias in np.arange(low, high + 0.01, 0.25):
        pred = [int((sc + torch.tensor([bias] + [0.0] * (len(sc) - 1))).argmax()) for sc in scores]
        tp = sum(p == t == 0 for p, t in zip(pred, teach))
        recall, precision = tp / max(1, teach.count(0)), tp / max(1, pred.count(0))
        f1 = 2 * recall * precision / max(1e-9, recall + precision)
        acc = sum(p == t for p, t in zip(pred, teach)) / len(pred)
        table.append({"stop_bias": float(bias), "f1": round(f1, 4), "recall": round(recall, 4),
                      "precision": round(precision, 4), "acc": round(acc, 4),
                      "first_stop": round(first_stop_right(steps, pred, teach), 4)})
    best, warnings = choose_offset(table, "first_stop" if args.criterion == "episode" else "f1", teach.count(0))
    for warning in warnings:
        print(f"train_planner: {warning}", file=sys.stderr)
    head["stop_bias"] = torch.tensor(best["stop_bias"])
    save_file(head, str(head_path))
    (work / "calibration.json").write_text(json.dumps({"rows": len(rows), "stop_labels": teach.count(0), "best": best,
                                                       "warnings": warnings, "table": table}, indent=1))
    at_zero = next(r for r in table if r["stop_bias"] == 0.0)
    print(json.dumps({"rows": len(rows), "stop_labels": teach.count(0), "best": best, "at_zero": at_zero}))
    return 0


def choose_offset(table: list[dict], key: str, stop_labels: int) -> tuple[dict, list[str]]:
    """The table row with the best ``key`` (ties: the offset nearest zero), and sentences saying
    why that choice is weak: the best lies on the edge of the offsets tried (the optimum may be
    beyond it), or it rests on few held-out STOP labels."""
    best = max(table, key=lambda r: (r[key], -abs(r["stop_bias"])))
    warnings = []
    edges = {table[0]["stop_bias"]: "lowest", table[-1]["stop_bias"]: "highest"}
    if best["stop_bias"] in edges and len(table) > 1:
        lo, hi = table[0]["stop_bias"], table[-1]["stop_bias"]
        wider = f"{lo - 2:g} {hi:g}" if edges[best["stop_bias"]] == "lowest" else f"{lo:g} {hi + 2:g}"
        warnings.append(f"the best STOP offset ({best['stop_bias']:g}) is the {edges[best['stop_bias']]} value tried, "
                        f"so a better one may lie beyond it; calibrate again with --offsets {wider}.")
    if stop_labels < FEW_STOP_LABELS:
        warnings.append(f"the offset rests on {stop_labels} held-out STOP labels (fewer than {FEW_STOP_LABELS}), so a "
                        "few rows move it; hold out more train episodes (--holdout-from / --holdout-to).")
    return best, warnings


def add_parser(sub) -> None:
    """The ``calibrate`` sub-command's options."""
    from agents.cog_ga.prompts import STOP_LINES

    k = sub.add_parser("calibrate")
    k.add_argument("--data", nargs="+", required=True)
    k.add_argument("--work", required=True)
    k.add_argument("--holdout-from", type=int, required=True)
    k.add_argument("--holdout-to", type=int, required=True)
    k.add_argument("--layers", type=int, default=4)
    k.add_argument("--section-dropout", type=float, default=0.15)
    k.add_argument("--shuffle", type=float, default=0.25)
    k.add_argument("--seed", type=int, default=0)
    k.add_argument("--threads", type=int, default=1)
    k.add_argument("--criterion", choices=("f1", "episode"), default="f1",
                   help="f1: STOP's per-step F1; episode: the share of held-out episodes whose first predicted "
                        "STOP falls where the teacher stops")
    k.add_argument("--offsets", type=float, nargs=2, default=(-2.0, 6.0), metavar=("LOW", "HIGH"),
                   help="STOP offsets tried, LOW to HIGH in steps of 0.25")
    k.add_argument("--stop-line", choices=STOP_LINES, default="place", help="as the training run's")
    _add_stop_within(k)
    k.add_argument("--cache", default=None,
                   help="a training run's cache folder: read the held-out rows' states from it (pass the same "
                        "--data, --section-dropout and --shuffle as that run) instead of caching them again")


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
