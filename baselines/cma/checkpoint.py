"""Saving and loading CMA policies: one small ``.pt`` file with the config and the weights.

A checkpoint records the instruction tokenizer it was trained with (:data:`~baselines.cma.obs.TOKENIZER`,
WordPiece since format ``vlnce-cma-v2``); a file from the v1 word vocabulary is refused, because
its embedding rows mean other words.
"""

from __future__ import annotations

from pathlib import Path

import gymnasium as gym
import torch

from baselines.cma.obs import MAX_TOKENS, TOKENIZER, policy_space
from baselines.cma.policy import CMAPolicy
from vlnce_gym.checkpoints import load_weights

FORMAT = "vlnce-cma-v2"
OLD_FORMATS = {"vlnce-cma-v1": "the generator's v1 word vocabulary (102 words)"}
DEFAULT_CHECKPOINT = Path(__file__).resolve().parent / "checkpoints" / "cma.pt"


def _extractors() -> dict:
    from baselines.cma.extractor import CMAExtractor
    from baselines.cma.seq2seq import Seq2SeqExtractor

    return {c.MODEL: c for c in (CMAExtractor, Seq2SeqExtractor)}


def build_policy(size: int = 32, num_candidates: int = 5, num_views: int = 12, hidden: int = 96,
                 embed: int = 32, view_dim: int = 64, lr: float = 3e-4, model: str = "cma",
                 max_tokens: int = MAX_TOKENS, embedding_init: str = "random") -> CMAPolicy:
    """A fresh policy for views of ``size`` pixels and K = ``num_candidates``.

    Args:
        model: "cma" (cross-modal attention) or "seq2seq" (no attention, :mod:`baselines.cma.seq2seq`).
        max_tokens: Padded instruction length in WordPiece ids.
        embedding_init: Initial WordPiece embedding rows, "minilm" or "random"
            (:mod:`baselines.cma.embed_init`); recorded in the checkpoint.
    """
    extractors = _extractors()
    if model not in extractors:
        raise ValueError(f"unknown model {model!r}; choose one of {sorted(extractors)}.")
    space = policy_space(size, num_candidates, num_views, max_tokens)
    kwargs = {"features_extractor_class": extractors[model],
              "features_extractor_kwargs": {"hidden": hidden, "embed": embed, "view_dim": view_dim,
                                                    "embedding_init": embedding_init}}
    return CMAPolicy(space, gym.spaces.Discrete(num_candidates + 1), lambda _: lr, **kwargs)


def policy_config(policy: CMAPolicy) -> dict:
    """The keyword arguments of :func:`build_policy` that rebuild ``policy``."""
    ext = policy.features_extractor
    space = policy.observation_space
    return {"size": int(space["rgb"].shape[-1]), "num_candidates": ext.num_candidates,
            "num_views": ext.num_views, "hidden": ext.hidden, "embed": ext.embedding.embedding_dim,
            "view_dim": ext.rgb_cnn[-2].out_features, "model": ext.MODEL,
            "max_tokens": int(space["instruction"].shape[0]), "embedding_init": ext.embedding_init}


def save_policy(policy: CMAPolicy, path: str | Path, meta: dict | None = None) -> Path:
    """Write the policy (config + float32 weights + ``meta``) to ``path``; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    state = {k: v.detach().cpu() for k, v in policy.state_dict().items()}
    tmp = path.with_suffix(path.suffix + ".tmp")
    torch.save({"format": FORMAT, "tokenizer": TOKENIZER, "config": policy_config(policy),
                "state_dict": state, "meta": dict(meta or {})}, tmp)
    tmp.replace(path)  # atomic: an interrupted save never leaves a broken checkpoint
    return path


def safe_load(path: str | Path, device: str = "cpu") -> object:
    """``torch.load`` with ``weights_only=True`` (:func:`vlnce_gym.checkpoints.load_weights`).

    Raises:
        ValueError: The file holds other objects (a crafted or foreign pickle); nothing in it ran.
    """
    return load_weights(path, map_location=device)


def checkpoint_path(path: str | Path | None) -> Path:
    """The file a ``checkpoint`` option names (None: the shipped checkpoint)."""
    return Path(path) if path is not None else DEFAULT_CHECKPOINT


def load_policy(path: str | Path | None = None, device: str = "cpu") -> tuple[CMAPolicy, dict]:
    """Load a policy saved by :func:`save_policy` (default: the shipped checkpoint); returns (policy, meta)."""
    path = checkpoint_path(path)
    if not path.is_file():
        raise FileNotFoundError(f"CMA checkpoint {path} does not exist; train one with "
                                "`vlnce-train-cma` or pass checkpoint=None for the shipped one.")
    blob = safe_load(path, device)
    old = OLD_FORMATS.get(blob.get("format")) if isinstance(blob, dict) else None
    if old is not None:
        raise ValueError(f"{path} was trained on {old}, which the CMA no longer reads (it now uses "
                         f"WordPiece ids, {TOKENIZER}); retrain it with `vlnce-train-cma`.")
    if isinstance(blob, dict) and blob.get("format") == FORMAT and blob.get("tokenizer") != TOKENIZER:
        raise ValueError(f"{path} was trained with tokenizer {blob.get('tokenizer')!r}, not {TOKENIZER!r}; "
                         "retrain it with `vlnce-train-cma`.")
    if not isinstance(blob, dict) or blob.get("format") != FORMAT:
        raise ValueError(f"{path} is not a CMA checkpoint (format {FORMAT!r}); "
                         "save one with baselines.cma.checkpoint.save_policy.")
    config = dict(blob["config"])
    init = config.pop("embedding_init", "random")  # files saved before the option started randomly
    policy = build_policy(**config)  # the weights are overwritten: never read the MiniLM file here
    policy.features_extractor.embedding_init = init
    policy.load_state_dict(blob["state_dict"])
    policy.to(device).eval()
    return policy, blob.get("meta", {})
