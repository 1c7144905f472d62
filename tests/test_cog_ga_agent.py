"""Cog-GA end to end on the real env (48 px views, scripted backend): the LLM planner (``cog-ga``)
whose answer is every action, the rules baseline (``cog-ga-rules``), the ablation switches, one
step of the embedded model."""

from __future__ import annotations

import json

import gymnasium as gym
import pytest

import vlnce_gym  # noqa: F401
from agents.base import make_agent
from agents.runner import evaluate, run_episode

pytestmark = pytest.mark.render
ENV = {"split": "val_seen", "sensor": {"width": 48, "height": 48}}
FAST = {"llm": "scripted", "embedder": "hash", "cache": None, "memory": None}


@pytest.fixture(scope="module")
def env():
    e = gym.make("VLNCE-Waypoint-v0", **ENV)
    yield e
    e.close()


def test_every_action_is_the_models_choice(env):
    agent = make_agent("cog-ga", FAST)
    rec = run_episode(env, agent, 0)
    trace = rec.pop("_trace")
    steps = trace["steps"]
    assert trace["planner"] == "model" and len(steps) == rec["steps"] == len(rec["actions"])
    assert rec["llm_calls"] == rec["steps"] and rec["unreadable_answers"] == 0  # one call per step
    for s, action, offered in zip(steps, rec["actions"], rec["offered"]):
        assert s["reason"] == "llm" and s["choice"] == s["action"] == action
        k = s["llm_choice"]  # the option the model picked is the action taken (0 = STOP)
        assert k == max(range(len(s["options"])), key=s["scores"]["llm"].__getitem__)
        assert (k == 0) == (action == 0) and s["options"][0].startswith("STOP: Is ")
        valid = [i + 1 for i, c in enumerate(offered) if c is not None]
        assert len(s["options"]) == 1 + len(valid) and (k == 0 or valid[k - 1] == action)
    assert "Which option do you choose next?" in steps[0]["prompt"]


def test_memory_values_are_computed_only_where_the_rules_decide(env, monkeypatch):
    from agents.cog_ga.memory import MemoryStream

    calls = []
    real = MemoryStream.option_values
    monkeypatch.setattr(MemoryStream, "option_values", lambda self, q, **kw: calls.append(len(q)) or real(self, q, **kw))
    kw = {**FAST, "memory": "default"}
    model = run_episode(env, make_agent("cog-ga", kw), 0)
    assert model["steps"] > 0 and calls == [] and any(s["memories"] for s in model["_trace"]["steps"])
    rules = run_episode(env, make_agent("cog-ga-rules", kw), 0)
    assert len(calls) == rules["steps"] and all(n > 0 for n in calls)


def test_rules_baseline_trace_stats_and_map(env):
    agent = make_agent("cog-ga-rules", FAST)
    rec = run_episode(env, agent, 0)
    trace = rec.pop("_trace")
    assert len(trace["steps"]) == rec["steps"] and trace["planner"] == "rules"
    # one planning call per step that needed the model; none when the grounded lead was decisive
    assert rec["llm_calls"] == sum("llm" in s["scores"] for s in trace["steps"]) <= rec["steps"]
    first = trace["steps"][0]
    assert first["prompt"].startswith("Instruction: ") and first["options"][0].startswith("STOP")
    assert first["choice"] == first["action"]
    places = trace["cognitive_map"]["places"]
    assert [p["step"] for p in places] == list(range(len(places)))
    assert len(places) >= rec["steps"]  # a place per step (the last one after STOP is not added)
    json.dumps(trace)


def _first_prompt(env, **kw) -> dict:
    obs, info = env.reset(options={"episode_index": 1})
    agent = make_agent("cog-ga", dict(FAST, **kw))
    agent.reset(obs, info)
    step = agent.prepare(obs)
    move = int(obs["action_mask"][1:].argmax()) + 1  # a move (not STOP), so there is a second step
    agent.commit(step, agent.decide(step), move)
    obs, *_ = env.step(move)
    agent.act(obs)  # the second step: the chains have something in them
    return agent.episode_trace()["steps"][-1]


