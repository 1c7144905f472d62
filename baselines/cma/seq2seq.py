"""Seq2Seq-like features (after VLN-CE's Seq2Seq baseline): the CMA's parts without attention.

The instruction is a bidirectional GRU over word embeddings summarised by its mean; the
panorama is the same per-view RGB and depth CNNs, pooled by a mean over the 12 views; both are
concatenated with the history MLP and fused by one linear layer. No attention between the
instruction and the views. The candidates get the view feature toward their heading, as in
:class:`~baselines.cma.extractor.CMAExtractor`, and the output has the same flat layout, so the
candidate head, BC/DAgger loop, checkpoints and agent are shared (``vlnce-train-cma --model seq2seq``).
"""

from __future__ import annotations

import gymnasium as gym
import torch
from torch import nn

from baselines.cma.extractor import CMAExtractor


class Seq2SeqExtractor(CMAExtractor):
    """Instruction GRU + per-view CNN, no cross attention (same arguments as CMAExtractor)."""

    MODEL = "seq2seq"

    def __init__(
        self,
        observation_space: gym.spaces.Dict,
        hidden: int = 96,
        embed: int = 32,
        view_dim: int = 64,
        embedding_init: str = "random",
    ) -> None:
        """Build the shared parts, then replace the attention state and fusion by one MLP."""
        super().__init__(observation_space, hidden, embed, view_dim, embedding_init)
        self.state = nn.Identity()
        self.fuse = nn.Sequential(nn.Linear(3 * hidden, hidden), nn.ReLU())

    def forward(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """Flat features: K candidate vectors, the fused vector, the action mask."""
        ids = obs["instruction"].long()
        keep = (ids != 0).unsqueeze(-1).float()
        words, _ = self.text_rnn(self.embedding(ids))
        text = (words * keep).sum(1) / keep.sum(1).clamp(min=1.0)
        views = self._views(obs["rgb"], obs["depth"])
        hist = self.history_mlp(obs["history"].float().flatten(1))
        fused = self.fuse(torch.cat([text, views.mean(1), hist], -1))
        cands = obs["candidates"].float()
        heading, dist = cands[..., 0], cands[..., 1]
        enc = torch.stack([torch.sin(heading), torch.cos(heading), dist / 3.0], -1)
        cand = self.cand_proj(torch.cat([self._toward(views, heading), enc], -1))
        return torch.cat([cand.flatten(1), fused, obs["action_mask"].float()], -1)
