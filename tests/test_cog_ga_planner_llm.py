"""The LLM planner of ``cog-ga``: the prompt's sections, the options, the answer taken as the action."""

from __future__ import annotations

import pytest

from agents.cog_ga import prompts
from agents.cog_ga.describer import WaypointDescription
from agents.cog_ga.embeddings import HashEmbedder
from agents.cog_ga.instruction import SubInstruction
from agents.cog_ga.llm import make_llm
from agents.cog_ga.planner import Planner
from agents.cog_ga.planner_llm import ModelPlanner, PlannerInputs, here_text, option_of_action, stop_text

DESCS = [WaypointDescription(0, 1.0, 2.0, "Left", ["red sofa", "tv"], ["sofa", "tv"], {"sofa": 2.0}, "living room"),
         WaypointDescription(3, -1.0, 3.0, "Right", ["white fridge"], ["fridge"], {"fridge": 3.0}, "kitchen")]


def _inputs(**kw) -> PlannerInputs:
    sub = SubInstruction("walk into the kitchen", where="kitchen", what="fridge", current="Go right toward the kitchen.")
    base = dict(instruction="Walk into the kitchen and stop by the fridge.", sub=sub, sub_text=sub.current, step=1,
                steps=2, descriptions=DESCS, here=here_text("hallway", {"rug": 1.25, "door": 0.5}),
                history="Go Front, Is hallway, See rug", observations="In Behind, See bed, Is bedroom",
                memories=["When trying to go to the kitchen, choosing 'STOP' led me off the right path (optimal distance 2.0 m)."],
                visited=[True, False])
    return PlannerInputs(**{**base, **kw})


def test_full_prompt_has_every_section_in_the_papers_formats():
    p = _inputs().prompt()
    for part in ("Instruction: Walk into the kitchen", "Current step (1 of 2): Go right toward the kitchen.",
                 "You should try to go kitchen", "You should try to find fridge", "History (Go, Is, See):\nGo Front",
                 "Seen before, not taken:\nIn Behind, See bed, Is bedroom", "Experience:\nWhen trying",
                 "Here: Is hallway, See door 0.5 m, rug 1.2 m", prompts.PLANNER_QUESTION):
        assert part in p
    assert _inputs().options() == ["STOP", "In Left, See red sofa, tv, Is living room (visited)",
                                   "In Right, See white fridge, Is kitchen"]
    last = _inputs()
    last.sub.is_last = True
    assert "Current step (1 of 2, the last):" in last.prompt()


def test_the_stop_option_says_where_the_agent_stands_against_the_target():
    """STOP reads the step's target object at its distance (or its absence), and the room; no threshold."""
    assert stop_text("kitchen", {"fridge": 1.24, "stove": 0.8}, "fridge") == "STOP: Is kitchen, the fridge 1.2 m away"
    assert stop_text("hallway", {"rug": 1.0}, "fridge") == "STOP: Is hallway, no fridge in sight"
    assert stop_text("unknown", {"rug": 3.0, "door": 0.5, "tv": 4.0}) == "STOP: Is unknown room, door 0.5 m, rug 3.0 m"
    assert stop_text("bedroom", {}) == "STOP: Is bedroom, nothing near"
    far = stop_text("kitchen", {"fridge": 6.0}, "fridge")
    assert _inputs(stop=far).options()[0] == far and far.startswith("STOP")


def test_ablated_sections_are_left_out():
    assert "History" not in _inputs(history=None, observations=None).prompt()
    assert "Seen before" not in _inputs(history=None, observations=None).prompt()
    assert "(visited)" not in " ".join(_inputs(visited=None).options())
    assert "Experience" not in _inputs(memories=None).prompt()
    assert "Current step (1 of 2): walk into the kitchen\n" in _inputs(sub_text="walk into the kitchen").prompt()


