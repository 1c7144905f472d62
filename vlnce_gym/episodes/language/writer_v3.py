"""Instruction generator v3: v2's composer with v3's words, and the slips people make when typing.

The route analysis, the clauses chosen, their order, the omissions and the sentence shapes are
v2's (:class:`~vlnce_gym.episodes.language.writer.InstructionWriterV2`), so each kept clause's
text is still a span of the instruction and ``info`` gets the aligned sub-instructions and their
path ranges. v3 swaps in larger word lists (lexicon_v3.py, names_v3.py, clauses_v3.py) and,
now and then, a typo or a dropped article in a clause, as annotators write: a typo never touches
a side, a room, an object, a colour or a number, so the route the text describes is unchanged.
"""

from __future__ import annotations

import re

import numpy as np

from vlnce_gym.episodes.language import lexicon_v3 as lex
from vlnce_gym.episodes.language.clauses_v3 import _ENTER, _LEAVE, _STRAIGHT, _TURNS, ClauseWriterV3
from vlnce_gym.episodes.language.lexicon import NUMBER_WORDS, ORDINALS, TENS
from vlnce_gym.episodes.language.names_v3 import NamerV3
from vlnce_gym.episodes.language.writer import _IMPERATIVE, InstructionWriterV2

TYPO_RATE = 0.035  # per clause: one misspelt word
DROP_RATE = 0.03  # per clause: one dropped "the" or "your"
# Misspellings people make; the rest are a swapped, dropped or doubled letter.
COMMON_TYPOS = {"through": ("thru", "throught", "trough"), "until": ("untill", "til"),
                "towards": ("towords", "toward"), "walk": ("wlak", "walkk"), "the": ("teh", "th"),
                "continue": ("contiue", "continu"), "straight": ("strait", "staight"),
                "proceed": ("procede", "proceeed"), "entrance": ("entrence",),
                "there": ("ther",), "your": ("youre", "yor"), "past": ("passed",),
                "until you": ("untill you",), "reach": ("reech",), "between": ("betwen", "beetween"),
                "doorway": ("door way", "doorwa"), "finally": ("finaly",), "carefully": ("carefuly",),
                "immediately": ("immediatly",), "approximately": ("aproximately", "approximatly")}


def _first_words(phrases) -> set[str]:
    return {p.split()[0] for p in phrases if p.strip()}


def _protected() -> set[str]:
    """Words a typo must not touch: sides, turns, rooms, objects, colours, numbers, ordinals."""
    words = {"left", "right", "ahead", "around", "back", "behind", "front", "degrees", "metres",
             "meters", "feet", "yards", "steps", "paces", "strides", "stop", "wait", "halt",
             "door", "doors", "doorway", "hall", "hallway", "corridor", "second", "third"}
    for table in (lex.ROOM_NAMES, lex.OBJECT_NAMES, lex.COLOR_WORDS):
        words |= {w for names in table.values() for n in names for w in re.findall(r"[a-z]+", n)}
    words |= set(NUMBER_WORDS) | set(ORDINALS) | set(TENS.values())
    return words


PROTECTED = frozenset(_protected())
_WORD = re.compile(r"[a-z]{4,}")


def typo(text: str, rng: np.random.Generator) -> str:
    """One word of ``text`` misspelt (never a word of :data:`PROTECTED`); unchanged if none fits."""
    found = [m for m in _WORD.finditer(text) if m.group() not in PROTECTED]
    common = [(m.start(), m.end(), k) for k in COMMON_TYPOS
              for m in re.finditer(rf"\b{re.escape(k)}\b", text)]
    if common and rng.random() < 0.4:
        a, b, k = common[int(rng.integers(len(common)))]
        options = COMMON_TYPOS[k]
        return text[:a] + options[int(rng.integers(len(options)))] + text[b:]
    if not found:
        return text
    m = found[int(rng.integers(len(found)))]
    w, i = m.group(), int(rng.integers(1, len(m.group()) - 2))
    kind = int(rng.integers(3))
    if kind == 0:
        bad = w[:i] + w[i + 1] + w[i] + w[i + 2:]  # swapped letters
    elif kind == 1:
        bad = w[:i] + w[i + 1:]  # dropped letter
    else:
        bad = w[:i] + w[i] + w[i:]  # doubled letter
    return text[:m.start()] + bad + text[m.end():]


def drop_word(text: str, rng: np.random.Generator) -> str:
    """``text`` with one 'the ' or 'your ' left out ('walk past sofa', 'on left'); else unchanged."""
    spots = [m for m in re.finditer(r"\b(?:the|your) ", text)]
    if not spots:
        return text
    m = spots[int(rng.integers(len(spots)))]
    return text[:m.start()] + text[m.end():]


class InstructionWriterV3(InstructionWriterV2):
    """Writes v3 instructions for paths in one house (see the module docstring)."""

    chain = lex.CHAIN
    stop_join = lex.STOP_JOIN
    once = lex.ONCE
    once_gerund = lex.ONCE_GERUND
    imperative = frozenset(_IMPERATIVE | _first_words(lex.WALK_VERBS) | _first_words(lex.PASS_VERBS)
                           | _first_words(_ENTER) | _first_words(_LEAVE) | _first_words(_STRAIGHT)
                           | {w for v in _TURNS.values() for w in _first_words(v)} - {"you", "face"})
    restate = lex.RESTATE
    fillers = lex.FILLERS
    polite = lex.POLITE
    closings = lex.CLOSINGS
    clause_limits = (4, 3)  # v3's longer wording would make v2's long routes 35+ words
    namer_class = NamerV3
    clause_writer_class = ClauseWriterV3

    def style(self, clause_text: str) -> str:
        """The clause with, now and then, one typo or one dropped article."""
        r = self.rng.random()
        if r < TYPO_RATE:
            return typo(clause_text, self.rng)
        if r < TYPO_RATE + DROP_RATE:
            return drop_word(clause_text, self.rng)
        return clause_text
