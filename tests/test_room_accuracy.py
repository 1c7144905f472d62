"""The room-accuracy diagnostic matches each description to the candidate at its stated distance."""

from __future__ import annotations

from scripts.room_accuracy import step_pairs


def test_descriptions_matched_by_distance_and_invalid_candidates_skipped():
    pose = [0.0, 0.0, 0.0]
    offered = [[3.0, 0.0], None, [0.0, -1.5]]
    descs = ["In Right (1.50 m), See: door, Is: kitchen", "In Front (3.00 m), See: nothing in particular, Is: unknown room"]
    assert step_pairs(pose, offered, descs) == [([0.0, -1.5], "kitchen"), ([3.0, 0.0], "unknown")]
    assert step_pairs(pose, [None], descs) == []
