"""Clauses of a v3 instruction: v2's clauses (same kinds, same path ranges) in many more words.

Each method here covers exactly the stretch of path its v2 namesake covers and states the same
facts (turn strength and side, door side and ordinal, objects passed and their side, distances,
the goal), so the sub-instructions align with the route as v2's do. What changes is the wording:
more verbs and verb phrases, turn phrasings (with the turn's angle in degrees when it is within
15 degrees of a multiple of 45), side phrasings, door words, "squeeze past" where the path comes
within 0.4 m of a piece, and many more ways to stop.
"""

from __future__ import annotations

import numpy as np

from vlnce_gym.episodes.language import lexicon_v3 as lex
from vlnce_gym.episodes.language.clauses import Clause, ClauseWriter
from vlnce_gym.episodes.language.lexicon import ORDINALS, number_word
from vlnce_gym.episodes.language.names_v3 import TIGHT_GAP, plural
from vlnce_gym.episodes.language.route import Crossing, Leg, Passed, Route, describe_turn

_TURNS = {
    "slight": ("bear {d}", "veer {d}", "turn slightly {d}", "go slightly {d}", "angle {d}",
               "keep to the {d}", "drift {d}", "curve {d}", "ease {d}", "edge {d}", "lean {d}",
               "fork {d}", "bend {d}", "shift {d}", "bear slightly {d}", "veer a little {d}",
               "go a bit to the {d}", "move a little to the {d}", "head slightly {d}",
               "angle off to the {d}", "bear off to your {d}", "keep slightly {d}"),
    "normal": ("turn {d}", "go {d}", "take a {d}", "make a {d}", "hang a {d}", "turn to your {d}",
               "swing {d}", "head {d}", "turn to the {d}", "make a {d} turn", "take a {d} turn",
               "pivot {d}", "rotate to the {d}", "face {d}", "swivel {d}", "hook a {d}",
               "cut {d}", "bank {d}", "go to your {d}", "turn {d}wards", "make a quick {d}",
               "do a {d}", "head off to the {d}", "turn off to the {d}", "take the {d}",
               "turn and go {d}", "spin to your {d}", "head to your {d}", "steer {d}"),
    "sharp": ("make a sharp {d}", "turn sharply {d}", "take a hard {d}", "make a hard {d} turn",
              "turn sharp {d}", "take a sharp {d} turn", "pivot sharply {d}", "cut hard {d}",
              "take a tight {d}", "make a tight {d} turn", "swing hard to the {d}",
              "turn hard to your {d}", "almost double back to the {d}", "hook sharply {d}",
              "make a steep {d}", "turn back sharply to the {d}"),
    "around": ("turn around", "turn all the way around", "do a u-turn", "double back",
               "turn back", "spin around", "turn yourself around", "make a u-turn",
               "do an about-face", "turn on your heel", "face the other way",
               "face the opposite direction", "reverse direction", "about turn",
               "spin all the way around", "turn completely around", "rotate fully around",
               "swing around", "turn round", "turn the other way"),
}
_STRAIGHT = ("walk straight ahead", "go straight", "head straight", "walk forward",
             "go forward", "move forward", "continue straight", "walk ahead", "keep straight",
             "go straight on", "proceed straight", "keep going straight", "carry straight on",
             "head directly forward", "walk in a straight line", "stay straight",
             "continue ahead", "push straight ahead", "press forward", "walk onwards",
             "move straight ahead", "advance forward", "go directly ahead", "keep walking straight",
             "head straight forward", "walk straight on", "go straight forward",
             "proceed ahead", "continue forward", "keep on straight")
_DEGREES = {45: "forty five", 90: "ninety", 135: "a hundred and thirty five", 180: "a hundred and eighty"}
_LEAVE = ("exit", "leave", "walk out of", "get out of", "step out of", "go out of", "depart",
          "head out of", "make your exit from", "move out of", "come out of", "get yourself out of",
          "walk out from", "go out from")
_ENTER = ("enter", "go into", "head into", "step into", "step inside", "walk into", "move into",
          "come into", "wander into", "pop into", "slip into", "make your way into", "get into",
          "proceed into", "continue on into", "pass into", "go on into", "head on into",
          "walk on into", "carry on into", "duck into", "go inside")
