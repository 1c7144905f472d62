"""Average planner adapters that share one start into one adapter (a "model soup"; no training).

The adapters must have the same LoRA layers, modules, rank and scaling (e.g. the shipped
adapter and candidates fine-tuned from it). The soup's weight change is the exact mean of theirs,
``mean_i(s * B_i @ A_i)``, written as one LoRA of rank ``n * r``: the ``A`` matrices stacked, the
``B`` matrices side by side and divided by ``n``, ``lora_alpha`` scaled with the rank so that
``alpha / r`` (peft's scaling) is unchanged. The score heads' weights and biases are averaged;
STOP's offset is not (calibrate the soup: ``train_planner calibrate``). One forward pass per step,
as any adapter: the embedded backend merges the LoRA into the base weights.

    python -m scripts.soup_adapters agents/cog_ga/data/planner_adapter CAND1 CAND2 --out runs/planner/soup/adapter
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from agents.cog_ga.llm.embedded import PROMPT_SETTINGS, SCORE_HEAD, adapter_prompt

ADAPTER = "adapter_model.safetensors"
CONFIG = "adapter_config.json"
#: the config fields every ingredient must share for the mean of their deltas to be one LoRA
SHARED_CONFIG = ("r", "lora_alpha", "target_modules", "layers_to_transform", "use_rslora", "use_dora", "rank_pattern",
                 "alpha_pattern")


def _same(values: list, what: str, folders: list[Path]) -> None:
    if any(v != values[0] for v in values[1:]):
        listed = ", ".join(f"{f}: {v!r}" for f, v in zip(folders, values))
        raise ValueError(f"the adapters differ in {what} ({listed}); only adapters trained with the same "
                         "LoRA settings (e.g. fine-tuned from one adapter) can be averaged.")


def soup(folders: list[Path]) -> tuple[dict, dict, dict]:
    """The averaged LoRA tensors, score head and config of ``folders`` (see the module docstring)."""
    import torch
    from safetensors.torch import load_file

    if len(folders) < 2:
        raise ValueError("give at least two adapter folders to average.")
    for folder in folders:
        missing = [name for name in (ADAPTER, SCORE_HEAD, CONFIG) if not (folder / name).exists()]
        if missing:
            raise ValueError(f"{folder} lacks {', '.join(missing)}: pass planner adapter folders "
                             "(as `train_planner train` writes them).")
    configs = [json.loads((f / CONFIG).read_text()) for f in folders]
    for key in SHARED_CONFIG:  # peft writes target_modules as a list in set order
        _same([sorted(v) if isinstance(v := c.get(key), list) else v for c in configs], key, folders)
    _same([adapter_prompt(f) for f in folders], PROMPT_SETTINGS + " (how the prompt was rendered in training)", folders)
    weights = [load_file(str(f / ADAPTER)) for f in folders]
    _same([sorted(w) for w in weights], "their LoRA modules", folders)
    n = len(folders)
    out = {}
    for key in weights[0]:
        if ".lora_A." in key:
            out[key] = torch.cat([w[key] for w in weights], dim=0).contiguous()
        elif ".lora_B." in key:
            out[key] = (torch.cat([w[key] for w in weights], dim=1) / n).contiguous()
        else:
            raise ValueError(f"{folders[0] / ADAPTER} holds {key!r}, neither a lora_A nor a lora_B matrix; "
                             "only plain LoRA adapters can be averaged.")
    heads = [load_file(str(f / SCORE_HEAD)) for f in folders]
    head = {k: sum(h[k] for h in heads) / n for k in ("weight", "bias")}
    config = dict(configs[0], r=configs[0]["r"] * n, lora_alpha=configs[0]["lora_alpha"] * n)
    return out, head, config


def main(argv: list[str] | None = None) -> int:
    """Write the soup of the given adapter folders to ``--out``."""
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("adapters", nargs="+", help="planner adapter folders (LoRA weights, score head, config)")
    p.add_argument("--out", required=True, help="folder for the averaged adapter")
    p.add_argument("--half", action="store_true",
                   help="store the LoRA factors as float16 (half the size; the model still computes in float32)")
    args = p.parse_args(argv)
    folders = [Path(a) for a in args.adapters]
    try:
        weights, head, config = soup(folders)
    except ValueError as e:
        print(f"soup_adapters: {e}", file=sys.stderr)
        return 2
    from safetensors.torch import save_file

    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    if args.half:
        import torch

        weights = {k: v.to(torch.float16) for k, v in weights.items()}
    save_file(weights, str(out / ADAPTER))
    save_file(head, str(out / SCORE_HEAD))
    (out / CONFIG).write_text(json.dumps(config, indent=2) + "\n")
    if (folders[0] / PROMPT_SETTINGS).exists():
        (out / PROMPT_SETTINGS).write_text((folders[0] / PROMPT_SETTINGS).read_text())
    (out / "soup.json").write_text(json.dumps({"ingredients": [str(f) for f in folders], "rank": config["r"]},
                                              indent=1) + "\n")
    print(json.dumps({"out": str(out), "ingredients": len(folders), "rank": config["r"],
                      "bytes": (out / ADAPTER).stat().st_size}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
