"""CMAAgent: the trained CMA policy behind the Agent protocol, on raw env observations.

It resizes the views of any render resolution to the checkpoint's input size, tokenizes the Text
instruction itself (WordPiece, :func:`baselines.cma.obs.tokens`) and keeps its own history (:class:`~baselines.cma.obs.History`), so it needs
no wrapper: ``vlnce-eval --agent cma --checkpoint baselines/cma/checkpoints/cma.pt``.
"""

from __future__ import annotations

import numpy as np
import torch

from agents.base import AgentBase
from baselines.cma.bc import act
from baselines.cma.checkpoint import load_policy
from baselines.cma.obs import History, preprocess


class CMAAgent(AgentBase):
    """Cross-modal attention policy trained by DAgger (see docs/cma.md).

    Args:
        checkpoint: A ``.pt`` saved by ``vlnce-train-cma``; None = the shipped
            ``baselines/cma/checkpoints/cma.pt``.
        seed: Seeds sampling when ``deterministic`` is False.
        device: Torch device.
        deterministic: Take the argmax action (default) instead of sampling.
    """

    @staticmethod
    def weight_files(kwargs: dict) -> list:
        """The checkpoint these options load (for ``runner``'s resume check)."""
        from baselines.cma.checkpoint import checkpoint_path

        return [checkpoint_path(kwargs.get("checkpoint") or None)]

    def __init__(self, checkpoint: str | None = None, seed: int = 0, device: str = "cpu",
                 deterministic: bool = True) -> None:
        self.policy, self.meta = load_policy(checkpoint, device)
        self.size = int(self.policy.observation_space["rgb"].shape[-1])
        self.max_tokens = int(self.policy.observation_space["instruction"].shape[0])
        self.num_candidates = int(self.policy.features_extractor.num_candidates)
        self.deterministic = deterministic
        self.rng = np.random.default_rng(seed)
        torch.manual_seed(seed)
        self.history = History()

    def reset(self, obs: dict, info: dict) -> None:
        """Start an episode: clear the history."""
        k = np.asarray(obs["candidates"]).shape[0]
        if k != self.num_candidates:
            raise ValueError(f"this CMA checkpoint scores {self.num_candidates} candidates but the env "
                             f"offers {k}; make the env with num_candidates={self.num_candidates}.")
        self.history.reset()

    def act(self, obs: dict) -> int:
        """Masked argmax (or sample) of the policy on the preprocessed observation."""
        p = preprocess(obs, self.history.observation(), self.size, self.max_tokens)
        action = act(self.policy, p, self.deterministic, self.rng)
        if not obs["action_mask"][action]:  # cannot happen (masked logits); kept as a guard
            action = 0
        self.history.record(action, np.asarray(obs["candidates"]))
        return action