_ARRIVE = ("you are in {b}", "you enter {b}", "you get to {b}", "you reach {b}", "you're inside {b}",
           "you have entered {b}", "you arrive in {b}", "you step into {b}", "you're in {b}",
           "you've entered {b}", "you find yourself in {b}", "you make it into {b}",
           "you come into {b}", "you get inside {b}", "you have reached {b}", "you walk into {b}")
_ARRIVING = ("entering {b}", "reaching {b}", "arriving in {b}", "getting to {b}", "stepping into {b}",
             "walking into {b}", "coming into {b}", "getting into {b}", "going into {b}",
             "moving into {b}", "heading into {b}")


def metres(n: int, rng: np.random.Generator) -> str:
    """'about three metres', 'more or less 3 meters', 'roughly ten feet', 'a handful of steps'."""
    pick = lambda xs: xs[int(rng.integers(len(xs)))]  # noqa: E731
    if n <= 1:
        return pick(lex.SHORT_DISTANCES)
    if n == 2 and rng.random() < 0.4:
        return pick(("a couple of metres", "a couple of meters", "a few steps", "a couple of yards",
                     "two or so metres", "a few metres", "a short walk", "several steps",
                     "a few strides", "a couple of paces"))
    approx = pick(lex.DISTANCE_APPROX)
    unit = int(rng.integers(14))
    if unit < 4:
        return f"{approx} {number_word(n)} metres"
    if unit < 7:
        return f"{approx} {number_word(n) if rng.random() < 0.6 else n} meters"
    if unit < 8:
        return f"{number_word(n)} metres {pick(('or so', 'or thereabouts', 'give or take', 'roughly'))}"
    if unit < 10:
        return f"{approx} {number_word(int(round(n * 3.28 / 5)) * 5 or 5)} feet"
    if unit < 11:
        return f"{approx} {number_word(int(round(n * 1.09)))} yards"
    return f"{approx} {number_word(int(round(n / 0.75)))} {pick(('steps', 'paces', 'strides'))}"


