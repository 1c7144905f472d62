"""Instruction processor: sub-instructions, their 'where'/'what' targets, rationalization, completion.

1. :meth:`InstructionProcessor.split` asks the LLM to break the instruction into ordered steps,
   keeps the answer only if it is faithful (the instruction's own words, every room and object
   named once, in order: a small model drops, repeats and invents steps) and otherwise splits on
   clause boundaries (sentence ends, conjunctions and commas that do not start a noun phrase;
   counted as ``split_fallbacks``). With the embedded 135M model the split is
   done by the clause rules alone (``split_with_llm=False``): measured on 4 instructions
   (``python -m scripts.probe_embedded_llm``), all 4 of its splits were unfaithful, at a median
   5.6 s of generation each on the quiet 2-core CPU (2-6 minutes while it was loaded).
2. Each step gets a 'where' target (a room to reach), a 'what' target (an object to find), for
   "exit/leave X" the room to leave, and whether it asks to stop — all read by meaning
   (:class:`~agents.cog_ga.mentions.MentionFinder`: MiniLM embeddings against the env's room and
   category names and their synonyms), never by the instruction generator's phrasing.
3. :meth:`rationalize` rewrites the current step every step from the scene descriptions and the
   whole instruction, I_{i,n} = R(I_{i,n-1} | D, I): by the LLM (servers, local HF models) or by
   the rule "Exit the living room" -> "Find the door of the living room and look for the way to
   the kitchen" when the embedded model is too small to rewrite reliably.
4. :meth:`is_complete` checks the current step against what the agent sees and advances.
"""

from __future__ import annotations

import functools
import re
from dataclasses import dataclass, field

import numpy as np

from agents.cog_ga import prompts
from agents.cog_ga.describer import WaypointDescription
from agents.cog_ga.mentions import MentionFinder, tokens
from agents.cog_ga.reading import goal_rows

# clause boundaries: sentence ends, ';', and ', then' / 'then' / ', and' / 'and' / ',' unless the
# next word starts a noun phrase ("the sofa and the tv" stays one clause)
_SENTENCE = re.compile(r"(?<=[.!?;])\s+|\s*;\s*")
_CONJ = re.compile(r",?\s+(?:and\s+then|then|and|after\s+that|before|once)\s+|,\s+", re.I)
_NOUN_START = {"the", "a", "an", "your", "its", "this", "that", "one", "two", "three"}


@functools.lru_cache(maxsize=1)
def default_finder() -> MentionFinder:
    """The MiniLM mention finder shared by the module-level helpers."""
    from agents.cog_ga.embeddings import make_embedder

    return MentionFinder(make_embedder("minilm"))


@dataclass
class SubInstruction:
    """One step of the instruction and its targets."""

    text: str
    where: str = ""  # room type to reach ('' = stay in the current room)
    where_floor: str = ""  # floor colour when the instruction names it
    what: str = ""  # object category to find
    what_color: str = ""
    leave: str = ""  # room type to leave ("exit the bedroom")
    is_last: bool = False
    stop: bool = False  # the step asks to stop ("wait by the tv")
    where_named: bool = False  # ``where`` comes from the step's own words, not from a step around it
    current: str = ""  # the rationalized text
    steps: int = 0  # agent steps spent on it
    history: list[str] = field(default_factory=list)

    def guidance(self) -> str:
        """'You should try to go (where)' / 'You should try to find (what)'."""
        where = self.where + (f" with the {self.where_floor} floor" if self.where_floor else "")
        what = f"{self.what_color} {self.what}".strip()
        return prompts.guidance(where, what)


def parse_targets(text: str, finder: MentionFinder | None = None) -> SubInstruction:
    """The where / what / leave targets named in one step (by meaning, see :mod:`mentions`)."""
    finder = finder or default_finder()
    sub = SubInstruction(text=text.strip(), current=text.strip())
    mentions = finder.find(text)
    for m in mentions:
        if m.kind == "room" and m.leave and not sub.leave:
            sub.leave = m.name
        elif m.kind == "room":  # "through the corridor to the study": the last room is the target
            sub.where, sub.where_floor = m.name, m.floor_color or (sub.where_floor if sub.where == m.name else "")
    objs = [m for m in mentions if m.kind == "object" and m.name != "door"] or \
           [m for m in mentions if m.kind == "object"]
    objs = [m for m in objs if not m.reference] or objs  # "the lamp next to the bed": the lamp
    if objs:
        sub.what_color, sub.what = objs[-1].color, objs[-1].name
    sub.stop = finder.is_stop(text, mentions)
    return sub


