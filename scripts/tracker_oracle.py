"""A diagnostic, never a result: Cog-GA with the instruction processing done by an oracle.

``ReferenceTrackerCogGA`` is the shipped ``cog-ga`` (the LLM picks every action, STOP included)
except for the two jobs of the instruction processor: the split is the dataset's own aligned
sub-instructions (``episode.info["sub_instructions"]``, generated episodes only) and the current
step is the one whose reference-path range (``episode.info["sub_paths"]``) the agent has not yet
passed, measured from the agent's pose on the reference path (privileged info). The gap between
it and ``cog-ga`` on the same episodes bounds what a better split and step tracker could give the
same planner. It reads the episode file and privileged info, so its figures are an upper bound
for analysis only, like the ``oracle`` agent's (``"tracking": "rules"`` in the kwargs: the oracle's
split with the processor's own completion rules, to tell the two apart)::

    python -m scripts.evaluate --agent scripts.tracker_oracle:ReferenceTrackerCogGA --llm embedded \\
        --agent-kwargs '{"cache": null, "split": "val_unseen"}' --split val_unseen --episodes 150 \\
        --resolution 64 --workers 2 --quiet --out runs/eval/val150_tracker_oracle
"""

from __future__ import annotations

import re

import numpy as np

from agents.cog_ga.agent import CogGAAgent


def _words(text: str) -> str:
    return " ".join(re.findall(r"[a-z0-9]+", text.lower()))


def step_map(aligned: list[str], subs: list[str]) -> list[int]:
    """For each aligned sub-instruction, the index of the processor step that holds its words
    (steps merge, e.g. a bare turn into the step after it; unmatched ones keep the last match)."""
    out, k = [], 0
    for text in aligned:
        words = _words(text)
        hit = next((j for j in range(k, len(subs)) if words and words in _words(subs[j])), None)
        k = hit if hit is not None else min(k + (1 if out else 0), len(subs) - 1)
        out.append(k)
    return out


def current_aligned(ranges: list[list[int]], progress: int) -> int:
    """The first aligned sub-instruction whose reference-path range ends beyond ``progress``."""
    return next((j for j, (_, end) in enumerate(ranges) if end > progress), len(ranges) - 1)


class ReferenceTrackerCogGA(CogGAAgent):
    """``cog-ga`` with the dataset's split and a reference-path step tracker (see the module)."""

    def __init__(self, split: str = "val_unseen", tracking: str = "reference", **kwargs) -> None:
        """``tracking="rules"`` keeps the processor's own completion rules (only the split is the oracle's)."""
        if tracking not in ("reference", "rules"):
            raise ValueError(f"tracking must be 'reference' or 'rules', got {tracking!r}.")
        super().__init__(**kwargs)
        from vlnce_gym.episodes.splits import EpisodeSource

        self._source = EpisodeSource(split, None, 0.18)
        self.privileged = True  # for the pose and the reference path; reflection stays as configured
        self._ranges: list[list[int]] = []
        self._map: list[int] = []
        self._path = np.zeros((0, 2))
        self._progress = 0
        if tracking == "reference":
            self.processor.is_complete = self._oracle_complete  # the processor lives as long as the agent

    def reset(self, obs: dict, info: dict | None = None) -> None:
        super().reset(obs, info)
        episode = self._source[int(info["episode_index"])]
        aligned = list(episode.info.get("sub_instructions") or [])
        if not aligned or "sub_paths" not in episode.info:
            raise ValueError(f"episode {episode.episode_id} has no aligned sub-instructions (a hand-written or "
                             "real-data split); the oracle tracker needs generated episodes.")
        self.processor.split(self._instruction, steps=aligned)
        self._ranges = episode.info["sub_paths"]
        self._map = step_map(aligned, [s.text for s in self.processor.subs])
        self._path = np.asarray(info["reference_path"], float)
        self._progress = 0

    def prepare(self, obs: dict, info: dict | None = None) -> dict:
        if info is not None and "agent_pose" in info:
            here = np.asarray(info["agent_pose"][:2])
            self._progress = max(self._progress, int(np.argmin(np.linalg.norm(self._path - here, axis=1))))
        return super().prepare(obs, info)

    def _oracle_complete(self, *_args) -> bool:
        return self.processor.i < self._map[current_aligned(self._ranges, self._progress)]
