"""The planner adapter's training script: prompts rendered as the agent renders them, a resumable
LoRA run, refusal of privileged labels off the train split, and the shipped adapter loading offline."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from agents.cog_ga import prompts
from scripts import train_planner

ROW = {"episode_index": 0, "t": 0, "instruction": "Walk into the kitchen and stop by the fridge.",
       "sub_text": "Go left toward the kitchen.", "sub_raw": "Walk into the kitchen", "guidance": "You should try to go kitchen",
       "step": 1, "steps": 2, "is_last": False, "here": "Here: Is hallway, See rug 1.0 m",
       "history": "Go Front, Is hallway, See rug", "observations": "In Right, See bed, Is bedroom",
       "memories": ["When trying to go to the kitchen, choosing 'STOP' led me off the right path (optimal distance 2.0 m)."],
       "options": ["STOP", "In Left, See fridge, Is kitchen", "In Right, See bed, Is bedroom (visited)"], "teacher": 1}


def test_render_matches_the_agent_prompt_and_drops_sections():
    prompt, options, teacher = train_planner.render(ROW)
    assert teacher == 1 and prompt == prompts.planner_prompt(ROW["instruction"], ROW["sub_text"], ROW["guidance"], 1, 2, False,
                                            ROW["here"], ROW["history"], ROW["observations"], ROW["memories"])
    assert options == ROW["options"]
    import numpy as np

    dropped, opts, _ = train_planner.render(ROW, np.random.default_rng(0), dropout=1.0)
    assert "History" not in dropped and "Experience" not in dropped and "Seen before" not in dropped
    assert ROW["sub_raw"] in dropped and not any("(visited)" in o for o in opts)


def test_ablate_leaves_its_component_out_of_every_rendering():
    import numpy as np

    def full(history=ROW["history"], observations=ROW["observations"], memories=ROW["memories"], sub=ROW["sub_text"]):
        return prompts.planner_prompt(ROW["instruction"], sub, ROW["guidance"], 1, 2, False, ROW["here"],
                                      history, observations, memories)

    prompt, opts, _ = train_planner.render(ROW, ablate="cognitive_map")
    assert prompt == full(history=None, observations=None) and not any("(visited)" in o for o in opts)
    assert train_planner.render(ROW, ablate="reflection")[0] == full(memories=None)
    assert train_planner.render(ROW, ablate="rationalization")[0] == full(sub=ROW["sub_raw"])
    for seed in range(30):  # with dropout, the other sections are drawn as without the ablation
        plain = train_planner.render(ROW, np.random.default_rng(seed), dropout=0.5)[0]
        ablated = train_planner.render(ROW, np.random.default_rng(seed), dropout=0.5, ablate="reflection")[0]
        assert "Experience" not in ablated and ("History" in plain) == ("History" in ablated)
        assert (ROW["sub_raw"] in plain) == (ROW["sub_raw"] in ablated)
    with pytest.raises(ValueError, match="ablate must be one of"):
        train_planner.render(ROW, ablate="memory")


def test_stop_line_with_the_step():
    from agents.cog_ga.prompts import stop_with_step

    row = dict(ROW, options=["STOP: Is hallway, no fridge in sight"] + ROW["options"][1:])
    _, options, _ = train_planner.render(row, stop_line="step")
    assert options[0] == "STOP: step 1 of 2, Is hallway, no fridge in sight" and options[1:] == row["options"][1:]
    assert stop_with_step("STOP: Is kitchen, the fridge 1.0 m away", 2, 2) == "STOP: last step, Is kitchen, the fridge 1.0 m away"
    assert train_planner.render(row)[1][0] == row["options"][0]  # the plain line by default


def test_stop_line_with_the_steps_room():
    """'room': STOP says whether the agent stands in the room the step's guidance names (its floor
    phrase aside); a step without a room to reach, and a line already marked, stay as they are."""
    from agents.cog_ga.prompts import guidance, stop_with_room, where_of_guidance

    row = dict(ROW, options=["STOP: Is hallway, no fridge in sight"] + ROW["options"][1:],
               guidance=guidance("kitchen", "fridge"))
    _, options, _ = train_planner.render(row, stop_line="room")
    assert options[0] == "STOP: Is hallway, not the step's kitchen, no fridge in sight" and options[1:] == row["options"][1:]
    assert where_of_guidance(guidance("bedroom with the grey floor", "bed")) == "bedroom"
    assert where_of_guidance(guidance("", "bed")) == ""
    marked = stop_with_room("STOP: Is bedroom, the bed 1.2 m away", "bedroom")
    assert marked == "STOP: Is bedroom, in the step's room, the bed 1.2 m away"
    assert stop_with_room(marked, "bedroom") == marked
    assert stop_with_room(options[0], "kitchen") == options[0]
    assert stop_with_room("STOP: Is bedroom, the bed 1.2 m away", "") == "STOP: Is bedroom, the bed 1.2 m away"


def test_stop_line_room_named_marks_only_a_room_the_step_names():
    """'room_named': the mark only where the step's own words name the room ("Walk into the
    kitchen"); an inherited room ("stop by the plant" after the kitchen) gets the plain line, and
    a row collected with the marked line loses its mark."""
    from agents.cog_ga.prompts import guidance, stop_with_room

    row = dict(ROW, options=["STOP: Is hallway, no fridge in sight"] + ROW["options"][1:],
               guidance=guidance("kitchen", "fridge"))
    assert train_planner.render(row, stop_line="room_named")[1][0] == \
        "STOP: Is hallway, not the step's kitchen, no fridge in sight"
    inherited = dict(row, sub_raw="Stop by the potted plant")
    assert train_planner.render(inherited, stop_line="room_named")[1][0] == "STOP: Is hallway, no fridge in sight"
    assert train_planner.render(inherited, stop_line="room")[1][0] == \
        "STOP: Is hallway, not the step's kitchen, no fridge in sight"
    marked = dict(inherited, options=["STOP: Is hallway, not the step's living room, no fridge in sight"] + ROW["options"][1:])
    assert train_planner.render(marked, stop_line="room_named")[1][0] == "STOP: Is hallway, no fridge in sight"
    assert stop_with_room(marked["options"][0], "kitchen") == "STOP: Is hallway, not the step's kitchen, no fridge in sight"


def test_shuffle_moves_the_teacher_with_its_line():
    import numpy as np

    row = dict(ROW, options=ROW["options"] + ["In Rear, See sink, Is bathroom"])
    seen = set()
    for seed in range(20):
        _, opts, teacher = train_planner.render(row, np.random.default_rng(seed), shuffle=1.0)
        assert opts[0] == "STOP" and sorted(opts) == sorted(row["options"])
        assert opts[teacher] == row["options"][row["teacher"]]
        seen.add(teacher)
    assert len(seen) > 1


def test_progress_target_credits_moves_as_good_as_the_teachers():
    import numpy as np

    row = dict(ROW, options=ROW["options"] + ["In Rear, See sink, Is bathroom"], distances=[5.0, 3.0, 3.1, 6.0])
    target = train_planner.progress_target(row, [0, 1, 2, 3], tau=0.5)
    assert target[0] == 0 and abs(sum(target) - 1) < 1e-9
    assert target[1] > target[2] > target[3] and target[2] / target[1] == pytest.approx(np.exp(-0.2))
    assert train_planner.progress_target(row, [0, 2, 1, 3], tau=0.5)[2] == target[1]  # follows a shuffle
    assert train_planner.progress_target(row, [0, 1, 2, 3], tau=0) is None  # one-hot label
    assert train_planner.progress_target(dict(row, teacher=0), [0, 1, 2, 3], tau=0.5) is None  # STOP stays one-hot
    assert train_planner.progress_target(dict(row, teacher=3), [0, 1, 2, 3], tau=0.5) is None  # dead-end exploration
    assert train_planner.progress_target(ROW, [0, 1, 2], tau=0.5) is None  # rows collected without distances
    _, opts, teacher, order = train_planner.render(row, np.random.default_rng(3), shuffle=1.0, with_order=True)
    assert [row["options"][i] for i in order] == opts and order[teacher] == row["teacher"]


def test_success_label_moves_the_teachers_stop_line_out_to_the_given_distance():
    row = dict(ROW, options=ROW["options"] + ["In Rear, See sink, Is bathroom"], distances=[1.6, 0.9, 3.1, 6.0])
    assert train_planner.success_label(row, 2.0)["teacher"] == 0  # 1.6 m from the goal: STOP succeeds here
    assert train_planner.success_label(row, 1.5)["teacher"] == row["teacher"]  # farther than the line
    assert train_planner.success_label(row, 0.0) is row  # off: the teacher's own label
    assert train_planner.success_label(ROW, 2.0) is ROW  # a row collected without distances keeps its label
    assert row["teacher"] != 0  # the row itself is not changed


def test_cached_top_layers_give_the_full_models_answer_logits():
    """Training runs only the top layers over cached lower-layer states: same logits as the model."""
    import torch

    backend = train_planner._backend()
    prompt, options, _ = train_planner.render(ROW)
    ids, answers = backend.index_inputs(prompt, options)
    with torch.inference_mode():
        full = backend.model(input_ids=torch.tensor([ids])).logits[0, -1, answers]
        for top in (1, 4):
            states = train_planner.lower_states(backend.model, ids, top)
            assert states.shape == (len(ids), backend.model.config.hidden_size)
            assert torch.allclose(train_planner.top_logits(backend.model, states, answers, top), full, atol=0.02)


def test_collect_labels_train_steps_with_the_teacher(tmp_path):
    out = tmp_path / "rows.jsonl"
    args = ["collect", "--episodes", "1", "--beta", "1", "--resolution", "32", "--out", str(out), "--quiet",
            "--candidate-line", "distance"]
    assert train_planner.main(args) == 0
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert rows and all(0 <= r["teacher"] < len(r["options"]) and r["options"][0].startswith("STOP: Is ") for r in rows)
    assert rows[-1]["teacher"] == 0 and all(r["teacher"] > 0 for r in rows[:-1])  # the teacher drove: STOP last
    import re

    assert all(r["rooms"] == "learned" for r in rows)  # the describer's room inference, as the agent's default
    assert all(r["candidate_line"] == "distance" and all(re.match(r"In [A-Za-z ]+ \d+\.\d m, See ", o) for o in r["options"][1:])
               for r in rows)  # each move says how far its waypoint is
    for r in rows:  # the env's geodesic after each option: where a move gets nearer, the teacher's is the nearest
        dist = r["distances"]
        moves = [d for d in dist[1:] if d is not None]
        assert len(dist) == len(r["options"]) and dist[0] > 0 and moves
        if r["teacher"] > 0 and min(moves) < dist[0] - 0.1:
            assert dist[r["teacher"]] == min(moves)
    assert sum(r["teacher"] > 0 and min(d for d in r["distances"][1:] if d is not None) < r["distances"][0]
               for r in rows) >= len(rows) // 2
    assert train_planner.main(args) == 0
    assert len(out.read_text().splitlines()) == len(rows)  # resumed: the episode is not collected twice


def test_cache_parts_split_the_lower_layer_cache_between_processes(tmp_path, monkeypatch, capsys):
    data = tmp_path / "rows.jsonl"
    data.write_text("\n".join(json.dumps(dict(ROW, t=t)) for t in range(3)) + "\n")
    monkeypatch.setattr(train_planner, "CHUNK", 1)
    base = ["train", "--data", str(data), "--work", str(tmp_path / "w"), "--layers", "1"]
    assert train_planner.main(base + ["--cache-part", "0/2"]) == 0
    assert len(list((tmp_path / "w" / "cache").iterdir())) == 2  # chunks 0 and 2
    assert not (tmp_path / "w" / "adapter").exists()  # nothing trained
    assert train_planner.main(base + ["--cache-part", "1/2"]) == 0
    assert len(list((tmp_path / "w" / "cache").iterdir())) == 3
    with pytest.raises(SystemExit):
        train_planner.main(base + ["--cache-part", "2/2"])
    assert "I must be 0 to N-1" in capsys.readouterr().err


def test_training_refuses_rows_of_two_candidate_line_formats(tmp_path, capsys):
    data = tmp_path / "rows.jsonl"
    data.write_text(json.dumps(ROW) + "\n" + json.dumps(dict(ROW, t=1, candidate_line="distance")) + "\n")
    assert train_planner.main(["train", "--data", str(data), "--work", str(tmp_path / "w")]) == 2
    assert "mix candidate-line formats ['distance', 'plain']" in capsys.readouterr().err
    assert not (tmp_path / "w").exists()  # refused before anything was cached


def test_collect_refuses_validation_splits(capsys):
    assert train_planner.main(["collect", "--split", "val_unseen", "--out", "/tmp/never.jsonl"]) == 2
    assert "train" in capsys.readouterr().err
    assert train_planner.main(["collect", "--split", "val_unseen@v1", "--out", "/tmp/never.jsonl"]) == 2
    assert "not 'val_unseen@v1'" in capsys.readouterr().err  # another wording is still validation
    assert train_planner.main(["collect", "--split", "train@v9", "--out", "/tmp/never.jsonl"]) == 2
    assert "unknown generator version 'v9'" in capsys.readouterr().err


def test_collect_rows_carry_their_split_in_another_wording(tmp_path):
    out = tmp_path / "rows.jsonl"
    args = ["collect", "--split", "train@v1", "--episodes", "1", "--policy", "rules", "--beta", "1.0",
            "--resolution", "32", "--out", str(out), "--quiet"]
    assert train_planner.main(args) == 0
    rows = [json.loads(line) for line in out.read_text().splitlines()]
    assert rows and {r["split"] for r in rows} == {"train@v1"}
    import vlnce_gym  # noqa: F401  (the split's own text for episode 0)
    import gymnasium as gym

    env = gym.make("VLNCE-Waypoint-v0", split="train@v1", resolution=32)
    obs, _ = env.reset(options={"episode_index": 0})
    env.close()
    assert rows[0]["instruction"] == obs["instruction"]
    # resuming into the same file in another wording would skip its episodes by index: refused
    assert train_planner.main([a if a != "train@v1" else "train@v2" for a in args]) == 2
    assert train_planner.main(args) == 0  # the same split resumes (episode 0 is done)
    assert len(out.read_text().splitlines()) == len(rows)


@pytest.mark.slow
def test_calibration_says_when_its_offset_is_weak():
    from scripts.planner_calibrate import choose_offset

    def table(f1s):
        return [{"stop_bias": -1.0 + 0.25 * i, "f1": f} for i, f in enumerate(f1s)]

    best, warnings = choose_offset(table([0.2, 0.5, 0.5, 0.1, 0.0]), "f1", stop_labels=40)
    assert best["stop_bias"] == -0.5 and warnings == []  # a tie goes to the offset nearer zero
    best, warnings = choose_offset(table([0.6, 0.5, 0.4, 0.1, 0.0]), "f1", stop_labels=40)
    assert best["stop_bias"] == -1.0 and len(warnings) == 1
    assert "lowest value tried" in warnings[0] and "--offsets -3 0" in warnings[0]
    best, warnings = choose_offset(table([0.0, 0.1, 0.2, 0.3, 0.4]), "f1", stop_labels=12)
    assert best["stop_bias"] == 0.0 and "highest value tried" in warnings[0] and "--offsets -1 2" in warnings[0]
    assert "12 held-out STOP labels" in warnings[1]


@pytest.mark.parametrize("offsets", [("0.5", "6"), ("-2", "-0.5"), ("-1.1", "6")])
def test_calibrate_refuses_offsets_without_zero_or_off_the_grid(tmp_path, capsys, offsets):
    args = ["calibrate", "--data", str(tmp_path / "none.jsonl"), "--work", str(tmp_path), "--holdout-from", "0",
            "--holdout-to", "1", "--offsets", *offsets]
    assert train_planner.main(args) == 2
    assert "multiples of 0.25 from at most 0 to at least 0" in capsys.readouterr().err


def test_lora_training_runs_saves_safetensors_and_resumes(tmp_path, monkeypatch):
    data = tmp_path / "rows.jsonl"
    distances = [[0.5, 1.0, 1.2], [4.0, 3.0, 3.2], [4.0, 3.3, 3.0]]  # STOP one-hot, then two soft targets
    data.write_text("\n".join(json.dumps(dict(ROW, teacher=k, distances=distances[k])) for k in range(3)) + "\n")
    args = ["train", "--data", str(data), "--work", str(tmp_path / "w"), "--epochs", "1", "--layers", "1",
            "--rank", "2", "--accumulate", "2", "--save-every", "2", "--tau", "0.5", "--stop-line", "step"]
    assert train_planner.main(args) == 0
    adapter = tmp_path / "w" / "adapter"
    assert (adapter / "adapter_model.safetensors").exists() and (adapter / "adapter_config.json").exists()
    assert (adapter / "score_head.safetensors").exists()  # the default objective scores option lines
    assert json.loads((adapter / "prompt.json").read_text()) == {"stop_line": "step", "candidate_line": "plain"}  # read by the agent
    progress = json.loads((tmp_path / "w" / "progress.json").read_text())
    assert progress["seen"] == 3 and progress["tokens"] > 3 * 100
    before = (adapter / "adapter_model.safetensors").read_bytes()
    assert train_planner.main(args) == 0  # resumed: nothing left to do, the adapter is kept
    assert (adapter / "adapter_model.safetensors").read_bytes() == before
    two = [a if a != "1" or args[i - 1] != "--epochs" else "2" for i, a in enumerate(args)]
    assert train_planner.main(two) == 0  # a second epoch resumes the optimizer (score head included)
    assert json.loads((tmp_path / "w" / "progress.json").read_text())["seen"] == 6
    assert (adapter / "adapter_model.safetensors").read_bytes() != before
    ablated = [a if a != str(tmp_path / "w") else str(tmp_path / "r") for a in args] + ["--ablate", "reflection"]
    assert train_planner.main(ablated + ["--stop-at", "2"]) == 0  # stopped early, checkpointed
    assert json.loads((tmp_path / "r" / "progress.json").read_text())["seen"] == 2
    assert json.loads((tmp_path / "r" / "adapter" / "prompt.json").read_text())["ablate"] == "reflection"
    assert train_planner.main(ablated) == 0  # goes on to the end of the same schedule
    assert json.loads((tmp_path / "r" / "progress.json").read_text())["seen"] == 3
    cal = ["calibrate", "--data", str(data), "--work", str(tmp_path / "w"), "--holdout-from", "0", "--holdout-to", "1",
           "--stop-line", "step", "--layers", "1"]
    assert train_planner.main(cal) == 0  # STOP's offset chosen on those (train) rows, stored in the head
    from safetensors.torch import load_file

    head = load_file(str(adapter / "score_head.safetensors"))
    report = json.loads((tmp_path / "w" / "calibration.json").read_text())
    assert float(head["stop_bias"]) == report["best"]["stop_bias"] and report["rows"] == 3
    assert any(f"rests on {report['stop_labels']} held-out STOP labels" in w for w in report["warnings"])  # 3 rows
    assert train_planner.main(cal[:-4] + ["--holdout-from", "5", "--holdout-to", "6", "--layers", "1"]) == 2
    chunks = sorted((tmp_path / "w" / "cache").iterdir())
    again = tmp_path / "again"
    again.mkdir()
    (again / "adapter").symlink_to(adapter, target_is_directory=True)
    cached = ["calibrate", "--data", str(data), "--work", str(again), "--holdout-from", "0", "--holdout-to", "1",
              "--stop-line", "step", "--layers", "1", "--cache", str(tmp_path / "w" / "cache")]
    assert train_planner.main(cached) == 0  # the training run's states are read, nothing is cached again
    assert sorted((tmp_path / "w" / "cache").iterdir()) == chunks and not (again / "cache").exists()
    assert json.loads((again / "calibration.json").read_text())["rows"] == 3
    monkeypatch.setattr(train_planner, "SHIP_DIR", tmp_path / "ship")
    assert train_planner.main(["ship", "--work", str(tmp_path / "w"), "--stop-bias", "1.25"]) == 0
    shipped = load_file(str(tmp_path / "ship" / "score_head.safetensors"))
    assert float(shipped["stop_bias"]) == 1.25 and torch_equal(shipped["weight"], head["weight"])
    assert json.loads((tmp_path / "ship" / "prompt.json").read_text()) == {"stop_line": "step", "candidate_line": "plain"}
    import torch

    assert train_planner.main(["ship", "--work", str(tmp_path / "w"), "--half", "--out", str(tmp_path / "half")]) == 0
    full, half = (load_file(str(tmp_path / d / "adapter_model.safetensors")) for d in ("ship", "half"))
    assert full.keys() == half.keys() and all(half[k].dtype == torch.float16 for k in half)
    assert all(torch.allclose(half[k].float(), full[k].float(), atol=1e-3) for k in full)


def torch_equal(a, b) -> bool:
    return bool((a == b).all())


def test_shipped_adapter_loads_offline_and_changes_the_model():
    import torch
    from safetensors.torch import load_file

    from agents.cog_ga.llm.embedded import ADAPTER_DIR, make_embedded

    weights = ADAPTER_DIR / "adapter_model.safetensors"
    assert weights.stat().st_size < 20 * 2**20
    assert load_file(str(weights))  # plain tensors, no pickle
    tuned = make_embedded(adapter="default", choice_mode="planner")  # the agent's mode: the adapter's own
    base = make_embedded()
    assert tuned.name.startswith("embedded+planner_adapter@") and tuned.name.endswith(":score")
    assert load_file(str(ADAPTER_DIR / "score_head.safetensors"))["weight"].shape == (base.model.config.hidden_size,)
    name = next(n for n, _ in tuned.model.named_parameters() if "layers.29.self_attn.q_proj" in n)
    assert not torch.equal(dict(tuned.model.named_parameters())[name], dict(base.model.named_parameters())[name])
    prompt, options, _ = train_planner.render(ROW)
    c = tuned.choose(prompt, options)
    assert 0 <= c.index < 3 and len(c.scores) == 3
    assert sum(torch.tensor(c.scores).exp()) == pytest.approx(1.0, abs=1e-4)


def test_option_scoring_reads_each_line_end_and_matches_the_training_path():
    """Score mode: positions are each option line's last token; the backend's scores equal the
    training script's cached top-layer scores for the same head."""
    import torch

    from agents.cog_ga.llm.hf import HFBackend

    backend = train_planner._backend()
    prompt, options, _ = train_planner.render(ROW)
    ids, positions = backend.option_positions(prompt, options)
    assert len(positions) == len(options) and positions == sorted(positions) and positions[-1] < len(ids)
    for pos, option in zip(positions, options):
        assert option.endswith(backend.tokenizer.decode(ids[pos]).strip()[-3:])
    gen = torch.Generator().manual_seed(0)
    head = {"weight": torch.randn(backend.model.config.hidden_size, generator=gen) * 0.1, "bias": torch.tensor(0.3)}
    scorer = HFBackend(name="t", model=backend.model, tokenizer=backend.tokenizer, choice_mode="score", score_head=head)
    served, _ = scorer.option_head_scores(prompt, options)
    with torch.inference_mode():
        cached = train_planner.top_scores(backend.model, train_planner.lower_states(backend.model, ids, 2), positions, head, 2)
    assert torch.allclose(torch.log_softmax(cached, -1), torch.tensor(served), atol=0.02)
    choice = scorer.choose(prompt, options)
    assert choice.index == int(torch.tensor(served).argmax())