def _merge_bare_turns(subs: list[SubInstruction], finder: MentionFinder | None = None) -> list[SubInstruction]:
    """Fold a step that names no room or object ('turn right') into the step after it (the
    last one, 'Wait there', into the step before it)."""
    out: list[SubInstruction] = []
    carry = ""
    for k, sub in enumerate(subs):
        bare = not (sub.where or sub.what or sub.leave) and k + 1 < len(subs)
        if bare:
            carry = f"{carry} {sub.text} and".strip()
            continue
        if carry:
            merged = parse_targets(f"{carry} {sub.text[0].lower()}{sub.text[1:]}", finder)
            merged.stop = merged.stop or sub.stop
            sub = merged
            carry = ""
        if not (sub.where or sub.what or sub.leave) and out:  # a closing "Wait there." ends the step before
            out[-1].text = out[-1].current = f"{out[-1].text}. {sub.text}"
            out[-1].stop = out[-1].stop or sub.stop
            continue
        out.append(sub)
    return out


def rule_split(instruction: str) -> list[str]:
    """Split at sentence ends and at conjunctions/commas that do not start a noun phrase."""
    parts: list[str] = []
    for sentence in _SENTENCE.split(instruction.strip()):
        pieces, last = [], 0
        for m in _CONJ.finditer(sentence):
            nxt = tokens(sentence[m.end():m.end() + 12])[:1]
            if nxt and nxt[0] not in _NOUN_START:
                pieces.append(sentence[last:m.start()])
                last = m.end()
        pieces.append(sentence[last:])
        parts += [p.strip(" .,;!?") for p in pieces if p.strip(" .,;!?")]
    return parts or [instruction.strip()]


def _grounded(step: str, instruction: str, min_share: float = 0.8) -> bool:
    words = tokens(step)
    vocab = set(tokens(instruction))
    return bool(words) and sum(w in vocab for w in words) / len(words) >= min_share


def faithful_split(steps: list[str], instruction: str, finder: MentionFinder | None = None) -> bool:
    """Steps made of the instruction's words that name its rooms and objects once each, in order.

    A small model's split often drops, repeats or invents steps; such an answer is refused.
    """
    finder = finder or default_finder()
    if not steps or not all(_grounded(s, instruction) for s in steps):
        return False
    names = [m.name for s in steps for m in finder.find(s)]
    return names == [m.name for m in finder.find(instruction)]


