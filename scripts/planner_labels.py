"""Training targets of the planner adapter from a collected row's privileged distances
(``train_planner train --tau`` and ``--stop-within``): soft targets over moves and success-aware
STOP labels."""

from __future__ import annotations

import numpy as np


def progress_target(row: dict, order: list[int], tau: float) -> list[float] | None:
    """A soft target over the options (in ``order``) crediting every move as good as the teacher's.

    Where the teacher moves to the candidate nearest the goal, each move option k gets weight
    ``exp(-(d_k - d_best) / tau)`` (d = the goal's geodesic after it; STOP 0), normalised: two
    candidates ending equally near the goal are equally right, which a one-hot label on the
    teacher's pick calls a mistake. None (use the teacher's one-hot label) where the row has no
    distances, the teacher stops, or it explores out of a dead end (not the nearest candidate).
    """
    dist = row.get("distances")
    teacher = int(row["teacher"])
    if not dist or teacher == 0 or tau <= 0:
        return None
    best = min((d for d in dist[1:] if d is not None), default=None)
    if best is None or dist[teacher] is None or dist[teacher] > best + 1e-6:
        return None
    w = [0.0 if i == 0 or dist[i] is None else float(np.exp(-(dist[i] - best) / tau)) for i in range(len(dist))]
    w = [w[i] for i in order]
    total = sum(w)
    return [x / total for x in w]


def success_label(row: dict, within: float) -> dict:
    """The row with the teacher's STOP line moved out to ``within`` metres of the goal.

    The env's teacher stops only within 1.0 m of the goal (``ORACLE_STOP_DISTANCE``) and keeps
    moving between 1 and 3 m, where a STOP already succeeds (``success_distance`` 3.0 m): a student
    imitating it learns to walk through the goal region. With ``within`` > 0, a row collected with
    distances whose goal geodesic where the agent stands (``distances[0]``) is below ``within`` is
    labelled STOP. Rows without distances, and ``within`` 0, keep the teacher's label.
    """
    dist = row.get("distances")
    if within <= 0 or not dist or dist[0] is None or dist[0] >= within or int(row["teacher"]) == 0:
        return row
    return dict(row, teacher=0)
