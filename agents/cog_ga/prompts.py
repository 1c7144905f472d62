"""Named prompt templates, each in the paper's formats (one place for every word sent to an LLM)."""

from __future__ import annotations

import re

SYSTEM = ("You are a navigation agent in a house. You follow the instruction step by step and "
          "choose where to go next among the waypoints you can see.")

SPLIT = """Split the navigation instruction into short numbered steps, one action each.
Instruction: {instruction}
Steps:"""

RATIONALIZE = """Instruction: {instruction}
Current step: {sub_instruction}
What you see now:
{descriptions}
Rewrite the current step as one short sentence that says what to look for next, e.g.
"Exit the living room" -> "Find the door of the living room and look for the way to the kitchen".
Rewritten step:"""

GUIDANCE_WHERE = "You should try to go {where}"
GUIDANCE_WHAT = "You should try to find {what}"

PLAN = """Instruction: {instruction}
Current step: {sub_instruction}
{guidance}
History (your path so far):
{history}
Seen but not taken at the last place:
{observations}
Experience:
{memories}
Waypoints you can go to now:
{candidates}
Which waypoint do you go to next (or STOP if you have arrived)?"""

PLAN_SHORT = """Current step: {sub_instruction}
{guidance}
Which waypoint do you go to next?"""

# ---- the LLM planner (agent "cog-ga"): the paper's full prompt, one section per component. The
# ablations drop a section: (-) cognitive map = no HISTORY / OBSERVATIONS and no "visited"
# marks, (-) reflection = no EXPERIENCE, (-) rationalization = the raw sub-instruction.
ABLATIONS = ("cognitive_map", "reflection", "rationalization")  # an adapter trained ablated says so in prompt.json
PLANNER_HEAD = """Instruction: {instruction}
Current step ({step} of {steps}{last}): {sub_instruction}
{guidance}"""
PLANNER_HISTORY = """History (Go, Is, See):
{history}"""
PLANNER_OBSERVATIONS = """Seen before, not taken:
{observations}"""
PLANNER_EXPERIENCE = """Experience:
{memories}"""
PLANNER_HERE = "Here: Is {room}, See {objects}"
PLANNER_QUESTION = "Which option do you choose next? STOP if you have arrived."
PLANNER_STOP = "STOP"
# the STOP option says where the agent stands, read against the current step's target object
PLANNER_STOP_HERE = "STOP: Is {room}, {target}"
# with an adapter trained so (its prompt.json says "stop_line": "step"), STOP also says which step
# of the instruction the agent is on: "STOP: step 2 of 3, Is hallway, ..." / "STOP: last step, Is ..."
PLANNER_STOP_STEP = "step {step} of {steps}, "
PLANNER_STOP_LAST = "last step, "
# with "stop_line": "room", STOP also says whether the agent stands in the step's room (its 'where'):
# "STOP: Is hallway, not the step's kitchen, ..." / "STOP: Is kitchen, in the step's room, ..."
PLANNER_STOP_IN_ROOM = "in the step's room, "
PLANNER_STOP_NOT_ROOM = "not the step's {where}, "
# "room_named": the same marks, only on a step whose own words name that room (an inherited room,
# e.g. the last step's "stop at the plant" taking the step before's kitchen, keeps the plain line)
STOP_LINES = ("place", "step", "room", "room_named")
PLANNER_TARGET_SEEN = "the {what} {d:.1f} m away"
PLANNER_TARGET_UNSEEN = "no {what} in sight"
PLANNER_CANDIDATE = "In {direction}{distance}, See {objects}, Is {room}{visited}"
# with an adapter trained so (its prompt.json says "candidate_line": "distance"), each candidate also
# says how far its waypoint is and, when the step's target object is in that direction, its depth
# first: "In Left Front 2.1 m, See fridge 2.4 m, stove, sink, Is kitchen"
PLANNER_DISTANCE = " {d:.1f} m"
PLANNER_OBJECT_DEPTH = "{name} {d:.1f} m"
CANDIDATE_LINES = ("plain", "distance")
PLANNER_VISITED = " (visited)"
# the embedded model (HF backend, "index" mode) reads the options and the answer number this way
INDEX_OPTIONS = """{prompt}

Options:
{options}
Answer with the option number."""

STOP_OPTION = "STOP, I have arrived {stop_hint}"

CANDIDATE_OPTION = "Go to waypoint {index}: {description}"

REFLECTION = ("When trying to {goal}, choosing '{choice}' {outcome} "
              "(optimal distance {d_m:.1f} m).")
REFLECTION_KEY = "Goal: {goal}. Choice: {choice}"


def guidance(where: str, what: str) -> str:
    """The two structural guidance lines ("You should try to go (where)" / "...find (what)")."""
    lines = []
    if where:
        lines.append(GUIDANCE_WHERE.format(where=where))
    if what:
        lines.append(GUIDANCE_WHAT.format(what=what))
    return "\n".join(lines)


def where_of_guidance(guidance_text: str) -> str:
    """The room a guidance text names ('You should try to go bedroom with the grey floor' -> 'bedroom'), or ''."""
    head = GUIDANCE_WHERE.format(where="")
    line = next((ln for ln in guidance_text.split("\n") if ln.startswith(head)), "")
    return re.sub(r" with the .+ floor$", "", line[len(head):])


def planner_prompt(instruction: str, sub_instruction: str, guidance_text: str, step: int, steps: int,
                   is_last: bool, here: str, history: str | None = None, observations: str | None = None,
                   memories: list[str] | None = None) -> str:
    """The planner prompt; a section given as None (an ablated component) is left out."""
    parts = [PLANNER_HEAD.format(instruction=instruction, step=step, steps=steps,
                                 last=", the last" if is_last else "", sub_instruction=sub_instruction,
                                 guidance=guidance_text).rstrip()]
    if history is not None:
        parts.append(PLANNER_HISTORY.format(history=history))
    if observations is not None:
        parts.append(PLANNER_OBSERVATIONS.format(observations=observations))
    if memories is not None:
        parts.append(PLANNER_EXPERIENCE.format(memories="\n".join(memories) or "(none)"))
    parts.append(here)
    parts.append(PLANNER_QUESTION)
    return "\n".join(parts)


def stop_with_step(stop: str, step: int, steps: int) -> str:
    """'STOP: Is hallway, ...' -> 'STOP: step 2 of 3, Is hallway, ...' ('last step' on the last)."""
    head = "STOP: "
    if not stop.startswith(head):
        return stop
    where = PLANNER_STOP_LAST if step >= steps else PLANNER_STOP_STEP.format(step=step, steps=steps)
    return head + where + stop[len(head):]


def stop_with_room(stop: str, where: str) -> str:
    """'STOP: Is hallway, ...' -> 'STOP: Is hallway, not the step's kitchen, ...' (or ', in the step's
    room, ...' when the room is the step's ``where``); a step without a room to reach (``where`` '')
    gets the plain line, an earlier mark taken off."""
    head = "STOP: Is "
    if not stop.startswith(head) or ", " not in stop:
        return stop
    room, rest = stop[len(head):].split(", ", 1)
    # (a line already marked, as in rows collected with this line, is marked anew)
    rest = re.sub("^(" + re.escape(PLANNER_STOP_IN_ROOM) + "|" + re.escape(PLANNER_STOP_NOT_ROOM.split("{")[0])
                  + "[^,]+, )", "", rest)
    if not where:
        return f"{head}{room}, {rest}"
    mark = PLANNER_STOP_IN_ROOM if room == where else PLANNER_STOP_NOT_ROOM.format(where=where)
    return f"{head}{room}, {mark}{rest}"
