"""scripts.calibrate_offset on the real env (48 px, the scripted backend, which scores every option):
the spliced runs equal full runs of the same offsets, the choice follows SR, a finished run is read."""

from __future__ import annotations

import json

import pytest

from agents.runner.records import load_records
from scripts import calibrate_offset

pytestmark = pytest.mark.render
KWARGS = '{"cache": null, "embedder": "hash", "memory": null}'
COMMON = ["--split", "val_seen", "--start", "0", "--episodes", "4", "--llm", "scripted", "--agent-kwargs", KWARGS,
          "--resolution", "48", "--workers", "1", "--repeats", "1"]


@pytest.mark.parametrize("kind,other", [("visited", -3.0), ("stop", 3.0)])
def test_spliced_offsets_equal_full_runs_and_the_best_sr_is_chosen(tmp_path, kind, other):
    common = COMMON + ["--kind", kind]
    out = tmp_path / "cal"
    assert calibrate_offset.main(common + [f"--offsets=0,{other}", "--base=0", "--out", str(out)]) == 0
    res = json.loads((out / "calibration.json").read_text())
    rows = {r["offset"]: r for r in res["rows"]}
    assert set(rows) == {0.0, other} and all(r["episodes"] == 4 for r in rows.values())
    assert rows[other]["rerun"] >= 1 and rows[other]["repeats_identical"] == 1  # the offset changes some choice
    run = json.loads((calibrate_offset.run_dir(out, kind, other) / "cog-ga" / "run.json").read_text())
    assert run["agent_kwargs"][f"{kind}_offset"] == other
    best = max(rows.values(), key=lambda r: (r["sr"], r["spl"], -abs(r["offset"])))
    assert res["chosen"] == best["offset"] and "(chosen)" in (out / "calibration.md").read_text()
    # the spliced run is the run every episode of which is played with that offset
    full = tmp_path / "full"
    calibrate_offset.main(common + [f"--offsets={other}", f"--base={other}", "--out", str(full)])
    spliced = load_records(calibrate_offset.run_dir(out, kind, other) / "cog-ga" / "episodes.jsonl")
    played = load_records(calibrate_offset.run_dir(full, kind, other) / "cog-ga" / "episodes.jsonl")
    assert {i: r["actions"] for i, r in spliced.items()} == {i: r["actions"] for i, r in played.items()}
    # finished runs are read, not re-run: the same table, the records untouched
    files = sorted(out.glob(f"{kind}*/cog-ga/episodes.jsonl"))
    stamps = [f.stat().st_mtime_ns for f in files]
    assert calibrate_offset.main(common + [f"--offsets=0,{other}", "--base=0", "--out", str(out)]) == 0
    assert json.loads((out / "calibration.json").read_text())["rows"] == res["rows"]
    assert len(files) == 2 and [f.stat().st_mtime_ns for f in files] == stamps


def test_the_range_must_not_be_empty(tmp_path):
    with pytest.raises(SystemExit):
        calibrate_offset.main(["--kind", "stop", "--start", "5", "--episodes", "5", "--offsets=0", "--base=0", "--out", str(tmp_path)])