def test_model_planner_ablations_change_the_prompt_as_stated(env):
    full = _first_prompt(env, memory="default")
    assert "History (Go, Is, See):\nGo " in full["prompt"] and "Seen before, not taken:" in full["prompt"]
    assert "Experience:" in full["prompt"] and "Here: Is " in full["prompt"]
    assert full["rationalized"] in full["prompt"]
    no_map = _first_prompt(env, memory="default", cognitive_map=False)
    assert "History" not in no_map["prompt"] and "Seen before" not in no_map["prompt"]
    assert "Experience:" in no_map["prompt"] and not any("(visited)" in o for o in no_map["options"])
    no_ref = _first_prompt(env, memory="default", reflection="off")
    assert "Experience:" not in no_ref["prompt"] and "History (Go, Is, See):" in no_ref["prompt"]
    no_rat = _first_prompt(env, memory="default", rationalization=False)
    assert no_rat["rationalized"] == no_rat["sub_instruction"]
    assert f"): {no_rat['sub_instruction']}\n" in no_rat["prompt"]


def test_stop_line_says_the_step_when_the_adapter_was_trained_so(env, tmp_path):
    """An adapter whose prompt.json says "stop_line": "step" gets 'STOP: step k of n, ...' (auto);
    the shipped adapter's own line ('room_named': 'STOP: Is X, ...' with a mark where the step names its room)
    is one the agent knows; the scripted backend gets the plain 'STOP: Is ...'; the option can be set by hand."""
    import re
    import shutil

    from agents.cog_ga.agent import CogGAAgent
    from agents.cog_ga.llm.embedded import ADAPTER_DIR, adapter_prompt

    assert adapter_prompt(ADAPTER_DIR) == {} or adapter_prompt(ADAPTER_DIR)["stop_line"] in ("place", "step", "room", "room_named")
    trained = tmp_path / "adapter"
    shutil.copytree(ADAPTER_DIR, trained)
    (trained / "prompt.json").write_text(json.dumps({"stop_line": "step"}))
    agent = CogGAAgent(llm="embedded", adapter=str(trained), embedder="hash", cache=None, memory=None)
    assert agent.stop_line == "step"
    assert CogGAAgent(**FAST).stop_line == "place"  # not the embedded model: the plain line
    step = _first_prompt(env, stop_line="step")
    assert re.match(r"STOP: (step \d of \d|last step), Is ", step["options"][0])
    assert _first_prompt(env)["options"][0].startswith("STOP: Is ")
    room = _first_prompt(env, stop_line="room")
    where = re.search(r"You should try to go (\w[\w ]*?)(?: with the \w+ floor)?\n", room["prompt"])
    here = re.match(r"STOP: Is ([\w ]+), ", room["options"][0]).group(1)
    assert where, "episode 1 names a room to reach"
    mark = "in the step's room, " if where.group(1) == here else f"not the step's {where.group(1)}, "
    assert room["options"][0].startswith(f"STOP: Is {here}, {mark}")
    named = _first_prompt(env, stop_line="room_named")["options"][0]  # the mark, or (an inherited room) none
    assert named in (room["options"][0], _first_prompt(env)["options"][0])
    with pytest.raises(ValueError, match="stop_line"):
        CogGAAgent(**FAST, stop_line="sometimes")


