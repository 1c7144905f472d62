"""scripts/stop_analysis: how a run's episodes end, and what collected rows' teacher labels say."""

from __future__ import annotations

import json

from scripts import stop_analysis


def _record(i: int, sr: float, osr: float, actions: list[int]) -> dict:
    return {"episode_index": i, "sr": sr, "osr": osr, "actions": actions}


def test_run_tables_count_endings_and_stops_by_step_and_line(tmp_path, capsys):
    records = [_record(0, 1, 1, [1, 0]), _record(1, 0, 0, [0]), _record(2, 0, 1, [1, 2]), _record(3, 0, 0, [2, 0])]
    (tmp_path / "episodes.jsonl").write_text("".join(json.dumps(r) + "\n" for r in records))
    (tmp_path / "traces").mkdir()
    traces = {0: (1, "STOP: Is kitchen, the fridge 1.0 m away"), 1: (0, "STOP: Is hallway, no fridge in sight"),
              3: (1, "STOP: Is bedroom, bed 0.5 m")}
    for i, (sub, stop) in traces.items():
        trace = {"sub_instructions": ["a", "b"], "steps": [{"sub_index": sub, "options": [stop, "In Left"]}]}
        (tmp_path / "traces" / f"{i:05d}.json").write_text(json.dumps(trace))
    assert stop_analysis.main([str(tmp_path)]) == 0
    out = capsys.readouterr().out
    assert "| success | 1 | 0.250 |" in out and "| STOP, never near the goal | 2 | 0.500 |" in out
    assert "| no STOP, passed near the goal | 1 | 0.250 |" in out
    assert "| last | target in sight | 1 | 1 | 1.00 |" in out
    assert "| earlier | target not in sight | 1 | 0 | 0.00 |" in out and "| last | no target object | 1 | 0 | 0.00 |" in out


def test_row_tables_give_the_teachers_stop_rate_and_move_gaps(tmp_path, capsys):
    def row(step, stop, teacher, distances, policy):
        return {"step": step, "steps": 2, "options": [stop, "In Left", "In Right"], "teacher": teacher,
                "distances": distances, "policy": policy}

    rows = [row(2, "STOP: Is kitchen, the fridge 1.0 m away", 0, [0.5, 1.0, 2.0], 0),
            row(1, "STOP: Is hallway, no fridge in sight", 1, [5.0, 3.0, 3.1], 2),
            row(1, "STOP: Is hallway, no fridge in sight", 2, [5.0, 4.0, 2.0], 1)]
    path = tmp_path / "rows.jsonl"
    path.write_text("".join(json.dumps(r) + "\n" for r in rows))
    assert stop_analysis.main(["--rows", str(path)]) == 0
    out = capsys.readouterr().out
    assert "3 rows, teacher STOP in 1 (0 before the last sub-instruction)" in out
    assert "| last | target in sight | 1 | 1 | 1.000 |" in out and "| earlier | target not in sight | 2 | 0 | 0.000 |" in out
    # gaps 0.1 and 2.0 (median 1.05); one tie within 0.25 m; the policy never the teacher's, once near the best
    assert "2 move rows: runner-up a median 1.05 m" in out and "within 0.25 m in 0.500" in out
    assert "the teacher's in 0.000, within 0.25 m of the best in 0.500" in out
    assert stop_analysis.main(["--rows", str(tmp_path / "none.jsonl")]) == 2


def test_moves_back_to_an_earlier_place_are_counted_from_the_poses():
    """A -> B -> A comes back (A is before the place it left); A -> B -> C -> B comes back to B only
    when B is not the place just left; a move of 0.9 m from A's spot counts, 1.1 m does not."""
    there_and_back = {"poses": [[0, 0, 0], [2, 0, 0], [0.9, 0, 1]]}
    on_and_back = {"poses": [[0, 0, 0], [2, 0, 0], [4, 0, 0], [2, 0, 0]]}
    away = {"poses": [[0, 0, 0], [2, 0, 0], [1.1, 0, 0], [3.2, 0, 0]]}
    assert stop_analysis.returns(there_and_back) == (1, 2)
    assert stop_analysis.returns(on_and_back) == (1, 3)
    assert stop_analysis.returns(away) == (0, 3)
    assert stop_analysis.returns({"poses": [[0, 0, 0]]}) == (0, 0)
