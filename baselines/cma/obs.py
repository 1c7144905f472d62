"""The CMA policy's observation: raw env observations resized, tokenized and given a history.

The raw env hands out a Text instruction and full-resolution float depth, which SB3 rejects or
would be slow on. :func:`preprocess` turns one raw observation into the policy's flat ``Dict`` of
``Box`` arrays at the policy's own input size (so any render resolution works), and
:class:`History` supplies the memory: the agent's own past moves, dead-reckoned from the
candidates it chose (never from privileged pose). :class:`CMAObservation` applies both as a
Gymnasium wrapper for SB3 training; :class:`~baselines.cma.agent.CMAAgent` calls the same
functions on raw observations at evaluation time.
"""

from __future__ import annotations

import cv2
import gymnasium as gym
import numpy as np
from gymnasium import spaces

from vlnce_gym import tokenizer
from vlnce_gym.candidates import is_valid
from vlnce_gym.sensors.panorama import MAX_DEPTH

HISTORY_LEN = 8
"""Past moves kept in the history observation."""
HISTORY_DIM = 6
"""Per past move: sin/cos of its heading, its length / 3, the point's x/5, y/5 in the current frame, 1."""
MAX_TOKENS = tokenizer.MAX_INSTRUCTION_TOKENS
"""Padded instruction length in WordPiece ids, [CLS] and [SEP] included (the env's tokenizer's)."""
TOKENIZER = "wordpiece-minilm-uncased-30522"
"""Name of the instruction tokenizer, recorded in every checkpoint (:mod:`vlnce_gym.tokenizer`)."""
DISTANCE_SCALE = 3.0
"""Metres that map to 1.0 in the CMA's move and candidate features (obs history and extractor)."""


class History:
    """The agent's own trajectory memory, from the candidates it chose.

    Each move toward candidate (heading h, distance d) turns the agent by h and walks d, so the
    visited points are dead-reckoned in the agent's start frame; the observation expresses the
    last :data:`HISTORY_LEN` of them in the current frame (collisions that cut a move short are
    not seen, as a real agent would not see them without odometry).
    """

    def __init__(self, length: int = HISTORY_LEN) -> None:
        """Keep up to ``length`` past moves."""
        self.length = length
        self.reset()

    def reset(self) -> None:
        """Forget everything (start of an episode)."""
        self.moves: list[tuple[float, float]] = []
        self.points: list[np.ndarray] = []
        self.pose = np.zeros(3)

    def record(self, action: int, candidates: np.ndarray) -> None:
        """Note the action taken from an observation whose candidates were ``candidates``."""
        if action <= 0 or action > len(candidates) or not is_valid(candidates[action - 1]):
            return  # STOP or a refused (masked) action: the agent did not move
        heading, dist = float(candidates[action - 1, 0]), float(candidates[action - 1, 1])
        self.points.append(self.pose[:2].copy())
        yaw = self.pose[2] + heading
        self.pose = np.array([self.pose[0] + dist * np.cos(yaw), self.pose[1] + dist * np.sin(yaw), yaw])
        self.moves.append((heading, dist))

    def observation(self) -> np.ndarray:
        """(HISTORY_LEN, HISTORY_DIM) float32, most recent move first, zero rows when unused."""
        out = np.zeros((self.length, HISTORY_DIM), np.float32)
        x, y, yaw = self.pose
        c, s = np.cos(-yaw), np.sin(-yaw)
        for row, i in enumerate(range(len(self.moves) - 1, max(-1, len(self.moves) - 1 - self.length), -1)):
            heading, dist = self.moves[i]
            dx, dy = self.points[i][0] - x, self.points[i][1] - y
            out[row] = (np.sin(heading), np.cos(heading), dist / DISTANCE_SCALE,
                        (c * dx - s * dy) / 5.0, (s * dx + c * dy) / 5.0, 1.0)
        return out


def vocab_size() -> int:
    """Number of ids :func:`tokens` can return, padding included (30,522 WordPiece ids)."""
    return tokenizer.vocab_size()


