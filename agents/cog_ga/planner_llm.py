"""The LLM planner of agent ``cog-ga``: the model's answer is the action, STOP included.

Each step the planner builds the paper's full prompt (:func:`~agents.cog_ga.prompts.planner_prompt`:
instruction, the current (rationalized) sub-instruction and its guidance, the cognitive map's
history and observation chains, retrieved reflection memories in words, the agent's own
surroundings) and asks the backend to choose among K+1 options: STOP and one "In (direction),
See (objects), Is (room type)" line per candidate. One call per step, no weighted features:

* the embedded SmolLM2-135M + the planner LoRA adapter answers by constrained generation (the
  next token restricted to the option numbers, HF backend ``choice_mode="index"``);
* a server names the option as JSON (:mod:`~agents.cog_ga.llm.openai_backend`).

An unreadable answer (a server's, after its bounded retries) is counted in
``unreadable_answers``; the step then takes the documented fallback, the rules planner's choice
(``cog-ga-rules``), marked ``fallback`` in the trace, never a silent option 0.
"""

from __future__ import annotations

from dataclasses import dataclass

from agents.cog_ga import prompts
from agents.cog_ga.describer import WaypointDescription
from agents.cog_ga.instruction import SubInstruction
from agents.cog_ga.planner import Decision

MAX_OBJECTS = 3  # objects per description line: keeps the prompt short (~250 tokens)


@dataclass
class PlannerInputs:
    """Everything the planner prompt is built from (a section set to None is ablated)."""

    instruction: str
    sub: SubInstruction
    sub_text: str  # rationalized (or raw, for the ablation) sub-instruction
    step: int  # 1-based index of the sub-instruction
    steps: int
    descriptions: list[WaypointDescription]
    here: str
    history: str | None = None
    observations: str | None = None
    memories: list[str] | None = None
    visited: list[bool] | None = None
    stop: str = prompts.PLANNER_STOP  # the STOP option's text (:func:`stop_text`)
    candidate_line: str = "plain"  # "distance": the waypoint's and the target object's metres too

    def prompt(self) -> str:
        """The planner prompt."""
        return prompts.planner_prompt(self.instruction, self.sub_text, self.sub.guidance(), self.step, self.steps,
                                      self.sub.is_last, self.here, self.history, self.observations, self.memories)

    def options(self) -> list[str]:
        """STOP, then one line per candidate (option k = descriptions[k - 1])."""
        out = [self.stop]
        for k, d in enumerate(self.descriptions):
            visited = prompts.PLANNER_VISITED if self.visited is not None and self.visited[k] else ""
            out.append(candidate_text(d, visited, self.sub.what or "", self.candidate_line))
        return out


def candidate_text(d: WaypointDescription, visited: str = "", what: str = "", line: str = "plain") -> str:
    """'In Left Front, See red sofa, tv, Is living room'; with ``line="distance"`` the waypoint's
    distance and, when the step's target object ``what`` is seen that way, its depth, listed first:
    'In Left Front 2.1 m, See red sofa 2.4 m, tv, lamp, Is living room'. No threshold is applied."""
    if line not in prompts.CANDIDATE_LINES:
        raise ValueError(f"candidate line must be one of {prompts.CANDIDATE_LINES}, got {line!r}.")
    objects, distance = d.objects[:MAX_OBJECTS], ""
    if line == "distance":
        distance = prompts.PLANNER_DISTANCE.format(d=d.distance)
        if what and what in d.object_depth:
            name = next((o for o in d.objects if o == what or o.endswith(" " + what)), what)  # colour-qualified
            objects = ([prompts.PLANNER_OBJECT_DEPTH.format(name=name, d=d.object_depth[what])]
                       + [o for o in d.objects if o != name][:MAX_OBJECTS - 1])
    return prompts.PLANNER_CANDIDATE.format(direction=d.direction, distance=distance, objects=", ".join(objects) or "nothing",
                                            room=d.room if d.room != "unknown" else "unknown room", visited=visited)


