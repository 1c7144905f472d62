"""scripts/benchmark_agents.py: repeated serial runs give one row of medians with each run shown."""

import json

from scripts import benchmark_agents


def test_median_row_takes_the_median_of_each_number_and_keeps_each_run():
    runs = [{"agent": "a", "episodes": 4, "seconds_per_step": s, "render_s": r}
            for s, r in ((0.9, 0.03), (0.7, 0.05), (0.8, 0.04))]
    row = benchmark_agents.median_row(runs)
    assert row["seconds_per_step"] == 0.8 and row["render_s"] == 0.04 and row["agent"] == "a"
    assert row["repeats"] == 3 and row["seconds_per_step_runs"] == [0.9, 0.7, 0.8]


def test_repeats_run_the_agent_that_many_times(tmp_path):
    out = tmp_path / "bench"
    rc = benchmark_agents.main(["--agents", "forward", "--episodes", "2", "--resolution", "32",
                                "--speedup-agent", "", "--repeats", "2", "--quiet", "--out", str(out)])
    assert rc == 0
    row = json.loads((out / "benchmark.json").read_text())["agents"][0]
    assert row["repeats"] == 2 and len(row["seconds_per_step_runs"]) == 2
    assert (out / "forward_w1").is_dir() and (out / "forward_w1_1").is_dir()
    shown = " / ".join(f"{v:.3f}" for v in row["seconds_per_step_runs"])
    assert f"({shown})" in (out / "benchmark.md").read_text()