class ClauseWriterV3(ClauseWriter):
    """Turns a :class:`Route` into v3 clauses (v2's clause kinds and path ranges)."""

    def side(self, d: str) -> str:
        """'on your left', 'to the left', 'on your left-hand side', 'off to the left'."""
        return self.n.pick(lex.SIDES).format(d=d)

    def turn(self, angle: float, imperative: bool = True) -> str:
        """v2's turn phrases and many more; 'turn ninety degrees to the left' when the angle fits."""
        strength = describe_turn(angle)
        if strength == "straight":
            return self.n.pick(_STRAIGHT)
        d = "left" if angle > 0 else "right"
        deg = abs(float(np.rad2deg(angle)))
        nearest = int(round(deg / 45.0)) * 45
        if nearest in _DEGREES and abs(deg - nearest) <= 15 and self.n.chance(0.1):
            if nearest == 180:
                return self.n.pick([f"turn {_DEGREES[180]} degrees", "turn 180 degrees",
                                    f"rotate {_DEGREES[180]} degrees"])
            words = self.n.pick([_DEGREES[nearest], str(nearest)])
            return self.n.pick([f"turn {words} degrees to the {d}", f"rotate {words} degrees {d}",
                                f"turn {d} about {words} degrees", f"make a {words} degree {d} turn"])
        return self.n.pick(_TURNS[strength]).format(d=d)

    def door(self, c: Crossing) -> str:
        """'the door on your left', 'the second doorway to the right', 'the open door ahead'."""
        word = self.n.pick(lex.DOOR_WORDS)
        if c.side == "ahead":
            return self.n.pick([f"the {word} ahead", f"the {word} in front of you",
                                f"the {word} straight ahead", f"the {word} ahead of you",
                                f"the {word} directly ahead", f"the {word} right in front of you",
                                f"the {word} facing you", f"the {word} dead ahead"])
        if c.ordinal >= 2:
            return f"the {ORDINALS[min(c.ordinal, 6)]} {word} {self.side(c.side)}"
        return self.n.pick([f"the {word} {self.side(c.side)}", f"the first {word} {self.side(c.side)}",
                            f"the {word} {self.side(c.side)}"])

    def start(self, route: Route) -> list[Clause]:
        """What the agent faces and how it turns first."""
        out: list[Clause] = []
        move = self.turn(route.start_turn)
        if route.facing is not None and self.n.chance(0.2):
            thing = self.n.obj(route.facing, 0.3)
            if describe_turn(route.start_turn) == "straight":
                imp = self.n.pick([f"walk toward {thing}", f"head towards {thing}",
                                   f"with {thing} in front of you, {move}", f"facing {thing}, {move}",
                                   f"go in the direction of {thing}", f"make your way toward {thing}",
                                   f"move towards {thing}", f"start off toward {thing}"])
            else:
                imp = self.n.pick([f"with {thing} in front of you, {move}", f"facing {thing}, {move}",
                                   f"you start facing {thing}; {move}", f"you are facing {thing}. {move}",
                                   f"you begin facing {thing}; {move}", f"you are now facing {thing}. {move}",
                                   f"you should be looking at {thing}; {move}"])
            out.append(Clause("start", imp, 0, 4))
        elif route.behind is not None and self.n.chance(0.1):
            thing = self.n.obj(route.behind, 0.3)
            out.append(Clause("start", self.n.pick([
                f"with {thing} behind you, {move}", f"with your back to {thing}, {move}",
                f"keeping {thing} at your back, {move}", f"with {thing} at your back, {move}",
                f"your back is to {thing}; {move}"]), 0, 4))
        elif describe_turn(route.start_turn) != "straight" or self.n.chance(0.3):
            out.append(Clause("start", self.n.pick(lex.OPENERS) + move, 0, 4))
        return out

    def passing(self, p: Passed, route: Route) -> Clause:
        """'walk past the sofa on your left', 'squeeze past the bed', 'keep the couch to your right'."""
        thing = self.n.obj(p.obj, 0.15)
        verbs = lex.PASS_VERBS + (lex.TIGHT_PASS_VERBS if p.gap < TIGHT_GAP else ())
        verb = self.n.pick(verbs)
        side = self.side(p.side)
        imp = self.n.pick([f"{verb} {thing} {side}", f"{verb} {thing}",
                           f"{verb} {thing}, keeping it {side}", f"{verb} {thing} {side}",
                           f"keep {thing} {side}", f"{verb} {thing}, which is {side}",
                           f"{verb} {thing}, leaving it {side}", f"{verb} {thing} with it {side}"])
        until = self.n.pick(lex.UNTIL).format(x=thing)
        walk = self.n.pick(lex.WALK_VERBS)
        imp = self.n.pick([imp] * 6 + [f"you will see {thing} {side}; {verb} it", f"{walk} {until}",
                                        f"{walk} {until} {side}", f"there is {thing} {side}; {verb} it",
                                        f"{verb} {thing}, which will be {side}",
                                        f"you'll pass {thing} {side}", f"look for {thing} {side} and {verb} it",
                                        f"{thing} will be {side} as you {verb} it"])
        state = self.n.pick([f"you pass {thing}", f"you have passed {thing}", f"you are past {thing}",
                             f"you've gone past {thing}", f"you get past {thing}", f"you walk by {thing}",
                             f"you see {thing} {side}", f"you've passed {thing}", f"you're beside {thing}",
                             f"you reach {thing}", f"you're level with {thing}", f"you're alongside {thing}",
                             f"you've walked past {thing}", f"you come up on {thing}", f"you're by {thing}"])
        gerund = self.n.pick([f"passing {thing}", f"walking past {thing}", f"going by {thing}",
                              f"getting past {thing}", f"moving past {thing}", f"walking by {thing}",
                              f"heading past {thing}", f"going past {thing}", f"clearing {thing}"])
        return Clause("pass", imp, max(0, p.index - 4), p.index, state, optional=True, gerund=gerund)

    def between(self, pair: tuple[Passed, Passed]) -> Clause:
        """'walk between the two beds', 'thread your way between the sofa and the coffee table'."""
        a, b = pair
        verb = self.n.pick(["walk", "go", "pass", "head", "squeeze", "move", "continue", "step",
                            "thread your way", "make your way", "slip", "cut", "proceed", "weave"])
        if a.obj.category == b.obj.category:
            thing = f"the two {plural(self.n.object_word(a.obj.category))}"
        else:
            thing = f"{self.n.obj(a.obj, 0.3)} and {self.n.obj(b.obj, 0.3)}"
        i = min(a.index, b.index)
        imp = self.n.pick([f"{verb} between {thing}", f"{verb} through the gap between {thing}",
                           f"{verb} in between {thing}", f"{verb} between {thing}"])
        return Clause("between", imp, max(0, i - 4), max(a.index, b.index),
                      self.n.pick([f"you are between {thing}", f"you're in between {thing}"]), optional=True)

    def inner_turn(self, index: int, angle: float, since: int, route: Route, leg: Leg) -> Clause:
        """'after about three metres, turn left', 'pivot right at the bed'."""
        move = self.turn(angle)
        dist = int(round(route.distance(since, index)))
        near = [p for p in leg.passes if abs(p.index - index) <= 4]
        walk = self.n.pick(lex.WALK_VERBS)
        if near and self.n.chance(0.5):
            thing = self.n.obj(near[0].obj, 0.3)
            imp = self.n.pick([f"{move} at {thing}", f"{walk} {self.n.pick(lex.UNTIL).format(x=thing)}, then {move}",
                               f"{move} when you get to {thing}", f"{move} by {thing}",
                               f"{move} once you reach {thing}", f"{move} as you come to {thing}",
                               f"{move} just past {thing}", f"{move} level with {thing}"])
        elif dist >= 2 and self.n.chance(0.7):
            m = metres(dist, self.rng)
            imp = self.n.pick([f"after {m}, {move}", f"{walk} {m} and {move}", f"{move} after {m}",
                               f"{walk} for {m}, then {move}", f"go on for {m} before you {move}",
                               f"{walk} {m}; {move}"])
        else:
            imp = move
        return Clause("turn", imp, since, index)

    def crossing(self, c: Crossing, prev: Leg, leg: Leg, first: bool, last: bool) -> Clause:
        """Leave one room and enter the next, through a door seen ahead or to one side."""
        pick, chance = self.n.pick, self.n.chance
        a, b = self.n.room(prev.room_id), self.n.room(leg.room_id)
        turning = describe_turn(c.turn) != "straight" and chance(0.8)
        turned = self.turn(c.turn)
        walk = pick(lex.WALK_VERBS) + pick(lex.MANNER)
        enter = pick(_ENTER)
        with_door = chance(0.5 if c.ordinal >= 2 else 0.2 if c.side == "ahead" else 0.35)
        door = self.door(c)
        through = pick(["through", "through", "via", "by way of", "out through"])
        if with_door and turning:
            options = [f"go {through} {door} and {turned}", f"take {door}, then {turned}",
                       f"{walk} {through} {door} and {turned} into {b}", f"use {door} and {turned}",
                       f"pass {through} {door} and {turned}", f"head {through} {door}, then {turned}",
                       f"exit {through} {door} and {turned}"]
        elif with_door and c.side in ("left", "right") and chance(0.3):
            nxt = pick(["room", "next room", "room", "doorway", "space"]) if c.ordinal < 2 else "room"
            side = self.side(c.side)
            options = [f"go into the {nxt} {side}", f"enter the {nxt} {side}", f"head into the {nxt} {side}",
                       f"duck into the {nxt} {side}", f"turn into the {nxt} {side}",
                       f"step into the {nxt} {side}", f"pop into the {nxt} {side}"]
        elif with_door:
            options = [f"go {through} {door} into {b}", f"take {door} into {b}", f"take {door}",
                       f"{walk} {through} {door} to {b}", f"use {door}", f"go {through} {door}",
                       f"go out {door} and into {b}", f"{enter} {b} {through} {door}",
                       f"pass {through} {door}", f"head for {door} and go through",
                       f"make for {door}", f"aim for {door} and {enter} {b}"]
        elif turning:
            hedge = pick(lex.HEDGES)
            options = [f"{turned} into {b}", f"{turned} and {enter} {b}", f"{turned} to {b}",
                       f"{enter} {b} and {turned}", f"{hedge}{turned} into {b}",
                       f"{turned}, then {enter} {b}", f"{turned} and {walk} into {b}"]
        else:
            options = [f"{enter} {b}", f"{walk} into {b}", f"{walk} to {b}", f"{enter} {b}",
                       f"continue straight into {b}", f"{pick(lex.WALK_VERBS)} straight into {b}",
                       f"{walk} {pick(lex.UNTIL).format(x=b)}", f"keep going into {b}",
                       f"carry on into {b}", f"{walk} on into {b}", f"{walk} over to {b}"]
        if first and chance(0.5):
            leave = pick(_LEAVE)
            options = [f"{leave} {a}" + (f" and {turned}" if turning else ""),
                       f"{leave} {a} {through} {door}" if with_door else f"{leave} {a}"]
            if turning:
                options += [f"{leave} {a}, then {turned}", f"{leave} {a} and then {turned}"]
        if self.n.types[leg.room_id] == "hallway" and not last and chance(0.3):
            hall = pick(["hall", "hallway", "corridor", "passage", "passageway", "hall area"])
            options = [f"exit into the {hall}", f"step out into {b}", f"go out into the {hall}",
                       f"come out into the {hall}", f"head out into {b}"]
        imp = pick(options)
        state = pick([s.format(b=b) for s in _ARRIVE] + ([f"you are through {door}",
                                                          f"you've gone through {door}"] if with_door else []))
        gerund = pick(_ARRIVING).format(b=b)
        return Clause("cross", imp, max(prev.start, prev.end - 4), min(leg.end, leg.start + 4), state,
                      gerund=gerund)

    def through_to(self, prev: Leg, leg: Leg, nxt: Leg) -> Clause:
        """'walk through the dining room into the kitchen' for two crossings in one clause."""
        b, c = self.n.room(leg.room_id), self.n.room(nxt.room_id)
        walk = self.n.pick(lex.WALK_VERBS)
        imp = self.n.pick([f"{walk} through {b} into {c}", f"cross {b} to {c}", f"go through {b} and into {c}",
                           f"pass through {b} to reach {c}", f"{walk} across {b} and on into {c}",
                           f"cut through {b} into {c}", f"traverse {b} and {self.n.pick(_ENTER)} {c}",
                           f"{walk} straight through {b} to {c}", f"go by way of {b} into {c}",
                           f"head through {b}, then into {c}", f"move through {b} and on to {c}"])
        state = self.n.pick([f"you are in {c}", f"you reach {c}", f"you get to {c}",
                             f"you've made it to {c}", f"you arrive in {c}"])
        return Clause("through", imp, max(prev.start, prev.end - 4), min(nxt.end, nxt.start + 4), state)

    def along(self, leg: Leg, route: Route) -> Clause | None:
        """'walk down the hall', 'follow the corridor all the way to the end', 'cross the den'."""
        if leg.length < 2.0:
            return None
        if self.n.types[leg.room_id] == "hallway":
            hall = self.n.pick(["hall", "hallway", "corridor", "passage", "passageway", "hall way"])
            verb = self.n.pick(["walk", "go", "head", "continue", "move", "keep walking", "proceed",
                                "travel", "make your way", "carry on", "keep going", "stroll"])
            imp = self.n.pick([f"{verb} down the {hall}", f"{verb} along the {hall}", f"follow the {hall}",
                               f"{verb} up the {hall}", f"{verb} the length of the {hall}",
                               f"{verb} through the {hall}", f"follow the {hall} along",
                               f"{verb} forward along the {hall}"])
            if self._to_end(leg, route) and self.n.chance(0.6):
                imp = self.n.pick([f"{verb} to the end of the {hall}", f"follow the {hall} all the way to the end",
                                   f"{verb} all the way down the {hall}", f"{verb} to the far end of the {hall}",
                                   f"{verb} down to the end of the {hall}"])
            return Clause("along", imp, leg.start, leg.end, f"you are at the end of the {hall}"
                          if self._to_end(leg, route) else None)
        if not leg.passes and not leg.turns and leg.exit is not None and self.n.chance(0.2):
            room = self.n.room(leg.room_id)
            return Clause("along", self.n.pick([f"walk through {room}", f"cross {room}", f"go across {room}",
                                                f"{self.n.pick(lex.WALK_VERBS)} through {room}",
                                                f"pass through {room}", f"traverse {room}",
                                                f"make your way across {room}", f"cut across {room}"]),
                          leg.start, leg.end, optional=True)
        return None

    def rug(self, leg: Leg) -> Clause | None:
        """'walk across the rug' when the path crosses one."""
        if not leg.crossed_rugs:
            return None
        r = self.n.obj(leg.crossed_rugs[0])
        return Clause("rug", self.n.pick([f"walk across {r}", f"cross {r}", f"walk over {r}", f"step over {r}",
                                          f"step onto {r}", f"go over {r}", f"walk on {r}",
                                          f"cross over {r}", f"step across {r}"]),
                      leg.start, leg.end, optional=True)

    def stop(self, route: Route, leg: Leg, since: int, end: int, name_room: bool = False) -> Clause:
        """Where to stop: 'halt beside the fridge', "you'll be done by the fridge", "that's your destination"."""
        pick = self.n.pick
        goal = self.n.obj(route.goal, 0.2)
        prep, verb = pick(lex.STOP_PREPS), pick(lex.STOP_VERBS)
        room = self.n.room(leg.room_id) if name_room or self.n.chance(0.12) else None
        where = f" in {room}" if room else ""
        if name_room:
            return Clause("stop", pick([
                f"{verb} {prep} {goal}{where}", f"go to {room} and {verb} {prep} {goal}",
                f"{pick(lex.WALK_VERBS)} into {room} and {verb} {prep} {goal}",
                f"your goal is {goal}{where}", f"wait {prep} {goal}{where}",
                f"enter {room} and stop {prep} {goal}", f"finish {prep} {goal}{where}",
                f"{pick(_ENTER)} {room} and {verb} {prep} {goal}",
                f"in {room}, {verb} {prep} {goal}", f"find {goal}{where} and {verb} {prep} it"]),
                leg.start, end)
        spot = pick(lex.GOAL_SPOTS)
        options = [f"{verb} {prep} {goal}{where}", f"{verb} {prep} {goal}",
                   f"{verb} at {spot} {prep} {goal}", f"find {spot} {prep} {goal} and {verb} there",
                   f"your target is {spot} {prep} {goal}", f"{verb} once you're {prep} {goal}",
                   f"you're done when you reach {goal}", f"your goal is {goal}{where}",
                   f"stop once you get to {goal}", f"you should end up {prep} {goal}",
                   f"{goal} is your destination", f"finish {prep} {goal}",
                   f"wait {prep} {goal}{where}", f"stop when you reach {goal}",
                   f"that's it, {verb} {prep} {goal}", f"you are done {prep} {goal}",
                   pick(lex.STOP_STATEMENTS).format(p=prep, g=goal),
                   pick(lex.STOP_STATEMENTS).format(p=prep, g=goal),
                   f"{verb} as soon as you're {prep} {goal}", f"head for {goal} and {verb} {prep} it"]
        side = route.goal_side
        if side in ("left", "right"):
            options += [f"{verb} with {goal} {self.side(side)}", f"stop when {goal} is {self.side(side)}",
                        f"{verb} {prep} {goal} {self.side(side)}", f"{verb} once {goal} is {self.side(side)}"]
        elif side == "ahead":
            options += [f"{verb} in front of {goal}", f"{verb} facing {goal}",
                        f"{verb} when {goal} is right in front of you", f"{verb} just short of {goal}",
                        f"{verb} when you're facing {goal}", f"{verb} with {goal} straight ahead"]
        dist = int(round(route.distance(since, end)))
        if dist >= 2 and self.n.chance(0.15):
            walk = pick(lex.WALK_VERBS)
            options = [f"{walk} {metres(dist, self.rng)} and {o}" for o in options[:2]]
        imp = pick(options)
        if imp.split()[0] in {v.split()[0] for v in lex.STOP_VERBS} | {"wait", "stop", "finish"}:
            imp = pick(lex.ADVERB_PREFIX) + imp
        return Clause("stop", imp, since, end)
