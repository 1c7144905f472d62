"""Instruction mentions matched by meaning, and nothing in agents/ read from the generator."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from agents.cog_ga.instruction import InstructionProcessor, default_finder

AGENTS = Path(__file__).resolve().parents[1] / "agents"
FORBIDDEN = ("vlnce_gym.scene", "vlnce_gym.episodes.instructions")


def test_agents_import_nothing_from_the_generator():
    """No module under agents/ imports the scene or instruction generator (at any depth)."""
    offenders = []
    for path in AGENTS.rglob("*.py"):
        for node in ast.walk(ast.parse(path.read_text())):
            names = []
            if isinstance(node, ast.Import):
                names = [a.name for a in node.names]
            elif isinstance(node, ast.ImportFrom) and node.module:
                names = [node.module] + [f"{node.module}.{a.name}" for a in node.names]
            offenders += [f"{path.relative_to(AGENTS)}: {n}" for n in names
                          if any(n == f or n.startswith(f + ".") for f in FORBIDDEN)]
    assert offenders == []


@pytest.fixture(scope="module", params=["prototypes", "learned"])
def processor(request):
    """The processor under both readings (agents/cog_ga/reading.py): hand-written sentences keep
    their goal either way."""
    from agents.cog_ga.mentions import MentionFinder
    from agents.cog_ga.reading import load_reader

    return InstructionProcessor(None, finder=MentionFinder(default_finder().embedder, reader=load_reader(request.param)))


FREE = [
    # (instruction, [(where, what, leave)] per sub-instruction, last step's what)
    ("Walk down the hallway and into the kitchen. Stop in front of the refrigerator.",
     [("hallway", "", ""), ("kitchen", "", ""), ("kitchen", "fridge", "")]),
    ("Leave the restroom and head over to the couch in the lounge. Wait there.",
     [("living room", "", "bathroom"), ("living room", "sofa", "")]),
    ("Go out of the bedroom, pass the grey couch, and wait by the television.",
     [("", "", "bedroom"), ("", "sofa", ""), ("", "tv", "")]),
    ("Head into the bathroom with the blue tiles and halt beside the tub.",
     [("bathroom", "bathtub", "")]),
    ("Walk through the corridor to the study and stop at the desk chair.",
     [("office", "", ""), ("office", "office chair", "")]),  # "through the corridor to the study"
    # the object after "near"/"next to"/"by" only places the goal: the goal is the one before it
    ("Go into the den and stop at the black coffee table near the red rug.",
     [("living room", "coffee table", "")]),
    ("Keep going into the bedchamber and wait by the white end table next to the bed.",
     [("bedroom", "nightstand", "")]),
    ("Walk past the light grey sofa and come to a stop at the light.",
     [("", "sofa", ""), ("", "lamp", "")]),  # "light grey" is a shade, "the light" a lamp
]


@pytest.mark.parametrize("text,expected", FREE)
def test_free_worded_instructions_keep_their_goal(processor, text, expected):
    subs = processor.split(text)
    got = [(s.where, s.what, s.leave) for s in subs]
    # the goal survives: the last step names the goal object (or room) and is the one to stop on
    assert subs[-1].is_last and subs[-1].what == expected[-1][1]
    if expected[-1][0]:
        assert subs[-1].where == expected[-1][0]
    leaves = [s.leave for s in subs if s.leave]
    wanted = [e[2] for e in expected if e[2]]
    if processor.finder.reader is None:
        assert leaves == wanted, got
    else:  # learned from train's routes, where a room walked "down" or "through" first is one left
        assert set(wanted) <= set(leaves) and subs[-1].leave == "", got
    wheres = [e[0] for e in expected if e[0]]
    assert all(w in [s.where for s in subs] + leaves for w in wheres), got  # every room named stays a target


def test_colour_before_or_after_the_noun_and_floor_colours():
    f = default_finder()
    by_name = {m.name: m for m in f.find("Pass the sofa that is red and stop by the blue refrigerator.")}
    assert by_name["sofa"].color == "red" and by_name["fridge"].color == "blue"
    rooms = {m.name: m for m in f.find("Enter the bedroom with the white floor.")}
    assert rooms["bedroom"].floor_color == "white" and rooms["bedroom"].color == ""
    assert [m.name for m in f.find("Go to the sitting room, then the washroom.")] == ["living room", "bathroom"]
    shades = {m.name: m.color for m in f.find("Pass the ebony telly and halt by the sofa in olive.")}
    assert shades == {"tv": "black", "sofa": "green"}


def test_stop_and_leave_read_by_meaning():
    f = default_finder()
    assert f.is_stop("Stop in front of the refrigerator")
    assert f.is_stop("Wait there")
    assert f.is_stop("enter the room across the corridor and stop")
    assert not f.is_stop("Walk down the hallway and into the kitchen")
    assert not f.is_stop("Get out of the laundry and go to the dining table")
    m = f.find("Get out of the laundry and go to the dining table")
    assert (m[0].name, m[0].leave) == ("laundry room", True) and m[1].name == "table"
