"""A learned 'where' channel: P(room type | what the views show toward a candidate, or around the agent).

The describer's default room inference (:func:`~agents.cog_ga.describer.infer_room`) multiplies
P(object | room) over the visible objects with hand-set weights and an 'unknown' margin. This
module learns the mapping instead: a multinomial logistic regression from features the describer
already computes (which categories are seen before, around and beyond a candidate's end, doors,
how deep the view is) to the room type at the candidate's end (or at the agent), fitted on
train-split houses by ``python -m scripts.fit_room_model`` (targets: the train houses' room labels;
nothing of the generator is read at run time). The file it writes
(``agents/cog_ga/data/room_model.json``) holds the weights, the feature and room names and the
confidence below which the describer says "unknown".
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOM_MODEL = Path(__file__).parent / "data" / "room_model.json"
SCALARS = ("bias", "distance", "objects", "door_before", "door_beyond", "depth_median", "depth_far")


def feature_names(categories: tuple[str, ...]) -> list[str]:
    """The feature vector's names: per category 'before' and 'beyond' the end, then the scalars."""
    return [f"{c}:before" for c in categories] + [f"{c}:beyond" for c in categories] + list(SCALARS)


def features(found: list[tuple[float, str]], distance: float, depths: np.ndarray,
             categories: tuple[str, ...]) -> np.ndarray:
    """Features of one direction: ``found`` (nearest depth, category) of the objects in its window,
    ``distance`` to the candidate's end (0 for the agent's own place), ``depths`` the window's valid
    depth pixels."""
    index = {c: i for i, c in enumerate(categories)}
    n = len(categories)
    x = np.zeros(2 * n + len(SCALARS))
    for depth, name in found:
        if name not in index:
            continue
        if depth < distance - 0.75:
            x[index[name]] = 1.0
        elif depth < distance + 3.0:
            x[n + index[name]] = 1.0
    door = [d for d, name in found if name == "door"]
    depths = np.asarray(depths, float)
    x[2 * n:] = [1.0, distance / 3.0, len(found) / 5.0, float(any(d < distance for d in door)),
                 float(any(distance <= d < distance + 3.0 for d in door)),
                 float(np.median(depths)) / 6.0 if depths.size else 0.0,
                 float(np.mean(depths > distance + 3.0)) if depths.size else 0.0]
    return x


def candidate_input(x: np.ndarray, here: np.ndarray) -> np.ndarray:
    """The candidate classifier's input: the direction's features and those of the agent's place
    (a near candidate is likely in the agent's own room)."""
    return np.concatenate([x, here])


@dataclass
class RoomClassifier:
    """Softmax regression over room types, with the confidence for naming a room."""

    weights: np.ndarray  # (rooms, features)
    rooms: list[str]
    threshold: float

    def probabilities(self, x: np.ndarray) -> np.ndarray:
        z = self.weights @ x
        p = np.exp(z - z.max())
        return p / p.sum()

    def room(self, x: np.ndarray) -> tuple[str, dict[str, float]]:
        """The named room ('unknown' below the threshold) and every room's probability."""
        p = self.probabilities(x)
        best = int(p.argmax())
        return (self.rooms[best] if p[best] >= self.threshold else "unknown"), dict(zip(self.rooms, map(float, p)))

    def as_dict(self) -> dict:
        return {"rooms": self.rooms, "threshold": self.threshold, "weights": np.round(self.weights, 5).tolist()}


def fit(x: np.ndarray, y: np.ndarray, n_rooms: int, l2: float = 1e-3, steps: int = 300,
        free: int = len(SCALARS)) -> np.ndarray:
    """Softmax-regression weights (rooms, features) by L-BFGS on the mean cross-entropy + ``l2``
    (the last ``free`` features, the scalars, are not penalised)."""
    import torch

    xt, yt = torch.tensor(x, dtype=torch.float64), torch.tensor(y, dtype=torch.long)
    w = torch.zeros(n_rooms, x.shape[1], dtype=torch.float64, requires_grad=True)
    opt = torch.optim.LBFGS([w], max_iter=steps, line_search_fn="strong_wolfe")

    def closure():
        opt.zero_grad()
        loss = torch.nn.functional.cross_entropy(xt @ w.T, yt) + l2 * (w[:, :x.shape[1] - free] ** 2).sum()
        loss.backward()
        return loss

    opt.step(closure)
    return w.detach().numpy()


def choose_threshold(probs: np.ndarray, y: np.ndarray) -> float:
    """The confidence that maximizes (right - wrong) named rooms on held-out rows ('unknown' scores 0)."""
    best, top = probs.max(axis=1), probs.argmax(axis=1)
    grid = np.arange(0.2, 0.96, 0.05)
    score = [np.sum((best >= t) & (top == y)) - np.sum((best >= t) & (top != y)) for t in grid]
    return float(round(grid[int(np.argmax(score))], 2))


@dataclass
class RoomModel:
    """The two classifiers: around the agent (``names``) and toward a candidate (``names`` of the
    direction, then of the agent's place: :func:`candidate_input`)."""

    names: list[str]
    candidate: RoomClassifier
    here: RoomClassifier
    fitted_on: dict

    @classmethod
    def load(cls, path: str | Path | None = None) -> RoomModel:
        file = Path(path) if path else ROOM_MODEL
        try:
            data = json.loads(file.read_text())
            parts = {k: RoomClassifier(np.asarray(data[k]["weights"], float), list(data[k]["rooms"]),
                                       float(data[k]["threshold"])) for k in ("candidate", "here")}
            names = list(data["features"])
        except (OSError, KeyError, ValueError, TypeError) as err:
            raise ValueError(f"cannot read Cog-GA's room model from {file} ({err}); fit it with "
                             "`python -m scripts.fit_room_model --split train`.") from None
        for k, part in parts.items():
            width = len(names) * (2 if k == "candidate" else 1)
            if part.weights.shape != (len(part.rooms), width):
                raise ValueError(f"the room model in {file} has {k} weights of shape {part.weights.shape}, "
                                 f"not ({len(part.rooms)}, {width}); fit it again.")
        return cls(names, parts["candidate"], parts["here"], dict(data.get("fitted_on", {})))

    def save(self, path: str | Path) -> None:
        Path(path).write_text(json.dumps({"fitted_on": self.fitted_on, "features": self.names,
                                          "candidate": self.candidate.as_dict(), "here": self.here.as_dict()}) + "\n")
