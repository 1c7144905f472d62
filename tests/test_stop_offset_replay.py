"""scripts.stop_offset_replay: a larger STOP offset replayed on a recorded run's option scores."""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np

import vlnce_gym  # noqa: F401
from scripts import stop_offset_replay


def _run(tmp_path):
    """A recorded 2-step episode that never stopped: step 0 at the start, step 1 at the goal."""
    env = gym.make("VLNCE-Waypoint-v0", split="val_unseen", render=False)
    env.reset(options={"episode_index": 0})
    st = env.unwrapped.state
    start, goal = st.pose[:2], np.asarray(st.episode.goal_position[:2], float)
    assert st.start_geodesic > 3.0
    env.close()
    run = tmp_path / "cog-ga"
    (run / "traces").mkdir(parents=True)
    rec = {"episode_index": 0, "sr": 0.0, "spl": 0.0, "steps": 2, "actions": [1, 1],
           "poses": [[*start, 0.0], [*goal, 0.0], [*start, 0.0]]}
    (run / "episodes.jsonl").write_text(json.dumps(rec) + "\n")
    steps = [{"scores": {"llm": [-2.0, -1.0]}}, {"scores": {"llm": [-1.5, -1.0]}}]
    (run / "traces" / "00000.json").write_text(json.dumps({"steps": steps}))
    return run, float(np.linalg.norm(goal - start)), st.start_geodesic


def test_a_larger_offset_stops_at_the_first_step_it_wins(tmp_path):
    run, walked, geodesic = _run(tmp_path)
    rows = {r["delta"]: r for r in stop_offset_replay.replay(run, "val_unseen", [0.0, 0.6, 1.2])}
    assert (rows[0.0]["sr"], rows[0.0]["steps"]) == (0.0, 2)  # never stopped: the record as it is
    assert (rows[0.6]["sr"], rows[0.6]["steps"]) == (1.0, 2)  # stops at the goal, step 1
    assert abs(rows[0.6]["spl"] - geodesic / max(geodesic, walked)) < 1e-3
    assert (rows[1.2]["sr"], rows[1.2]["steps"]) == (0.0, 1)  # stops at once, at the start


def test_the_test_split_and_a_run_without_traces_are_refused(tmp_path, capsys):
    assert stop_offset_replay.main([str(tmp_path), "--split", "test"]) == 2
    assert "headline only" in capsys.readouterr().err
    assert stop_offset_replay.main([str(tmp_path), "--split", "val_unseen"]) == 2
    assert "no traces/ folder" in capsys.readouterr().err


def test_two_runs_pair_each_at_its_own_offset(tmp_path):
    run, _, _ = _run(tmp_path / "a")
    other, _, _ = _run(tmp_path / "b")
    same = stop_offset_replay.paired(run, 0.6, other, 0.6, "val_unseen")
    assert same["episodes"] == 1 and same["sr"] == [1.0, 1.0] and same["sr_diff"][0] == 0.0
    assert same["mcnemar"] == {"only_run": 0, "only_against": 0, "p": 1.0}
    apart = stop_offset_replay.paired(run, 0.6, other, 1.2, "val_unseen")  # the other stops at the start
    assert apart["sr"] == [1.0, 0.0] and apart["sr_diff"][0] == 1.0 and apart["mcnemar"]["only_run"] == 1
    assert stop_offset_replay.main([str(run), "--split", "val_unseen", "--deltas", "0.5,1",
                                    "--against", str(other)]) == 2


def test_runs_of_other_episodes_are_refused_with_a_sentence(tmp_path, capsys):
    run, _, _ = _run(tmp_path / "a")
    other, _, _ = _run(tmp_path / "b")
    rec = json.loads((other / "episodes.jsonl").read_text())
    (other / "episodes.jsonl").write_text(json.dumps(dict(rec, episode_index=1)) + "\n")
    (other / "traces" / "00000.json").rename(other / "traces" / "00001.json")
    assert stop_offset_replay.main([str(run), "--split", "val_unseen", "--deltas", "0.5", "--against", str(other)]) == 2
    assert "share no episode" in capsys.readouterr().err


def test_an_episode_range_reads_only_those_episodes(tmp_path, capsys):
    run, _, _ = _run(tmp_path)
    rec = json.loads((run / "episodes.jsonl").read_text())
    far = dict(rec, episode_index=5)  # STOP never wins at 0.6: the record's own failure stands
    (run / "episodes.jsonl").write_text(json.dumps(rec) + "\n" + json.dumps(far) + "\n")
    steps = [{"scores": {"llm": [-9.0, -1.0]}}, {"scores": {"llm": [-9.0, -1.0]}}]
    (run / "traces" / "00005.json").write_text(json.dumps({"steps": steps}))
    both = stop_offset_replay.replay(run, "val_unseen", [0.6])[0]
    late = stop_offset_replay.replay(run, "val_unseen", [0.6], episodes=range(1, 10))[0]
    assert (both["episodes"], both["sr"]) == (2, 0.5)
    assert (late["episodes"], late["sr"]) == (1, 0.0)
    assert stop_offset_replay.main([str(run), "--split", "val_unseen", "--deltas", "0.6", "--episodes", "150"]) == 2
    assert "FROM:TO" in capsys.readouterr().err
    assert stop_offset_replay.main([str(run), "--split", "val_unseen", "--deltas", "0.6", "--episodes", "50:60"]) == 2
    assert "no episode in 50:60" in capsys.readouterr().err