def test_option_scoring_reuses_the_shared_prefix_and_scores_as_a_full_pass():
    """A step's prompt shares the instruction with the last one: only the rest is computed, and the
    scores equal a fresh full pass's."""
    import torch

    from agents.cog_ga.llm.hf import HFBackend

    backend = train_planner._backend()
    head = {"weight": torch.randn(backend.model.config.hidden_size, generator=torch.Generator().manual_seed(1)) * 0.1,
            "bias": torch.tensor(0.0)}
    make = lambda reuse: HFBackend(name="t", model=backend.model, tokenizer=backend.tokenizer,  # noqa: E731
                                   choice_mode="score", score_head=head, kv_reuse=reuse)
    reusing, fresh = make(True), make(False)
    first, _ = train_planner.render(ROW)[:2]
    later = dict(ROW, history="Go Left, Is kitchen, See fridge", options=["STOP: Is kitchen, the fridge 0.8 m away",
                                                                          "In Right, See sink, Is kitchen"])
    prompt, options, _ = train_planner.render(later)
    reusing.option_head_scores(first, ROW["options"])
    ids, positions = reusing.option_positions(prompt, options)
    reused, _ = reusing.option_head_scores(prompt, options)
    cache, kept_ids = reusing._kv
    assert kept_ids == ids and cache.get_seq_length() == len(ids)
    assert torch.allclose(torch.tensor(reused), torch.tensor(fresh.option_head_scores(prompt, options)[0]), atol=1e-4)
    assert fresh._kv == (None, ())
    shared = next(i for i, (a, b) in enumerate(zip(reusing.option_positions(first, ROW["options"])[0], ids)) if a != b)
    assert 50 < shared < min(positions)  # the header and instruction were not computed again


