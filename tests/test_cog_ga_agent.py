"""Cog-GA end to end on the real env (48 px views, scripted backend) and one step of the embedded LLM."""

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


def test_episode_trace_stats_and_map(env):
    agent = make_agent("cog-ga", FAST)
    rec = run_episode(env, agent, 0)
    trace = rec.pop("_trace")
    assert len(trace["steps"]) == rec["steps"]
    # one planning call per step that needed the model; none when the grounded lead was decisive
    assert rec["llm_calls"] == sum("llm" in s["scores"] for s in trace["steps"]) <= rec["steps"]
    first = trace["steps"][0]
    assert first["prompt"].startswith("Instruction: ") and first["options"][0].startswith("STOP")
    assert first["choice"] == first["action"]
    places = trace["cognitive_map"]["places"]
    assert [p["step"] for p in places] == list(range(len(places)))
    assert len(places) >= rec["steps"]  # a place per step (the last one after STOP is not added)
    json.dumps(trace)


def test_ablation_switches(env):
    obs, info = env.reset(options={"episode_index": 1})
    no_rat = make_agent("cog-ga", dict(FAST, rationalization=False))
    no_rat.reset(obs, info)
    no_rat.act(obs)
    step = no_rat.episode_trace()["steps"][0]
    assert step["rationalized"] == step["sub_instruction"]
    no_map = make_agent("cog-ga", dict(FAST, cognitive_map=False))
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
    agent = make_agent("cog-ga", {"llm": "embedded", "cache": str(tmp_path / "c.sqlite"), "memory": None,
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