def here_text(room: str, object_depth: dict[str, float], limit: int = 4) -> str:
    """'Here: Is kitchen, See fridge 1.2 m, stove 2.0 m' (nearest first)."""
    see = nearest_objects(object_depth, limit) or "nothing"
    return prompts.PLANNER_HERE.format(room=room if room != "unknown" else "unknown room", objects=see)


def nearest_objects(object_depth: dict[str, float], limit: int) -> str:
    """'fridge 1.2 m, stove 2.0 m': the ``limit`` nearest objects, nearest first ('' if none)."""
    near = sorted(object_depth.items(), key=lambda kv: kv[1])[:limit]
    return ", ".join(f"{name} {d:.1f} m" for name, d in near)


def stop_text(room: str, object_depth: dict[str, float], what: str = "", limit: int = 2) -> str:
    """'STOP: Is kitchen, the fridge 1.2 m away': where the agent stands, against the step's target.

    ``what`` is the current step's target object (the instruction processor's match); without
    one, the nearest objects are named instead. No threshold is applied: the model reads the
    distance and decides.
    """
    room = room if room != "unknown" else "unknown room"
    if what:
        d = object_depth.get(what)
        target = (prompts.PLANNER_TARGET_SEEN.format(what=what, d=d) if d is not None
                  else prompts.PLANNER_TARGET_UNSEEN.format(what=what))
    else:
        target = nearest_objects(object_depth, limit) or "nothing near"
    return prompts.PLANNER_STOP_HERE.format(room=room, target=target)


def option_of_action(action: int, descriptions: list[WaypointDescription]) -> int | None:
    """The option index of an env action (0 = STOP, i = candidate i - 1); None if not offered."""
    if action == 0:
        return 0
    return next((k + 1 for k, d in enumerate(descriptions) if d.index + 1 == action), None)


class ModelPlanner:
    """One counted LLM call per step; its answer is the action."""

    def __init__(self, llm, fallback=None, visited_offset: float = 0.0, stop_offset: float = 0.0) -> None:
        """``fallback``: a rules planner used only when an answer is unreadable (counted).
        ``visited_offset``: added to the score of every option the cognitive map marks visited
        (as the score head's STOP offset is to STOP's) and ``stop_offset`` to STOP's (beside the
        head's own), where the backend scores every option; a server that names its option is
        not changed."""
        self.llm = llm
        self.fallback = fallback
        self.visited_offset = float(visited_offset)
        self.stop_offset = float(stop_offset)
        self.unreadable = 0

    def offsets(self, inputs: PlannerInputs) -> list[float]:
        """The offset added to each option's score (STOP first)."""
        visited = inputs.visited if inputs.visited is not None else [False] * len(inputs.descriptions)
        return [self.stop_offset] + [self.visited_offset if v else 0.0 for v in visited]

    def decide(self, inputs: PlannerInputs, fallback_args=None) -> Decision:
        """Ask the model; the chosen option is the action. ``fallback_args``: the rules planner's
        arguments, or a function returning them (called only when the answer is unreadable)."""
        prompt, options = inputs.prompt(), inputs.options()
        choice = self.llm.choose(prompt, options)
        if 0 <= choice.index < len(options):
            k, scores = choice.index, {"llm": list(choice.scores)}
            marked = self.visited_offset and inputs.visited is not None
            if (marked or self.stop_offset) and len(choice.scores) == len(options):
                offsets = self.offsets(inputs)
                scores = {"llm": [s + o for s, o in zip(choice.scores, offsets)], "visited_offset": [0.0] + offsets[1:]}
                if self.stop_offset:
                    scores["stop_offset"] = self.stop_offset
                k = max(range(len(options)), key=lambda i: scores["llm"][i])
            action = 0 if k == 0 else inputs.descriptions[k - 1].index + 1
            return Decision(action, "llm", prompt, options, scores, k)
        self.unreadable += 1
        if self.fallback is None or fallback_args is None:
            raise RuntimeError(f"the planner LLM ({self.llm.name}) gave an unreadable answer {choice.text!r} "
                               "and no fallback planner is set.")
        d = self.fallback.decide(**(fallback_args() if callable(fallback_args) else fallback_args))
        return Decision(d.action, "fallback: LLM answer unreadable", prompt, options, d.scores, None)
