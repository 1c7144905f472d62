"""Planner: prompt contents, STOP evidence, fused scoring, LLM mode with counted fallback."""

from __future__ import annotations

import numpy as np

from agents.cog_ga.describer import WaypointDescription
from agents.cog_ga.embeddings import HashEmbedder
from agents.cog_ga.instruction import parse_targets
from agents.cog_ga.llm import make_llm
from agents.cog_ga.planner import Planner


def _d(i, heading, room, cats, depth=3.0):
    return WaypointDescription(i, heading, 2.0, "Left" if heading > 0 else "Right", list(cats), list(cats),
                               {c: depth for c in cats}, room)


DESCS = [_d(0, 1.0, "bedroom", ["bed"]), _d(2, -1.0, "kitchen", ["fridge", "stove"])]


def test_prompt_has_every_part():
    p = Planner(make_llm("scripted"), HashEmbedder())
    sub = parse_targets("go into the kitchen")
    text = p.build_prompt("Go into the kitchen. Stop by the fridge.", sub, "Go Front, Is hallway, See rug",
                          "In Left, See: bed, Is: bedroom", ["When trying to go to the kitchen ..."], DESCS)
    for part in ("Current step: go into the kitchen", "You should try to go kitchen", "Go Front, Is hallway",
                 "Seen but not taken", "When trying", "3: In Right, See: fridge, stove, Is: kitchen"):
        assert part in text


def test_fused_goes_where_the_room_matches():
    p = Planner(make_llm("scripted"), HashEmbedder())
    d = p.decide("Go into the kitchen.", parse_targets("go into the kitchen"), DESCS, "hallway", {})
    assert d.action == 3 and d.reason.startswith("fused") and d.scores["where"][2] == 1.0


def test_stop_only_with_evidence_on_the_last_step():
    p = Planner(None, HashEmbedder(), stop_distance=1.8)
    last = parse_targets("stop next to the fridge")
    last.is_last = True
    assert p.decide("", last, DESCS, "kitchen", {"fridge": 3.0}).action != 0
    d = p.decide("", last, DESCS, "kitchen", {"fridge": 1.2})
    assert d.action == 0 and "fridge is 1.2 m" in d.reason
    not_last = parse_targets("stop next to the fridge")
    assert p.decide("", not_last, DESCS, "kitchen", {"fridge": 1.2}).action != 0
    assert p.decide("", not_last, DESCS, "kitchen", {}, force_stop=True).action == 0


def test_revisit_and_memory_terms_change_the_choice():
    p = Planner(None, HashEmbedder())
    sub = parse_targets("go into the kitchen")
    twins = [_d(0, 1.0, "kitchen", ["fridge"]), _d(1, -1.0, "kitchen", ["fridge"])]
    assert p.decide("", sub, twins, "hallway", {}, revisit=np.array([1.0, 0.0])).action == 2
    assert p.decide("", sub, twins, "hallway", {}, memory_values=np.array([-1.0, 1.0])).action == 2
    assert p.decide("", sub, twins, "hallway", {}, memory_values=np.array([1.0, -1.0])).action == 1


def test_llm_mode_uses_the_answer_and_counts_unreadable_ones():
    picks = make_llm("scripted", choices=[1])
    p = Planner(picks, HashEmbedder(), fusion="llm")
    d = p.decide("", parse_targets("go into the kitchen"), DESCS, "hallway", {})
    assert d.action == 1 and d.reason == "llm"  # the model said option 1 = the bedroom waypoint
    broken = make_llm("scripted", choices=[-1])
    p = Planner(broken, HashEmbedder(), fusion="llm")
    d = p.decide("", parse_targets("go into the kitchen"), DESCS, "hallway", {})
    assert p.fallbacks == 1 and d.reason.startswith("fallback") and d.action == 3


def test_skipping_the_llm_call_never_changes_the_decision():
    rng = np.random.default_rng(0)
    sub = parse_targets("go into the kitchen")
    skipped = 0
    for case in range(40):
        descs = [_d(i, float(rng.uniform(-3, 3)), str(rng.choice(["kitchen", "bedroom", "hallway"])),
                    list(rng.choice(["fridge", "bed", "door", "sofa"], 2, replace=False))) for i in range(4)]
        mem = rng.uniform(-1, 1, 4)
        fast = Planner(make_llm("scripted"), HashEmbedder())
        fast.w.llm = 0.5
        slow = Planner(make_llm("scripted"), HashEmbedder())
        slow.w.llm = 0.5
        slow._llm_cannot_change = lambda *a: False  # always ask the model
        a = fast.decide("", sub, descs, "hallway", {}, memory_values=mem)
        b = slow.decide("", sub, descs, "hallway", {}, memory_values=mem)
        assert a.action == b.action
        skipped += fast.llm.stats.llm_calls == 0
    assert 0 < skipped < 40  # some decisions needed the model, some did not