class InstructionProcessor:
    """Holds the sub-instructions of one episode and the index of the current one."""

    def __init__(self, llm=None, rationalize_with_llm: bool = False, max_steps_per_sub: int = 5,
                 split_with_llm: bool = True, rationalization: bool = True,
                 finder: MentionFinder | None = None) -> None:
        """``llm`` splits (when ``split_with_llm``) and rewrites (when ``rationalize_with_llm``).

        ``rationalization=False`` (the ablation) keeps every step as written: "Exit the living
        room" then names no room to reach, and the text is never rewritten.
        """
        self.llm = llm
        self.finder = finder or default_finder()
        self.rationalization = rationalization
        self.split_with_llm = split_with_llm
        self.rationalize_with_llm = rationalize_with_llm
        self.max_steps_per_sub = max_steps_per_sub
        self.subs: list[SubInstruction] = []
        self.all_steps: list[SubInstruction] = []
        self.i = 0
        self.instruction = ""
        self.split_fallbacks = 0

    # ------------------------------------------------------------------ episode start
    def split(self, instruction: str, steps: list[str] | None = None) -> list[SubInstruction]:
        """Sub-instructions for a new episode (LLM first, grounded-check, clause rules as fallback).

        ``steps`` given (e.g. a dataset's aligned sub-instructions) are used as the split instead;
        their targets are read and completed as for any split.
        """
        self.instruction, self.i = instruction.strip(), 0
        steps = [s for s in (steps or []) if s.strip()]
        if not steps and self.llm is not None and self.split_with_llm:
            answer = self.llm.complete([{"role": "user", "content": prompts.SPLIT.format(instruction=instruction)}],
                                       max_tokens=96).text
            steps = [re.sub(r"^\s*(\d+[.)]|[-*])\s*", "", line).strip(" .")
                     for line in answer.splitlines() if re.match(r"^\s*(\d+[.)]|[-*])\s*\S", line)]
            if not faithful_split(steps, instruction, self.finder):
                steps = []
        if not steps:
            self.split_fallbacks += int(self.llm is not None and self.split_with_llm)
            steps = rule_split(instruction)
        self.subs = _merge_bare_turns([parse_targets(s, self.finder) for s in steps], self.finder)
        for sub in self.subs:
            sub.where_named = bool(sub.where)
        # an 'exit X' step aims at the next step's room; 'pass the sofa' stays in the current one
        for k, sub in enumerate(self.subs):
            if not sub.where:
                nxt = next((s for s in self.subs[k + 1:] if s.where), None)
                prev = next((s for s in reversed(self.subs[:k]) if s.where), None)
                if sub.leave and nxt is not None and self.rationalization:
                    # rationalization with the whole instruction: "exit X" -> "... the way to Y"
                    sub.where, sub.where_floor = nxt.where, nxt.where_floor
                elif sub.what and prev is not None and not sub.stop:
                    sub.where, sub.where_floor = prev.where, prev.where_floor
        self.all_steps = list(self.subs)  # before the steps after the last STOP are cut
        stop_at = max((k for k, s in enumerate(self.subs) if s.stop), default=len(self.subs) - 1)
        self.subs = self.subs[: stop_at + 1]
        self.subs[-1].is_last = True
        last = self.subs[-1]
        goal = self.read_goal()
        if goal is not None:
            last.what, last.what_color = goal.name, goal.color
        if not last.where:  # "stop by the sink in the bathroom" names it; else the previous room
            prev = next((s.where for s in reversed(self.subs[:-1]) if s.where), "")
            last.where, last.where_floor = prev, next((s.where_floor for s in reversed(self.subs[:-1]) if s.where), "")
        return self.subs

    def goal_rows(self) -> tuple[np.ndarray, list]:
        """:func:`~agents.cog_ga.reading.goal_rows` of this instruction's steps."""
        steps = [(tokens(s.text), self.finder.find(s.text), s.stop) for s in self.all_steps]
        return goal_rows(steps, self.finder.embedder.encode)

    def read_goal(self):
        """The object mention the finder's learned reader scores as the goal (None without one)."""
        if self.finder.reader is None:
            return None
        rows, mentions = self.goal_rows()
        return mentions[int(np.argmax(self.finder.reader.goal_scores(rows)))] if mentions else None

    @property
    def current(self) -> SubInstruction:
        """The sub-instruction being followed."""
        return self.subs[self.i]

    # ------------------------------------------------------------------ every step
    def rationalize(self, descriptions: list[WaypointDescription]) -> str:
        """Rewrite the current step from what is seen now (I_{i,n} = R(I_{i,n-1} | D, I))."""
        sub = self.current
        if self.rationalize_with_llm and self.llm is not None:
            text = "\n".join(d.text() for d in descriptions)
            answer = self.llm.complete([{"role": "user", "content": prompts.RATIONALIZE.format(
                instruction=self.instruction, sub_instruction=sub.current, descriptions=text)}], max_tokens=40).text
            line = answer.strip().splitlines()[0].strip(' "') if answer.strip() else ""
            if line:
                sub.current = line
                return line
        sub.current = self._rule_rewrite(sub, descriptions)
        return sub.current

    @staticmethod
    def _rule_rewrite(sub: SubInstruction, descriptions: list[WaypointDescription]) -> str:
        where = sub.where + (f" with the {sub.where_floor} floor" if sub.where_floor else "")
        toward = next((d for d in descriptions if sub.where and d.room == sub.where), None)
        seen = next((d for d in descriptions if sub.what and sub.what in d.categories), None)
        parts = []
        if sub.leave and toward is None:
            parts.append(f"Find the door of the {sub.leave} and look for the way to the {where or 'next room'}")
        elif sub.where and toward is None:
            door = next((d for d in descriptions if "door" in d.categories), None)
            parts.append(f"Find the door and look for the way to the {where}" +
                         (f"; there is a door {door.direction.lower()}" if door else ""))
        elif toward is not None:
            parts.append(f"Go {toward.direction.lower()} toward the {where}")
        if sub.what:
            what = f"{sub.what_color} {sub.what}".strip()
            if seen is not None:
                parts.append(f"the {what} is {seen.direction.lower()}" +
                             (", stop next to it" if sub.is_last else ", pass it"))
            else:
                parts.append(f"look for the {what}")
        return ("; ".join(parts) or sub.text).capitalize() + "."

    def is_complete(self, here_room: str, descriptions: list[WaypointDescription], object_depth: dict) -> bool:
        """Whether the current step is done (then :meth:`advance`)."""
        sub = self.current
        if sub.is_last:
            return False
        if sub.steps >= self.max_steps_per_sub:
            return True
        if sub.where and here_room == sub.where:
            return not sub.what or object_depth.get(sub.what, 99.0) < 2.5 or sub.steps >= 2
        if sub.leave and here_room not in ("unknown", sub.leave):
            return True
        if not sub.where and not sub.leave:
            return not sub.what or object_depth.get(sub.what, 99.0) < 2.0
        return False

    def advance(self) -> bool:
        """Move to the next sub-instruction; False if already at the last."""
        if self.i + 1 < len(self.subs):
            self.i += 1
            return True
        return False