def test_score_mode_without_a_head_is_refused():
    from agents.cog_ga.llm.hf import HFBackend

    with pytest.raises(ValueError, match="score head"):
        HFBackend(name="t", choice_mode="score")


def test_init_widens_a_narrower_adapter_to_the_same_model():
    """`train --layers N+2 --init <the shipped N-layer adapter>`: the N+2 top layers adapted, the
    model's output unchanged until training moves it; an adapter below the top layers is refused."""
    import torch

    shipped = Path(train_planner.SHIP_DIR)
    have = json.loads((shipped / "adapter_config.json").read_text())["layers_to_transform"]
    n, top = len(have), max(have) + 1
    ids = torch.tensor([list(range(100, 120))])
    narrow = train_planner.init_model(train_planner._backend().model, shipped, n)
    wide = train_planner.init_model(train_planner._backend().model, shipped, n + 2)
    assert wide.peft_config["default"].layers_to_transform == list(range(top - n - 2, top))
    assert any(f"layers.{top - n - 2}.self_attn.q_proj.lora_A" in name for name, _ in wide.named_parameters())
    assert narrow.training and wide.training  # both trainable; compared without LoRA dropout
    narrow.eval()
    wide.eval()
    with torch.no_grad():
        assert torch.allclose(narrow(ids).logits, wide(ids).logits, atol=1e-5)
        assert not torch.allclose(wide(ids).logits, _bare_logits(ids), atol=1e-3)  # the adapter is in it
    with pytest.raises(ValueError, match=f"pass --layers {n} or more"):
        train_planner.init_model(train_planner._backend().model, shipped, n - 2)


def _bare_logits(ids):
    import torch

    with torch.no_grad():
        return train_planner._backend().model.eval()(ids).logits