def test_the_models_answer_is_the_action():
    assert option_of_action(0, DESCS) == 0 and option_of_action(4, DESCS) == 2 and option_of_action(2, DESCS) is None
    for k, action in ((0, 0), (1, 1), (2, 4)):
        planner = ModelPlanner(make_llm("scripted", choices=[k]))
        d = planner.decide(_inputs())
        assert (d.action, d.llm_choice, d.reason) == (action, k, "llm")


def test_an_unreadable_answer_is_counted_and_the_fallback_marked():
    rules = Planner(None, HashEmbedder())
    planner = ModelPlanner(make_llm("scripted", choices=[-1]), fallback=rules)
    inputs = _inputs()
    args = dict(instruction=inputs.instruction, sub=inputs.sub, descriptions=DESCS, here_room="hallway", object_depth={})
    d = planner.decide(inputs, args)
    assert planner.unreadable == 1 and d.reason.startswith("fallback") and d.llm_choice is None
    calls = []  # the rules' arguments as a function: built only when the answer is unreadable
    assert planner.decide(inputs, lambda: calls.append(1) or args).reason.startswith("fallback") and calls == [1]
    ModelPlanner(make_llm("scripted", choices=[1]), fallback=rules).decide(inputs, lambda: calls.append(1) or args)
    assert calls == [1]
    with pytest.raises(RuntimeError, match="unreadable"):
        ModelPlanner(make_llm("scripted", choices=[-1])).decide(_inputs())


class _ScoredLLM:
    """A backend that scores every option with fixed log-probs (the embedded model's kind of answer)."""

    name = "scored"

    def __init__(self, scores: list[float]) -> None:
        self.scores = scores

    def choose(self, prompt: str, options: list[str]):
        from agents.cog_ga.llm.base import Choice

        return Choice(max(range(len(options)), key=self.scores.__getitem__), list(self.scores))


def test_the_visited_offset_moves_a_close_choice_off_a_visited_waypoint():
    """Option 1 (visited) leads option 2 by 0.5: an offset of -1 takes option 2, -0.25 keeps option 1;
    the trace's scores are those that decided, the offset beside them; without marks nothing moves."""
    llm = _ScoredLLM([-3.0, -0.5, -1.0])
    assert ModelPlanner(llm).decide(_inputs()).action == 1
    d = ModelPlanner(llm, visited_offset=-1.0).decide(_inputs())
    assert (d.action, d.llm_choice, d.reason) == (4, 2, "llm")
    assert d.scores["llm"] == [-3.0, -1.5, -1.0] and d.scores["visited_offset"] == [0.0, -1.0, 0.0]
    assert ModelPlanner(llm, visited_offset=-0.25).decide(_inputs()).action == 1
    assert ModelPlanner(llm, visited_offset=-1.0).decide(_inputs(visited=None)).action == 1


def test_the_stop_offset_moves_stop_and_is_recorded_apart():
    """STOP trails the visited option by 2.5 and the unvisited one by 2: +2.25 on STOP takes STOP only
    once the visited offset has lowered the leader; the trace keeps STOP's offset apart."""
    llm = _ScoredLLM([-3.0, -0.5, -1.0])
    d = ModelPlanner(llm, stop_offset=2.25).decide(_inputs())
    assert d.action == 1 and d.scores["stop_offset"] == 2.25 and d.scores["visited_offset"] == [0.0, 0.0, 0.0]
    assert d.scores["llm"] == [-0.75, -0.5, -1.0]
    d = ModelPlanner(llm, visited_offset=-1.0, stop_offset=2.25).decide(_inputs())
    assert (d.action, d.llm_choice) == (0, 0) and d.scores["visited_offset"] == [0.0, -1.0, 0.0]
    assert ModelPlanner(llm, stop_offset=2.25).decide(_inputs(visited=None)).scores["llm"][0] == -0.75
    assert "stop_offset" not in ModelPlanner(llm, visited_offset=-1.0).decide(_inputs()).scores
