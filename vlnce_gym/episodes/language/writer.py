"""Instruction generator v2: a route's clauses composed into sentences of varied shapes.

Clauses come in route order; sentences take one to three of them, joined as an imperative
chain ("..., then ... and ..."), as "Once you ..., ...", as split short sentences, with an
occasional filler ("From there,"), restatement ("You should now be in the kitchen.") or an
omitted optional clause. Each kept clause's text is a span of the final instruction, so the
aligned sub-instructions and their path index ranges go to ``info``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from vlnce_gym.episodes.language.clauses import Clause, ClauseWriter
from vlnce_gym.episodes.language.lexicon import CLOSINGS, FILLERS, POLITE
from vlnce_gym.episodes.language.names import Namer
from vlnce_gym.episodes.language.route import Route, RouteAnalyzer, describe_turn
from vlnce_gym.scene.house import House
from vlnce_gym.scene.placement import PlacedObject

MAX_CHARS = 512
_CHAIN = (", then ", " and ", ", and then ", " and then ", ", ", " then ", ", after that ",
          " before you ", ", and ", "; ", ", ", " and ", ", then ", " and ", ", next ",
          " and afterwards ", ", ", " then ")
_ONCE = ("once {s}, ", "when {s}, ", "after {s}, ", "as soon as {s}, ", "once {s} ", "when {s} ",
         "as {s}, ", "right after {s}, ")
_ONCE_GERUND = ("after {s}, ", "upon {s}, ", "on {s}, ", "right after {s}, ", "just after {s}, ",
                "after {s} ")
_IMPERATIVE = {"turn", "go", "take", "make", "hang", "bear", "veer", "walk", "head", "exit", "duck",
               "leave", "enter", "pass", "continue", "keep", "follow", "cross", "step", "use",
               "get", "move", "swing", "angle", "drift", "curve", "double", "spin", "stroll"}
_RESTATE = ("you should now be in {room}.", "you are now in {room}.", "this is {room}.",
            "you will be in {room}.", "now you're in {room}.", "you should be in {room} now.")
_STOP_JOIN = (" and ", ", then ", " and finally ", ", and finally ", " and then ")


@dataclass
class Written:
    """An instruction with its aligned sub-instructions."""

    text: str
    sub_instructions: list[str]
    sub_paths: list[tuple[int, int]]  # reference path index range of each sub-instruction
    clauses: list[str]  # clause kinds, in order


def route_clauses(route: Route, cw: ClauseWriter) -> list[Clause]:
    """The clauses of a route in path order: at most one landmark and one turn per room."""
    rng = cw.rng
    out = cw.start(route)
    legs = route.legs
    since = 0
    merged = name_goal_room = False
    for k, leg in enumerate(legs):
        last = k == len(legs) - 1
        if k > 0 and not merged:
            quiet = not (leg.passes or leg.turns or leg.between) and not last
            if quiet and self_merge(cw, legs[k - 1], leg):
                out.append(cw.through_to(legs[k - 1], leg, legs[k + 1]))
                merged = True
                continue
            since = leg.start
            if last and k > 1 and describe_turn(leg.entry.turn) == "straight" and rng.random() < 0.4:
                name_goal_room = True  # "stop by the sink in the kitchen" tells this crossing
            else:
                out.append(cw.crossing(leg.entry, legs[k - 1], leg, k == 1, last))
        elif merged:  # the previous clause already took the path into this room
            merged = False
            since = leg.start
        along = cw.along(leg, route) if not (k > 0 and out[-1].kind == "through") else None
        if along is not None:
            out.append(along)
        events: list[tuple[int, Clause]] = []
        marks: list[tuple[int, Clause]] = []
        if leg.between is not None and rng.random() < 0.6:
            marks.append((leg.between[0].index, cw.between(leg.between)))
        elif leg.passes:
            p = leg.passes[int(rng.integers(len(leg.passes)))]
            marks.append((p.index, cw.passing(p, route)))
        elif leg.crossed_rugs:
            marks.append((leg.start + 1, cw.rug(leg)))
        if marks and rng.random() < (0.4 if last or k == 0 else 0.25):
            events += marks
        if leg.turns and max(abs(t[1]) for t in leg.turns) > np.deg2rad(60) and rng.random() < 0.8:
            i, angle = max(leg.turns, key=lambda t: abs(t[1]))
            events.append((i, cw.inner_turn(i, angle, since, route, leg)))
        for _, clause in sorted(events, key=lambda e: e[0]):
            out.append(clause)
            if clause.kind == "turn":
                since = clause.end
    last = legs[-1]
    out.append(cw.stop(route, last, since, last.end, name_goal_room))
    return out


def self_merge(cw: ClauseWriter, prev, leg) -> bool:
    """Whether to say 'go through B into C' for a room with nothing to tell (half the time)."""
    return leg.length < 8.0 and cw.rng.random() < 0.7


def _cap(s: str) -> str:
    return s[:1].upper() + s[1:]


class InstructionWriterV2:
    """Writes v2 instructions for paths in one house (see the module docstring)."""

    # Word lists of the sentence composer; a later generator version swaps them (writer_v3.py).
    chain = _CHAIN
    stop_join = _STOP_JOIN
    once = _ONCE
    once_gerund = _ONCE_GERUND
    imperative = _IMPERATIVE
    restate = _RESTATE
    fillers = FILLERS
    polite = POLITE
    closings = CLOSINGS
    # Past this many clauses optional ones may go, then (past the second) middle crossings.
    clause_limits = (4, 4)
    namer_class = Namer
    clause_writer_class = ClauseWriter

    def __init__(self, house: House, rng: np.random.Generator) -> None:
        """Bind the house and the episode's generator."""
        self.house, self.rng = house, rng
        self.analyzer = RouteAnalyzer(house)
        self.namer = self.namer_class(house, rng)
        self.clauses = self.clause_writer_class(self.namer)

    def write(self, path: np.ndarray, start_yaw: float, goal: PlacedObject) -> tuple[str, list[str]]:
        """Instruction text and its aligned sub-instructions (the v1 writer's signature)."""
        w = self.write_full(path, start_yaw, goal)
        return w.text, w.sub_instructions

    def write_full(self, path: np.ndarray, start_yaw: float, goal: PlacedObject) -> Written:
        """The instruction, its sub-instructions and their path ranges."""
        route = self.analyzer.analyse(np.asarray(path, dtype=float)[:, :2], start_yaw, goal)
        self.namer.begin()
        clauses = route_clauses(route, self.clauses)
        kept = self._omit(clauses)
        return self._compose(kept, route)

    def _omit(self, clauses: list[Clause]) -> list[Clause]:
        """Drop clauses as people do: an optional landmark now and then, more in long routes.

        Past four clauses, optional ones go first and then the crossing into a middle room
        nothing else is said about (so no landmark reads as if it stood in the previous room).
        Start and stop always stay.
        """
        kept = [c for c in clauses if not (c.optional and self.rng.random() < 0.1)]
        for kinds, limit in zip((("pass", "between", "rug", "along"), ("cross", "through")),
                                self.clause_limits):
            order = [i for i in self.rng.permutation(len(kept)) if kept[i].kind in kinds]
            drop: set[int] = set()
            for i in order:
                if len(kept) - len(drop) <= limit:
                    break
                if kept[i].kind in ("cross", "through") and (
                        i == len(kept) - 2 or kept[i + 1].kind not in ("cross", "through")):
                    continue  # a room with something said about it keeps its crossing, the goal's too
                if self.rng.random() < 0.7:
                    drop.add(int(i))
            kept = [c for i, c in enumerate(kept) if i not in drop]
        return kept

    def _compose(self, clauses: list[Clause], route: Route) -> Written:
        rng, pick = self.rng, self.namer.pick
        text = ""
        spans: list[tuple[int, int, Clause]] = []
        i = 0
        while i < len(clauses):
            n = int(rng.choice([1, 2, 3], p=[0.45, 0.4, 0.15]))
            group = clauses[i:i + n]
            i += len(group)
            sentence_start = len(text) + (1 if text else 0)
            text += " " if text else ""
            filler = pick(self.fillers) if sentence_start > 0 else ""
            text += filler
            once = (len(group) >= 2 and group[0].state is not None and rng.random() < 0.3)
            for k, c in enumerate(group):
                if k == 0 and once:
                    lead, s = pick(self.once), c.state
                    if c.gerund is not None and rng.random() < 0.35:
                        lead, s = pick(self.once_gerund), c.gerund
                    s = self.style(s)
                    a = len(text) + lead.index("{s}")
                    text += lead.format(s=s)
                    spans.append((a, a + len(s), c))
                    continue
                if k > 0 and not (k == 1 and once):
                    text += pick(self.chain) if c.kind != "stop" else pick(self.stop_join)
                if k == 0 and c.imp.split()[0] in self.imperative:
                    text += pick(self.polite)
                a = len(text)
                text += self.style(c.imp)
                spans.append((a, len(text), c))
            text += "."
            if group[-1].kind == "cross" and rng.random() < 0.07:
                room = self.namer.room(self._room_at(group[-1], route))
                text += " " + _cap(pick(self.restate).format(room=room))
        closing = pick(self.closings)
        if closing:
            text += " " + closing
        text, spans = self._capitalise(text, spans)
        subs = [_cap(text[a:b].strip(" ,;")) + "." for a, b, _ in spans]
        return Written(text[:MAX_CHARS], subs, [(c.start, c.end) for _, _, c in spans],
                       [c.kind for _, _, c in spans])

    def style(self, clause_text: str) -> str:
        """A clause's text as written into the instruction (v2 writes it as it is)."""
        return clause_text

    def _room_at(self, clause: Clause, route: Route) -> int:
        for leg in route.legs:
            if leg.start <= clause.end <= leg.end:
                return leg.room_id
        return route.legs[-1].room_id

    @staticmethod
    def _capitalise(text: str, spans):
        """Upper-case each sentence start (the text keeps its length, so spans keep their place)."""
        chars = list(text)
        start = True
        for k, ch in enumerate(chars):
            if start and ch.isalpha():
                chars[k] = ch.upper()
                start = False
            elif ch in ".;?!" and not (ch == "." and k + 1 < len(chars) and chars[k + 1] != " "):
                start = ch != ";"
        return "".join(chars), spans
