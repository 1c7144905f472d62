"""Reflection memory: the paper's score, refresh of identical memories, forgetting, retrieval, files."""

from __future__ import annotations

import numpy as np
import pytest

from agents.cog_ga.embeddings import HashEmbedder, MiniLMEmbedder
from agents.cog_ga.memory import MemoryStream, optimal_distance


def _stream(**kw):
    return MemoryStream(HashEmbedder(), delta=1.0, **kw)


def test_score_formula_and_refresh():
    s = _stream()
    a = s.add("went to the kitchen: good", "go kitchen choose kitchen", 1.0, 0.5)
    s.tick()
    s.tick()  # T = 3
    b = s.add("went to the bedroom: bad", "go kitchen choose bedroom", -1.0, 2.5)
    assert s.score(a) == pytest.approx(abs(0.5 - 1) / 1 + 1 / 3 + 1 / 1)
    assert s.score(b) == pytest.approx(abs(2.5 - 1) / 1 + 3 / 3 + 1 / 1)
    s.tick()
    again = s.add("went to the kitchen: good", "go kitchen choose kitchen", 1.0, 0.7)
    assert again is a and len(s) == 2 and (a.t_m, a.r_m) == (4, 2) and a.d_m == pytest.approx(0.6)


def test_forgetting_drops_the_bottom_tenth():
    s = _stream(capacity=1000)
    for i in range(20):
        s.add(f"memory {i}", f"key {i}", 1.0, 1.0 + (0.05 if i < 2 else 1.0))  # two near-threshold ones
    dropped = s.forget()
    assert len(dropped) == 2 and {m.text for m in dropped} == {"memory 0", "memory 1"}
    assert len(s) == 18


def test_capacity_triggers_forgetting():
    s = _stream(capacity=10)
    for i in range(11):
        s.add(f"m{i}", f"k{i}", 1.0, float(i))
    assert len(s) == 10


def test_retrieval_and_option_values():
    s = _stream()
    s.add("kitchen good", "goal go to the kitchen choice waypoint Is kitchen", 1.0, 0.3)
    s.add("bathroom bad", "goal go to the kitchen choice waypoint Is bathroom", -1.0, 3.0)
    top = s.retrieve("goal go to the kitchen choice waypoint Is kitchen", k=1)
    assert top[0][0].text == "kitchen good"
    v = s.option_values(["goal go to the kitchen choice waypoint Is kitchen",
                         "goal go to the kitchen choice waypoint Is bathroom"], k=1, min_similarity=0.0)
    assert v[0] > 0 > v[1]


def test_read_only_and_save_load(tmp_path):
    s = _stream()
    s.add("a", "ka", 1.0, 0.2)
    path = s.save(tmp_path / "m.json")
    ro = MemoryStream.load(path, HashEmbedder())
    assert ro.read_only and ro.add("b", "kb", 1.0, 0.1) is None and len(ro) == 1
    with pytest.raises(FileNotFoundError, match="train_cog_ga_memory"):
        MemoryStream.load(tmp_path / "missing.json", HashEmbedder())
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ValueError, match="not a reflection memory"):
        MemoryStream.load(tmp_path / "bad.json", HashEmbedder())


def test_optimal_distance_is_zero_on_the_reference_and_grows_off_it():
    ref = np.stack([np.linspace(0, 5, 21), np.zeros(21)], axis=1)
    assert optimal_distance(ref[[0, 8]], ref) == pytest.approx(0.0)  # a 2 m step along it
    off = ref[[4, 12]] + [0.0, 1.0]  # the same step 1 m to the side
    assert optimal_distance(off, ref) == pytest.approx(1.0, abs=0.05)
    back = ref[[12, 4]]  # walking it backwards is still far from the reference order
    assert optimal_distance(back, ref) > 0.5


def test_minilm_embeddings_are_real_and_offline():
    e = MiniLMEmbedder()
    v = e.encode(["go to the kitchen", "walk into the kitchen", "the bathtub is blue"])
    assert v.shape == (3, 384)
    assert v[0] @ v[1] > v[0] @ v[2] + 0.2
