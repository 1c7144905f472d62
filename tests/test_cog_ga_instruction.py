"""Instruction processor: splitting (LLM + grounding check + rules), targets, rationalization, completion."""

from __future__ import annotations

from agents.cog_ga.describer import WaypointDescription
from agents.cog_ga.instruction import InstructionProcessor, parse_targets, rule_split
from agents.cog_ga.llm import make_llm

INS = ("Exit the living room and turn right into the kitchen. Walk past the red sofa, then go left into "
       "the bedroom with the blue floor. Stop next to the bed.")


def test_rule_split_at_motion_verbs():
    assert rule_split(INS) == ["Exit the living room", "turn right into the kitchen", "Walk past the red sofa",
                               "go left into the bedroom with the blue floor", "Stop next to the bed"]


def test_targets():
    s = parse_targets("Exit the living room")
    assert (s.leave, s.where) == ("living room", "")
    s = parse_targets("go left into the bedroom with the blue floor")
    assert (s.where, s.where_floor) == ("bedroom", "blue")
    s = parse_targets("Walk past the red sofa")
    assert (s.what, s.what_color) == ("sofa", "red")
    assert "You should try to find red sofa" in s.guidance()


def test_llm_split_used_when_grounded_else_rules():
    good = make_llm("scripted", responses=["1. Exit the living room\n2. Turn right into the kitchen\n"
                                           "3. Walk past the red sofa\n4. Go left into the bedroom with the blue floor\n"
                                           "5. Stop next to the bed"])
    p = InstructionProcessor(good)
    subs = p.split(INS)
    assert [s.text for s in subs][1] == "Turn right into the kitchen" and p.split_fallbacks == 0
    assert subs[0].where == "kitchen"  # 'exit X' aims at the next room
    assert subs[-1].is_last and subs[-1].what == "bed"
    for bad in ["1. Fly to the moon\n2. Dance",  # invented
                "1. Exit the living room\n2. Stop next to the bed",  # dropped steps
                "1. Exit the living room\n2. Turn right into the kitchen\n3. Turn right into the kitchen\n"
                "4. Walk past the red sofa\n5. Go left into the bedroom with the blue floor\n6. Stop next to the bed"]:
        p = InstructionProcessor(make_llm("scripted", responses=[bad]))
        assert len(p.split(INS)) == 5 and p.split_fallbacks == 1, bad
    rules = InstructionProcessor(make_llm("scripted", responses=["1. Fly"]), split_with_llm=False)
    rules.split(INS)
    assert rules.llm.stats.llm_calls == 0 and rules.split_fallbacks == 0


def _d(room, cats, direction="Left"):
    d = WaypointDescription(0, 1.0, 2.0, direction, list(cats), list(cats), {c: 2.0 for c in cats}, room)
    return d


def test_rationalization_rewrites_exit_steps():
    p = InstructionProcessor(None)
    p.split(INS)
    text = p.rationalize([_d("living room", ["sofa"])])
    assert text == "Find the door of the living room and look for the way to the kitchen."
    text = p.rationalize([_d("kitchen", ["fridge"], "Right")])
    assert text.startswith("Go right toward the kitchen")


def test_completion_advances():
    p = InstructionProcessor(None)
    p.split(INS)
    assert not p.is_complete("living room", [], {})
    assert p.is_complete("kitchen", [], {})  # left the living room
    p.advance()
    assert p.current.where == "kitchen"
    assert p.is_complete("kitchen", [], {"sofa": 9.0}) is True  # in the kitchen, no object asked
    while p.advance():
        pass
    assert p.current.is_last and not p.is_complete("bedroom", [], {"bed": 0.5})


def test_without_rationalization_exit_steps_name_no_room_to_reach():
    subs = InstructionProcessor(None, rationalization=False).split(INS)
    assert subs[0].leave == "living room" and subs[0].where == ""
    assert InstructionProcessor(None).split(INS)[0].where == "kitchen"


def test_given_steps_replace_the_split():
    p = InstructionProcessor(make_llm("scripted", responses=["1. Fly"]))
    subs = p.split(INS, steps=["Exit the living room.", "Walk past the red sofa.", "Stop next to the bed."])
    assert [s.text.rstrip(".") for s in subs] == ["Exit the living room", "Walk past the red sofa", "Stop next to the bed"]
    assert p.llm.stats.llm_calls == 0 and p.split_fallbacks == 0
    assert subs[-1].is_last and subs[-1].what == "bed"
    assert len(p.split(INS, steps=["", " "])) == 5  # nothing given: the clause rules, as without steps


def test_where_named_tells_a_room_the_step_names_from_an_inherited_one():
    """The last step 'Stop next to the bed' takes the bedroom from the step before it, and an
    'exit' step the kitchen from the step after it; only a step naming its room has ``where_named``."""
    subs = InstructionProcessor(None).split(INS)
    by_text = {s.text.rstrip("."): s for s in subs}
    assert subs[-1].where == "bedroom" and not subs[-1].where_named
    assert subs[0].where == "kitchen" and subs[0].leave == "living room" and not subs[0].where_named
    named = [s for s in subs if "bedroom" in s.text and s is not subs[-1]]
    assert named and all(s.where == "bedroom" and s.where_named for s in named), by_text
