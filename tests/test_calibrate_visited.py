"""scripts.calibrate_visited on the real env (48 px, the scripted backend, which scores every option):
the spliced runs equal full runs of the same offsets, the choice follows SR, a finished run is read."""

from __future__ import annotations

import json

import pytest

from agents.runner.records import load_records
from scripts import calibrate_visited

pytestmark = pytest.mark.render
KWARGS = '{"cache": null, "embedder": "hash", "memory": null}'
COMMON = ["--split", "val_seen", "--start", "0", "--episodes", "4", "--llm", "scripted", "--agent-kwargs", KWARGS,
          "--resolution", "48", "--workers", "1", "--repeats", "1"]


def test_spliced_offsets_equal_full_runs_and_the_best_sr_is_chosen(tmp_path):
    out = tmp_path / "cal"
    assert calibrate_visited.main(COMMON + ["--offsets=0,-3", "--base=0", "--out", str(out)]) == 0
    res = json.loads((out / "calibration.json").read_text())
    rows = {r["offset"]: r for r in res["rows"]}
    assert set(rows) == {0.0, -3.0} and all(r["episodes"] == 4 for r in rows.values())
    assert rows[-3.0]["rerun"] >= 1 and rows[-3.0]["repeats_identical"] == 1  # the offset changes some choice
    best = max(rows.values(), key=lambda r: (r["sr"], r["spl"], -abs(r["offset"])))
    assert res["chosen"] == best["offset"] and "(chosen)" in (out / "calibration.md").read_text()
    # the spliced -3 run is the run every episode of which is played with -3
    full = tmp_path / "full"
    calibrate_visited.main(COMMON + ["--offsets=-3", "--base=-3", "--out", str(full)])
    spliced = load_records(calibrate_visited.run_dir(out, -3.0) / "cog-ga" / "episodes.jsonl")
    played = load_records(calibrate_visited.run_dir(full, -3.0) / "cog-ga" / "episodes.jsonl")
    assert {i: r["actions"] for i, r in spliced.items()} == {i: r["actions"] for i, r in played.items()}
    # finished runs are read, not re-run: the same table, the records untouched
    files = sorted(out.glob("off*/cog-ga/episodes.jsonl"))
    stamps = [f.stat().st_mtime_ns for f in files]
    assert calibrate_visited.main(COMMON + ["--offsets=0,-3", "--base=0", "--out", str(out)]) == 0
    assert json.loads((out / "calibration.json").read_text())["rows"] == res["rows"]
    assert len(files) == 2 and [f.stat().st_mtime_ns for f in files] == stamps


def test_the_range_must_not_be_empty(tmp_path):
    with pytest.raises(SystemExit):
        calibrate_visited.main(["--start", "5", "--episodes", "5", "--offsets=0", "--base=0", "--out", str(tmp_path)])
