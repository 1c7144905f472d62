"""scripts.offset_diff: which recorded episodes a visited offset would change, and the splice that
keeps the others' records for a resumed run."""

from __future__ import annotations

import json
from pathlib import Path

from scripts import offset_diff

STOP, SEEN, NEW = "STOP: Is hallway, nothing near", "In Left 2.0 m, See sofa, Is living room (visited)", "In Right 2.5 m, See bed, Is bedroom"


def _step(scores: list[float], offsets: list[float] | None = None) -> dict:
    recorded = {"llm": scores} | ({"visited_offset": offsets} if offsets else {})
    return {"reason": "llm", "options": [STOP, SEEN, NEW], "scores": recorded,
            "llm_choice": max(range(3), key=scores.__getitem__)}


def _run(folder: Path, episodes: dict[int, list[dict]]) -> Path:
    (folder / "traces").mkdir(parents=True)
    with open(folder / "episodes.jsonl", "w") as f:
        for i, steps in episodes.items():
            trace = f"traces/{i:05d}.json"
            (folder / trace).write_text(json.dumps({"steps": steps}))
            f.write(json.dumps({"episode_index": i, "actions": [s["llm_choice"] for s in steps], "trace": trace}) + "\n")
    return folder


def test_only_episodes_whose_choice_flips_are_listed(tmp_path):
    run = _run(tmp_path / "run", {
        0: [_step([-3.0, -0.5, -1.0])],                       # visited leads by 0.5: flips at -1
        1: [_step([-3.0, -0.5, -2.5]), _step([-3.0, -2.0, -0.2])],  # leads by 2, then unvisited wins: kept
        2: [_step([-2.0, -1.1, -1.0], [0.0, -1.0, 0.0])],   # recorded at -1: raw lead 0.9, so 0 flips it back
        3: [{"reason": "fallback: LLM answer unreadable", "options": [STOP, SEEN, NEW], "scores": {}, "llm_choice": None}],
    })
    assert offset_diff.changed_episodes(run, -1.0) == [0]
    assert offset_diff.changed_episodes(run, 0.0) == [2]
    assert offset_diff.changed_episodes(run, -3.0) == [0, 1]


def test_a_stop_offset_flips_stop_against_the_recorded_one(tmp_path):
    stopped = _step([-0.2, -0.5, -1.0], [0.0, 0.0, 0.0])
    stopped["scores"]["stop_offset"] = 1.0  # recorded with +1 on STOP: the raw STOP score is -1.2
    run = _run(tmp_path / "run", {0: [_step([-3.0, -0.5, -1.0])], 1: [stopped]})
    assert offset_diff.changed_episodes(run, 0.0, stop=2.75) == [0]  # STOP -0.25 now leads
    assert offset_diff.changed_episodes(run, 0.0, stop=0.0) == [1]   # without it episode 1 moves
    assert offset_diff.changed_episodes(run, 0.0, stop=1.0) == []


def test_splice_keeps_unchanged_records_but_the_repeats_and_verify_compares_them(tmp_path, capsys):
    run = _run(tmp_path / "run", {i: [_step([-3.0, -0.5 if i == 0 else -2.5, -1.0])] for i in range(4)})
    diff, target = tmp_path / "diff.json", tmp_path / "new"
    assert offset_diff.main([str(run), "--visited-offset", "-1", "--out", str(diff), "--repeats", "1",
                             "--splice", str(run), str(target)]) == 0
    data = json.loads(diff.read_text())
    assert data["changed"] == [0] and data["repeats"] == [1]
    kept = [json.loads(line)["episode_index"] for line in (target / "episodes.jsonl").read_text().splitlines()]
    assert kept == [2, 3] and (target / "traces" / "00002.json").is_file()
    with open(target / "episodes.jsonl", "a") as f:  # the resumed run plays the repeat differently
        f.write(json.dumps({"episode_index": 1, "actions": [1]}) + "\n")
    assert offset_diff.main([str(run), "--visited-offset", "-1", "--out", str(diff), "--verify", str(run), str(target)]) == 1
    assert "0 of 1 repeated episodes took the same actions; differ: [1]" in capsys.readouterr().out