def tokens(text: str, max_tokens: int = MAX_TOKENS) -> np.ndarray:
    """Padded WordPiece ids (int64) of an instruction: ``[CLS] pieces [SEP]``, 0 = padding.

    The one place the CMA (and any model sharing its loop) turns an instruction into ids; it is
    :func:`vlnce_gym.tokenizer.encode_instruction`, so no English word becomes unknown and the
    ids match the env's ``TokenizeInstruction`` wrapper.
    """
    return tokenizer.encode_instruction(text, max_tokens)


def _resize(views: np.ndarray, size: int) -> np.ndarray:
    """(V, H, W, C) -> (V, size, size, C), area-averaged (a no-op at the same size)."""
    if views.shape[1] == size and views.shape[2] == size:
        return views
    out = [cv2.resize(v, (size, size), interpolation=cv2.INTER_AREA) for v in views]
    return np.stack([o.reshape(size, size, -1) for o in out])


def preprocess(obs: dict, history: np.ndarray, size: int, max_tokens: int = MAX_TOKENS) -> dict:
    """One raw env observation -> the policy observation (see :func:`policy_space`)."""
    rgb = _resize(np.asarray(obs["rgb"]), size)
    if "depth" not in obs:
        raise KeyError("the CMA policy needs depth views; keep sensor depth=True in the env config.")
    depth = np.clip(np.asarray(obs["depth"], np.float32) / MAX_DEPTH, 0.0, 1.0)
    depth = _resize(depth, size)
    text = obs["instruction"]
    return {
        "rgb": np.ascontiguousarray(rgb.transpose(0, 3, 1, 2)),
        "depth": (depth.transpose(0, 3, 1, 2) * 255.0 + 0.5).astype(np.uint8),
        "candidates": np.asarray(obs["candidates"], np.float32).copy(),
        "action_mask": np.asarray(obs["action_mask"], np.int8).copy(),
        "instruction": tokens(text, max_tokens) if isinstance(text, str) else np.asarray(text, np.int64),
        "history": np.asarray(history, np.float32),
    }


def policy_space(size: int, num_candidates: int, num_views: int = 12,
                 max_tokens: int = MAX_TOKENS) -> spaces.Dict:
    """The policy's observation space (images channel-first uint8; 4-D, so SB3 never transposes them)."""
    k = num_candidates
    return spaces.Dict({
        "rgb": spaces.Box(0, 255, (num_views, 3, size, size), np.uint8),
        "depth": spaces.Box(0, 255, (num_views, 1, size, size), np.uint8),
        "candidates": spaces.Box(-np.pi, 10.0, (k, 3), np.float32),
        "action_mask": spaces.Box(0, 1, (k + 1,), np.int8),
        "instruction": spaces.Box(0, vocab_size() - 1, (max_tokens,), np.int64),
        "history": spaces.Box(-10.0, 10.0, (HISTORY_LEN, HISTORY_DIM), np.float32),
    })


class CMAObservation(gym.Wrapper):
    """Gives SB3 the policy observation (resized views, tokens, history) of a raw VLN-CE env."""

    def __init__(self, env: gym.Env, size: int = 32) -> None:
        """Wrap a ``VLNCE-Waypoint-v0`` env; ``size`` is the policy's view size in pixels."""
        super().__init__(env)
        self.size = size
        raw = env.observation_space
        self.observation_space = policy_space(size, raw["candidates"].shape[0], raw["rgb"].shape[0])
        self.history = History()
        self._last: dict | None = None

    def reset(self, **kwargs):
        """Reset the env and the history."""
        obs, info = self.env.reset(**kwargs)
        self.history.reset()
        self._last = obs
        return preprocess(obs, self.history.observation(), self.size), info

    def step(self, action):
        """Step, then record the move in the history."""
        action = int(np.asarray(action).reshape(()))
        prev = self._last
        obs, reward, terminated, truncated, info = self.env.step(action)
        if not info.get("invalid_action", False):
            self.history.record(action, prev["candidates"])
        self._last = obs
        return preprocess(obs, self.history.observation(), self.size), reward, terminated, truncated, info

    def action_masks(self) -> np.ndarray:
        """Valid actions (for sb3-contrib MaskablePPO; the CMA policy also masks by itself)."""
        return np.asarray(self._last["action_mask"], bool)
