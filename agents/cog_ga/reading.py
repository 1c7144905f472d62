"""Learned reading of an instruction: which object it ends at, which rooms it leaves, and the
object names it uses that the synonym list lacks, all fitted on train-split instructions.

The mention finder (:mod:`agents.cog_ga.mentions`) reads a room as one to *leave* when the words
before it are closer to "leave it" than to "enter it" in MiniLM space, and the processor takes the
last object named as the goal. Measured on val_unseen instructions, both fail on ordinary English:
"turn left into the kitchen" reads as leaving it ("left" is also the past of "leave"), "the canvas
in the bedroom with the tv" ends at the tv, and "wall hanging", "hotplate" or "lampstand" name
nothing. This module replaces those three readings by what the train split teaches
(``python -m scripts.fit_reading``; targets: a train episode's goal category and the rooms at the
start and end of each aligned sub-instruction, analysis fields agents never see at run time):

* ``leave``: logistic regression on the embedding of "<words before the room> it";
* ``goal``: logistic regression over every object mention of the instruction (the embeddings of the
  words before and after it, and where it sits: last step, last mention, a landmark of another);
  the best-scored mention is the last step's target;
* ``synonyms``: phrases of train instructions' last sentences that name no known object, kept when
  they go with one goal category in at least ``min_count`` episodes at ``min_precision``.

The weights hold for the embedder they were fitted with (``embedder``); with another (the hash
stand-in of the tests) the reader is not used.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from agents.cog_ga.mentions import CONTEXT_SKIP

READING = Path(__file__).parent / "data" / "reading.json"
GOAL_SCALARS = ("last_step", "second_last_step", "steps_from_end", "last_in_step", "first_in_step",
                "last_in_instruction", "reference", "stop_words", "step_stops", "object_follows",
                "object_precedes", "door", "bias")


def after_words(words: list[str], mention, following, n: int = 4) -> str:
    """Up to ``n`` content words between a mention and the next one, as "it <words>"."""
    end = following.start if following is not None else len(words)
    return " ".join(["it", *[w for w in words[mention.end:end] if w not in CONTEXT_SKIP][:n]])


@dataclass
class Reader:
    """The three learned readings (see the module docstring)."""

    embedder_name: str
    leave_weights: np.ndarray  # (dim + 1,): embedding, bias
    goal_weights: np.ndarray  # (2 * dim + len(GOAL_SCALARS),)
    synonyms: dict[str, str] = field(default_factory=dict)
    fitted_on: dict = field(default_factory=dict)

    @classmethod
    def load(cls, path: str | Path | None = None) -> Reader:
        file = Path(path) if path else READING
        try:
            data = json.loads(file.read_text())
            reader = cls(str(data["embedder"]), np.asarray(data["leave"], float), np.asarray(data["goal"], float),
                         {str(k): str(v) for k, v in data.get("synonyms", {}).items()}, dict(data.get("fitted_on", {})))
        except (OSError, KeyError, ValueError, TypeError) as err:
            raise ValueError(f"cannot read Cog-GA's instruction reader from {file} ({err}); fit it with "
                             "`python -m scripts.fit_reading`.") from None
        dim = reader.leave_weights.size - 1
        if reader.goal_weights.size != 2 * dim + len(GOAL_SCALARS):
            raise ValueError(f"the reader in {file} has goal weights of size {reader.goal_weights.size}, not "
                             f"{2 * dim + len(GOAL_SCALARS)} for {dim}-d embeddings; fit it again.")
        return reader

    def save(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps({
            "fitted_on": self.fitted_on, "embedder": self.embedder_name,
            "leave": np.round(self.leave_weights, 5).tolist(), "goal": np.round(self.goal_weights, 5).tolist(),
            "synonyms": dict(sorted(self.synonyms.items()))}, indent=0) + "\n")

    def fits(self, embedder) -> bool:
        """Whether the weights were fitted with this embedder."""
        return type(embedder).__name__ == self.embedder_name and \
            getattr(embedder, "dim", self.leave_weights.size - 1) == self.leave_weights.size - 1

    def leave_score(self, context_embedding: np.ndarray) -> float:
        """Log-odds that the room after these words is one to leave."""
        return float(self.leave_weights[:-1] @ context_embedding + self.leave_weights[-1])

    def goal_scores(self, x: np.ndarray) -> np.ndarray:
        """Log-odds that each row of :func:`goal_rows` is the instruction's goal object."""
        return x @ self.goal_weights


def goal_rows(steps: list[tuple[list[str], list, bool]], embed) -> tuple[np.ndarray, list]:
    """Features of every object mention of an instruction: ``steps`` are (words, mentions,
    the step asks to stop) in order; ``embed`` maps texts to normalised rows. Returns the rows and
    the mentions they describe."""
    items, texts = [], []
    objects_total = sum(1 for _, ms, _ in steps for m in ms if m.kind == "object")
    seen, n = 0, len(steps)
    for k, (words, mentions, stops) in enumerate(steps):
        objs = [m for m in mentions if m.kind == "object"]
        for j, m in enumerate(mentions):
            if m.kind != "object":
                continue
            seen += 1
            nxt = mentions[j + 1] if j + 1 < len(mentions) else None
            prv = mentions[j - 1] if j > 0 else None
            scalars = [k == n - 1, k == n - 2, 1.0 / (n - k), m is objs[-1], m is objs[0], seen == objects_total,
                       m.reference, m.stop, stops, nxt is not None and nxt.kind == "object" and nxt.start == m.end,
                       prv is not None and prv.kind == "object" and prv.end == m.start, m.name == "door", 1.0]
            items.append((m, np.asarray(scalars, float)))
            texts += [f"{m.context} it".strip(), after_words(words, m, nxt)]
    if not items:
        return np.zeros((0, 0)), []
    emb = embed(texts)
    rows = np.stack([np.concatenate([emb[2 * i], emb[2 * i + 1], s]) for i, (_, s) in enumerate(items)])
    return rows, [m for m, _ in items]


def reading_file(reading: str) -> Path | None:
    """The file an agent's ``reading`` option names: "learned" (the shipped file), a file, or
    "prototypes" (None: the mention finder's prototypes and the last object named)."""
    if reading == "prototypes":
        return None
    return READING if reading == "learned" else Path(reading)


def load_reader(reading: str) -> Reader | None:
    """The reader of :func:`reading_file` (None for "prototypes")."""
    file = reading_file(reading)
    return None if file is None else Reader.load(file)