def test_candidate_line_with_distances(env, tmp_path):
    """'distance' lines say the waypoint's metres and put the step's target object, with its depth,
    first; an adapter whose prompt.json says so gets them (auto), the scripted backend the plain line."""
    import re
    import shutil

    from agents.cog_ga.agent import CogGAAgent
    from agents.cog_ga.describer import WaypointDescription
    from agents.cog_ga.llm.embedded import ADAPTER_DIR, adapter_prompt
    from agents.cog_ga.planner_llm import candidate_text

    d = WaypointDescription(0, 0.3, 2.14, "Left Front", ["red sofa", "tv", "lamp", "white coffee table"],
                            ["sofa", "tv", "lamp", "coffee table"], object_depth={"sofa": 1.0, "coffee table": 2.46})
    assert candidate_text(d, " (visited)") == "In Left Front, See red sofa, tv, lamp, Is unknown room (visited)"
    assert candidate_text(d, "", "coffee table", "distance") == \
        "In Left Front 2.1 m, See white coffee table 2.5 m, red sofa, tv, Is unknown room"
    assert candidate_text(d, "", "bed", "distance") == "In Left Front 2.1 m, See red sofa, tv, lamp, Is unknown room"
    with pytest.raises(ValueError, match="candidate line"):
        candidate_text(d, line="far")
    trained = tmp_path / "adapter"
    shutil.copytree(ADAPTER_DIR, trained)
    (trained / "prompt.json").write_text(json.dumps({"stop_line": "place", "candidate_line": "distance"}))
    assert CogGAAgent(llm="embedded", adapter=str(trained), embedder="hash", cache=None, memory=None).candidate_line == "distance"
    shipped = adapter_prompt(ADAPTER_DIR).get("candidate_line", "plain")  # as the shipped adapter was trained
    assert CogGAAgent(llm="embedded", embedder="hash", cache=None, memory=None).candidate_line == shipped
    assert CogGAAgent(**FAST).candidate_line == "plain"  # not the embedded model: the plain line
    far = _first_prompt(env, candidate_line="distance")
    assert all(re.match(r"In [A-Za-z ]+ \d+\.\d m, See ", o) for o in far["options"][1:])
    assert not any(re.match(r"In [A-Za-z ]+ \d", o) for o in _first_prompt(env)["options"][1:])
    with pytest.raises(ValueError, match="candidate_line"):
        CogGAAgent(**FAST, candidate_line="sometimes")


def test_ablation_switches(env):
    obs, info = env.reset(options={"episode_index": 1})
    no_rat = make_agent("cog-ga-rules", dict(FAST, rationalization=False))
    no_rat.reset(obs, info)
    no_rat.act(obs)
    step = no_rat.episode_trace()["steps"][0]
    assert step["rationalized"] == step["sub_instruction"]
    no_map = make_agent("cog-ga-rules", dict(FAST, cognitive_map=False))
    no_map.reset(obs, info)
    no_map.act(obs)
    assert "History (your path so far):\n(not kept)" in no_map.episode_trace()["steps"][0]["prompt"]
    assert make_agent("cog-ga", dict(FAST, reflection="off")).memory is None
    with pytest.raises(ValueError, match="reflection must be"):
        make_agent("cog-ga", dict(FAST, reflection="sometimes"))


def test_online_reflection_writes_a_memory_file(tmp_path):
    out = tmp_path / "mem.json"
    summary = evaluate("cog-ga", tmp_path / "run", "train", 1, 1, {"sensor": {"width": 48, "height": 48}},
                       dict(FAST, reflection="online", memory_out=str(out)), progress=False)
    assert summary["failed"] == 0
    data = json.loads(out.read_text())
    assert data["memories"] and all(m["value"] in (1.0, -1.0) for m in data["memories"])
    rec = json.loads((tmp_path / "run" / "episodes.jsonl").read_text().splitlines()[0])
    assert rec["reflection"] == "online" and (tmp_path / "run" / rec["trace"]).exists()


def test_embedded_model_takes_a_step(env, tmp_path):
    obs, info = env.reset(options={"episode_index": 2})
    agent = make_agent("cog-ga-rules", {"llm": "embedded", "cache": str(tmp_path / "c.sqlite"), "memory": None,
                                        "weights": {"llm": 50.0}})  # so large the model is always asked
    agent.reset(obs, info)
    a = agent.act(obs)
    assert 0 <= a <= 5 and obs["action_mask"][a] == 1
    stats = agent.episode_stats()
    assert stats["llm_calls"] == 1 and stats["prompt_tokens"] > 20  # the plan (the split is by rules)
    assert "llm" in agent.episode_trace()["steps"][0]["scores"]


def test_embedded_shared_prefix_scores_match_the_plain_batch():
    from agents.cog_ga.llm.embedded import make_embedded

    llm = make_embedded()
    options = ["STOP, I have arrived", "Go to waypoint 1: In Left, See: fridge, stove, Is: kitchen",
               "Go to waypoint 2: In Right, See: bed, Is: bedroom"]
    plain, n1 = llm.option_logprobs("Walk into the kitchen.", options)
    shared, n2 = llm.option_logprobs_shared_prefix("Walk into the kitchen.", options)
    assert n1 == n2 and shared == pytest.approx(plain, abs=2e-3)


