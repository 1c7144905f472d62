"""Cross-modal attention features extractor (CMA-like, after Krantz et al. 2020), waypoint version.

Instruction: WordPiece embedding (all 30,522 ids of :mod:`vlnce_gym.tokenizer`; initial rows from
MiniLM's word embeddings by PCA or random, :mod:`baselines.cma.embed_init`) + bidirectional GRU. Panorama: a small RGB CNN and a small depth CNN,
each shared across the 12 views, plus the view's direction. History: an MLP over the dead-reckoned
past moves (see :mod:`baselines.cma.obs`). Fusion: the state attends to the instruction, the
attended instruction attends to the views, and the visual context attends back to the
instruction. Each candidate gets the view feature toward its heading (interpolated between the two
nearest views) plus a heading/distance encoding.

The output is flat, as SB3 expects: ``[K candidate vectors | fused vector | action mask]``; the
policy's head (:mod:`baselines.cma.policy`) scores the candidates and STOP and applies the mask.
"""

from __future__ import annotations

import math

import gymnasium as gym
import torch
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor
from torch import nn

from baselines.cma.embed_init import INITS, minilm_rows
from baselines.cma.obs import DISTANCE_SCALE

EMBED_INIT_STD = 0.1
"""Initial scale of the WordPiece embedding rows. Most of the 30,522 pieces never occur in the
generated training instructions and keep their initial row, so a small start makes an unseen word
a near-zero input instead of a full-scale random one (nn.Embedding's default is N(0, 1))."""


def _cnn(in_channels: int, size: int, out_dim: int) -> nn.Sequential:
    """A small CNN for one view: stride-4 conv, stride-2 conv, linear."""
    s = size // 4
    s2 = (s + 1) // 2
    return nn.Sequential(
        nn.Conv2d(in_channels, 16, kernel_size=4, stride=4), nn.ReLU(),
        nn.Conv2d(16, 32, kernel_size=3, stride=2, padding=1), nn.ReLU(),
        nn.Flatten(), nn.Linear(32 * s2 * s2, out_dim), nn.ReLU(),
    )


def _attend(query: torch.Tensor, keys: torch.Tensor, pad: torch.Tensor | None = None) -> torch.Tensor:
    """Scaled dot-product attention of one query (B, D) over keys (B, N, D) -> (B, D)."""
    scores = torch.einsum("bd,bnd->bn", query, keys) / math.sqrt(keys.shape[-1])
    if pad is not None:
        scores = scores.masked_fill(pad, -1e4)
    return torch.einsum("bn,bnd->bd", torch.softmax(scores, dim=-1), keys)


