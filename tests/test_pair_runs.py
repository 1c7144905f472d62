"""scripts/pair_runs.py: recorded runs paired episode by episode."""

from __future__ import annotations

import json
from pathlib import Path

from scripts import pair_runs


def make_run(folder: Path, split: str, successes: list[int], ids: list[int] | None = None) -> Path:
    folder.mkdir(parents=True)
    (folder / "run.json").write_text(json.dumps({"agent": "x", "split": split}))
    ids = ids or list(range(len(successes)))
    lines = [json.dumps({"episode_index": i, "episode_id": ids[i], "sr": float(s), "spl": 0.5 * s})
             for i, s in enumerate(successes)]
    lines.append(json.dumps({"episode_index": len(successes), "episode_id": 99, "error": "timeout"}))  # left out
    (folder / "episodes.jsonl").write_text("\n".join(lines) + "\n")
    return folder


def test_pairs_each_run_with_the_reference_on_common_episodes(tmp_path, capsys):
    ref = make_run(tmp_path / "full", "test@v3", [1, 1, 1, 0, 0, 1])
    var = make_run(tmp_path / "var", "test@v3", [0, 0, 1, 0, 1, 1])
    out = tmp_path / "pairs.md"
    assert pair_runs.main([str(ref), str(var), "--markdown", str(out)]) == 0
    table = capsys.readouterr().out
    assert table == out.read_text()
    assert f"| {ref} | 6 | 0.667 | 0.333 |" in table and f"| {var} | 6 | 0.500 | 0.250 |" in table
    assert f"| {var} - {ref} | 6 | -0.17 [" in table and "| 1 / 2, p=1.000 |" in table  # only var / only full
    assert pair_runs.main([str(ref), str(var), "--episodes", "0:2"]) == 0
    assert "| 0 / 2, p=0.500 |" in capsys.readouterr().out


def test_refuses_runs_of_other_splits_or_routes(tmp_path, capsys):
    ref = make_run(tmp_path / "full", "test@v3", [1, 0])
    assert pair_runs.main([str(ref), str(make_run(tmp_path / "val", "val_unseen", [1, 0]))]) == 2
    assert "ran split 'val_unseen' but the reference" in capsys.readouterr().err
    assert pair_runs.main([str(ref), str(make_run(tmp_path / "other", "test@v3", [1, 0], ids=[0, 7]))]) == 2
    assert "episode index 1 is route 7" in capsys.readouterr().err
    assert pair_runs.main([str(ref), str(tmp_path / "missing")]) == 2
    assert "holds no episodes.jsonl" in capsys.readouterr().err
    assert pair_runs.main([str(ref)]) == 2


def test_wordings_pairs_the_same_routes_in_other_words(tmp_path, capsys):
    ref = make_run(tmp_path / "v3", "test@v3", [1, 0, 1, 0])
    hand = make_run(tmp_path / "hand", "test_human", [1, 1, 1, 0])
    assert pair_runs.main([str(ref), str(hand)]) == 2
    assert "add --wordings" in capsys.readouterr().err
    assert pair_runs.main([str(ref), str(hand), "--wordings"]) == 0
    table = capsys.readouterr().out
    assert table.startswith("splits test@v3, test_human (the same routes, other words)")
    assert f"| {hand} - {ref} | 4 | +0.25 [" in table and "| 1 / 0, p=1.000 |" in table
    assert pair_runs.main([str(ref), str(make_run(tmp_path / "val", "val_unseen_human", [1, 0])), "--wordings"]) == 2
    assert "ran split 'val_unseen_human' but the reference" in capsys.readouterr().err
    assert pair_runs.main([str(ref), str(make_run(tmp_path / "moved", "test_human", [1, 0], ids=[0, 5])),
                           "--wordings"]) == 2
    assert "episode index 1 is route 5" in capsys.readouterr().err