def test_ablation_script_variants_and_table(tmp_path):
    from scripts.cog_ga_ablation import VARIANTS, table

    built = {name: make_agent("cog-ga", dict(FAST, **kw)) for name, kw in VARIANTS.items()}
    assert built["(-) reflection"].memory is None and built["Cog-GA (full)"].memory is not None
    assert not built["(-) rationalization"].rationalization and not built["(-) cognitive map"].use_map
    text = table([("Cog-GA (full)", {"episodes": 2, "sr": 0.5, "osr": 1.0, "spl": 0.25, "llm_calls_per_step": 0.4}, 0.1)])
    assert "| Cog-GA (full) | 2 | 50.0 | 100.0 | 25.0 |" in text and text.rstrip().endswith("| 0.40 | 0.10 |")


def test_ablation_script_runs_a_variant_with_its_own_adapter():
    from scripts.cog_ga_ablation import variant_plan

    assert variant_plan("full,rationalization", '{"rationalization": "runs/rat/adapter"}') == [
        ("Cog-GA (full)", {}), ("(-) rationalization [own adapter]", {"rationalization": False, "adapter": "runs/rat/adapter"})]
    assert [name for name, _ in variant_plan("", "{}")] == list(VARIANTS_ORDER)
    with pytest.raises(ValueError, match="unknown variant 'memory'"):
        variant_plan("full,memory", "{}")


VARIANTS_ORDER = ("Cog-GA (full)", "(-) reflection", "(-) rationalization", "(-) cognitive map")


def test_an_adapter_trained_ablated_refuses_the_full_prompt(tmp_path):
    """An adapter whose prompt.json says it was trained without a component only runs with it off."""
    import shutil

    from agents.cog_ga.agent import CogGAAgent
    from agents.cog_ga.llm.embedded import ADAPTER_DIR

    trained = tmp_path / "adapter"
    shutil.copytree(ADAPTER_DIR, trained)
    (trained / "prompt.json").write_text(json.dumps({"stop_line": "place", "ablate": "rationalization"}))
    with pytest.raises(ValueError, match="trained without rationalization"):
        CogGAAgent(llm="embedded", adapter=str(trained), embedder="hash", cache=None, memory=None)
    agent = CogGAAgent(llm="embedded", adapter=str(trained), embedder="hash", cache=None, memory=None, rationalization=False)
    assert not agent.rationalization


def test_warns_once_when_the_views_carry_no_semantics(env):
    """Views without semantics (here render=False: all void) get one warning per agent."""
    import warnings

    agent = make_agent("cog-ga-rules", FAST)
    bare = gym.make("VLNCE-Waypoint-v0", split="val_seen", render=False)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        for i in range(2):
            obs, info = bare.reset(options={"episode_index": i})
            agent.reset(obs, info)
        obs, info = env.reset(options={"episode_index": 0})
        fresh = make_agent("cog-ga-rules", FAST)
        fresh.reset(obs, info)  # rendered views carry semantics: no warning
    said = [w for w in caught if "semantic views are all void" in str(w.message)]
    assert len(said) == 1
    bare.close()


def test_ablation_script_pairs_each_variant_with_the_full_agent(tmp_path):
    """Two variants on the same two episodes: the table names both, and the paired section pairs
    the variant with the full agent's run on those episodes."""
    from scripts.cog_ga_ablation import main

    out = tmp_path / "ablation"
    assert main(["--agent", "cog-ga-rules", "--llm", "scripted", "--split", "val_unseen", "--episodes", "2",
                 "--resolution", "16", "--variants", "full,reflection", "--no-rules", "--no-random", "--quiet",
                 "--agent-kwargs", '{"cache": null, "embedder": "hash"}', "--out", str(out)]) == 0
    text = (out / "ablation.md").read_text()
    assert "Paired with the full agent:" in text and "split val_unseen" in text
    assert f"| {out / 'reflection'} - {out / 'Cog-GA_full'} | 2 |" in text