class CMAExtractor(BaseFeaturesExtractor):
    """Features for the CMA policy from the :func:`baselines.cma.obs.policy_space` observation.

    Args:
        observation_space: The policy Dict space.
        hidden: Width of the fused representations.
        embed: Word embedding size.
        view_dim: Output size of each of the RGB and depth CNNs.
        embedding_init: Initial embedding rows: "minilm" (MiniLM's word embeddings on their top
            ``embed`` principal axes, std :data:`EMBED_INIT_STD`) or "random" (N(0, that std)).
    """

    MODEL = "cma"
    """Name recorded in checkpoints (``build_policy(model=...)``)."""

    def __init__(self, observation_space: gym.spaces.Dict, hidden: int = 96, embed: int = 32,
                 view_dim: int = 64, embedding_init: str = "random") -> None:
        if embedding_init not in INITS:
            raise ValueError(f"unknown embedding_init {embedding_init!r}; choose one of {list(INITS)}.")
        k = observation_space["candidates"].shape[0]
        self.num_candidates, self.hidden = k, hidden
        super().__init__(observation_space, features_dim=k * hidden + hidden + k + 1)
        views, _, size, _ = observation_space["rgb"].shape
        vocab = int(observation_space["instruction"].high.max()) + 1
        hist = observation_space["history"].shape
        self.num_views, self.embedding_init = views, embedding_init
        self.embedding = nn.Embedding(vocab, embed, padding_idx=0)
        with torch.no_grad():
            nn.init.normal_(self.embedding.weight, std=EMBED_INIT_STD)  # either way: same RNG use
            if embedding_init == "minilm":
                self.embedding.weight.copy_(torch.from_numpy(minilm_rows(vocab, embed, EMBED_INIT_STD)))
            self.embedding.weight[0].zero_()  # padding
        self.text_rnn = nn.GRU(embed, hidden // 2, batch_first=True, bidirectional=True)
        self.rgb_cnn = _cnn(3, size, view_dim)
        self.depth_cnn = _cnn(1, size, view_dim)
        self.view_proj = nn.Sequential(nn.Linear(2 * view_dim + 2, hidden), nn.ReLU())
        self.history_mlp = nn.Sequential(nn.Linear(hist[0] * hist[1], hidden), nn.ReLU())
        self.state = nn.Sequential(nn.Linear(2 * hidden, hidden), nn.ReLU(), nn.Linear(hidden, hidden))
        self.cand_proj = nn.Sequential(nn.Linear(hidden + 3, hidden), nn.ReLU())
        self.fuse = nn.Sequential(nn.Linear(4 * hidden, hidden), nn.ReLU())
        angles = torch.arange(views, dtype=torch.float32) * (2 * math.pi / views)
        self.register_buffer("view_dirs", torch.stack([torch.sin(angles), torch.cos(angles)], -1))

    def _views(self, rgb: torch.Tensor, depth: torch.Tensor) -> torch.Tensor:
        b, v = rgb.shape[:2]
        f_rgb = self.rgb_cnn(rgb.flatten(0, 1).float() / 255.0)
        f_depth = self.depth_cnn(depth.flatten(0, 1).float() / 255.0)
        feats = torch.cat([f_rgb, f_depth], -1).view(b, v, -1)
        dirs = self.view_dirs.unsqueeze(0).expand(b, -1, -1)
        return self.view_proj(torch.cat([feats, dirs], -1))  # (B, V, H)

    def _toward(self, views: torch.Tensor, heading: torch.Tensor) -> torch.Tensor:
        """View features toward each heading (B, K), linear between the two nearest views."""
        pos = torch.remainder(heading, 2 * math.pi) / (2 * math.pi / self.num_views)
        lo = torch.floor(pos).long() % self.num_views
        hi = (lo + 1) % self.num_views
        w = (pos - torch.floor(pos)).unsqueeze(-1)
        gather = lambda idx: torch.gather(views, 1, idx.unsqueeze(-1).expand(-1, -1, views.shape[-1]))  # noqa: E731
        return (1 - w) * gather(lo) + w * gather(hi)

    def forward(self, obs: dict[str, torch.Tensor]) -> torch.Tensor:
        """Flat features: K candidate vectors, the fused vector, the action mask."""
        ids = obs["instruction"].long()
        pad = ids == 0
        pad[:, 0] = False  # an empty instruction still has one (padding) token to attend to
        words, _ = self.text_rnn(self.embedding(ids))
        keep = (~pad).unsqueeze(-1).float()
        text_mean = (words * keep).sum(1) / keep.sum(1).clamp(min=1.0)
        views = self._views(obs["rgb"], obs["depth"])
        hist = self.history_mlp(obs["history"].float().flatten(1))
        state = self.state(torch.cat([hist, text_mean], -1))
        text_ctx = _attend(state, words, pad)           # state -> instruction
        vis_ctx = _attend(text_ctx, views)              # instruction -> panorama
        text_back = _attend(vis_ctx, words, pad)        # panorama -> instruction
        fused = self.fuse(torch.cat([state, text_ctx, vis_ctx, text_back], -1))
        cands = obs["candidates"].float()
        heading, dist = cands[..., 0], cands[..., 1]
        enc = torch.stack([torch.sin(heading), torch.cos(heading), dist / DISTANCE_SCALE], -1)
        cand = self.cand_proj(torch.cat([self._toward(views, heading), enc], -1))  # (B, K, H)
        return torch.cat([cand.flatten(1), fused, obs["action_mask"].float()], -1)
