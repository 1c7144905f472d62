"""The oracle step tracker (a diagnostic): aligned sub-instructions onto the processor's steps,
and the current one from the agent's progress along the reference path."""

from __future__ import annotations

from scripts.tracker_oracle import current_aligned, step_map


def test_step_map_follows_merged_steps():
    aligned = ["Make a steep left.", "Continue straight into the big living room.", "Stop with the tv left of you."]
    merged = ["Make a steep left. and continue straight into the big living room.", "Stop with the tv left of you."]
    assert step_map(aligned, merged) == [0, 0, 1]
    assert step_map(aligned, aligned) == [0, 1, 2]
    # a sentence the processor reworded is placed after the last match, never before it
    assert step_map(["Go to the hall.", "Zzz.", "Stop by the bed."], ["Go to the hall.", "Stop by the bed."]) == [0, 1, 1]


def test_current_step_is_the_first_range_not_yet_passed():
    ranges = [[0, 4], [7, 16], [12, 25]]  # overlapping, as the writer's ranges are
    assert [current_aligned(ranges, r) for r in (0, 3, 4, 6, 15, 16, 24, 25)] == [0, 0, 1, 1, 1, 2, 2, 2]
