"""The learned instruction reading (agents/cog_ga/reading.py): the goal object, the rooms left and
the learned synonyms, against the prototypes it replaces; fitting it on a slice of train."""

from __future__ import annotations

import json

import numpy as np
import pytest

from agents.cog_ga.embeddings import make_embedder
from agents.cog_ga.instruction import InstructionProcessor, default_finder
from agents.cog_ga.mentions import MentionFinder
from agents.cog_ga.reading import READING, Reader, load_reader


@pytest.fixture(scope="module")
def learned():
    return InstructionProcessor(None, finder=MentionFinder(default_finder().embedder, reader=Reader.load()))


def test_turning_left_into_a_room_enters_it(learned):
    """"left" is also the past of "leave": the prototypes read "turn left into the kitchen" as
    leaving it (and the step done at once); the learned reading enters it."""
    text = "Turn left into the kitchen"
    assert [(m.name, m.leave) for m in default_finder().find(text)] == [("kitchen", True)]
    assert [(m.name, m.leave) for m in learned.finder.find(text)] == [("kitchen", False)]
    assert [(m.name, m.leave) for m in learned.finder.find("Walk out of the kitchen")] == [("kitchen", True)]
    sub = learned.split("Turn left into the kitchen and wait by the sink.")[0]
    assert (sub.where, sub.leave) == ("kitchen", "")


def test_the_learned_goal_beats_the_last_object_named_on_unseen_instructions(learned):
    """Generated val_unseen instructions (houses and episodes the reader never saw): the last
    step's target is the goal category more often with the learned reading."""
    from vlnce_gym.episodes.splits import EpisodeSource

    src = EpisodeSource("val_unseen")
    plain = InstructionProcessor(None, finder=default_finder())
    hits = {"plain": 0, "learned": 0}
    for i in range(60):
        e = src[i]
        goal = e.info["goal_object"]["category"]
        hits["plain"] += plain.split(e.instruction_text)[-1].what == goal
        hits["learned"] += learned.split(e.instruction_text)[-1].what == goal
    assert hits["learned"] > hits["plain"], hits
    # words the synonym list lacks, learned on train: the goal survives
    assert learned.split("Halt next to the hotplate and that is your target.")[-1].what == "stove"
    assert learned.split("Finally stop and you get to the toilet seat.")[-1].what == "toilet"
    assert plain.split("Finally stop and you get to the toilet seat.")[-1].what == "chair"


def test_learned_synonyms_are_train_phrases_that_name_objects(learned):
    reader = learned.finder.reader
    assert reader.synonyms, "the shipped reader learned no synonyms"
    for phrase, category in list(reader.synonyms.items())[:20]:
        found = [m.name for m in learned.finder.find(f"stop at the {phrase}") if m.kind == "object"]
        assert found[-1:] == [category], (phrase, found)


def test_the_reader_is_used_only_with_its_embedder():
    reader = Reader.load()
    assert reader.embedder_name == "MiniLMEmbedder"
    assert MentionFinder(make_embedder("hash"), reader=reader).reader is None
    assert load_reader("prototypes") is None


def test_a_broken_reader_file_says_how_to_fix_it(tmp_path):
    bad = tmp_path / "reading.json"
    bad.write_text("{}")
    with pytest.raises(ValueError, match="fit_reading"):
        Reader.load(bad)
    data = json.loads(READING.read_text())
    data["goal"] = data["goal"][:-1]
    bad.write_text(json.dumps(data))
    with pytest.raises(ValueError, match="fit it again"):
        Reader.load(bad)


def test_fit_on_a_train_slice_writes_a_reader_the_agent_loads(tmp_path):
    from agents.cog_ga.agent import CogGAAgent
    from scripts.fit_reading import main

    out = tmp_path / "reading.json"
    assert main(["--episodes", "40", "--min-count", "2", "--out", str(out)]) == 0
    reader = Reader.load(out)
    assert reader.fitted_on["episodes"] == [0, 40] and reader.fitted_on["goal_rows"] > 40
    assert np.any(reader.goal_weights != 0) and np.any(reader.leave_weights != 0)
    assert out in CogGAAgent.weight_files({"reading": str(out)})
    assert READING in CogGAAgent.weight_files({}) and READING not in CogGAAgent.weight_files({"reading": "prototypes"})
