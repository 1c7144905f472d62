"""The learned room classifier: features, fitting, the 'unknown' confidence, the file, the describer."""

from __future__ import annotations

import numpy as np
import pytest

from agents.cog_ga.room_model import RoomClassifier, RoomModel, choose_threshold, feature_names, features, fit

CATS = ("bed", "sink", "door")


def test_features_place_objects_before_and_beyond_the_end():
    x = features([(0.5, "sink"), (2.6, "bed"), (2.0, "door")], 2.5, np.array([1.0, 3.0, 6.0]), CATS)
    names = feature_names(CATS)
    on = {n for n, v in zip(names, x) if ":" in n and v}
    assert on == {"sink:before", "bed:beyond", "door:beyond"}
    assert x[names.index("door_before")] == 1.0 and x[names.index("bias")] == 1.0
    assert x[names.index("depth_median")] == pytest.approx(0.5)


def test_fit_learns_a_separable_mapping_and_the_threshold_keeps_confident_names():
    rng = np.random.default_rng(0)
    y = rng.integers(0, 2, 200)
    x = np.c_[np.eye(2)[y] + 0.1 * rng.standard_normal((200, 2)), np.ones(200)]
    clf = RoomClassifier(fit(x, y, 2, l2=0.0), ["bedroom", "bathroom"], 0.5)
    assert np.mean([clf.probabilities(v).argmax() == k for v, k in zip(x, y)]) > 0.97
    assert clf.room(np.array([1.0, 0.0, 1.0]))[0] == "bedroom"
    assert RoomClassifier(clf.weights, clf.rooms, 1.01).room(x[0])[0] == "unknown"
    # confident and right: named; a coin flip: the threshold rises above it
    probs = np.array([[0.9, 0.1], [0.55, 0.45], [0.55, 0.45]])
    assert 0.55 < choose_threshold(probs, np.array([0, 1, 1])) <= 0.9


def test_model_file_round_trip_and_clear_errors(tmp_path):
    from agents.cog_ga.describer import OBJECT_NAMES, ROOM_NAMES, SemanticDescriber

    names = feature_names(OBJECT_NAMES)
    w = np.zeros((len(ROOM_NAMES), 2 * len(names)))  # the candidate's: its direction, then the agent's place
    w[list(ROOM_NAMES).index("kitchen"), names.index("bias")] = 5.0
    part = RoomClassifier(w, list(ROOM_NAMES), 0.5)
    here = RoomClassifier(w[:, :len(names)], list(ROOM_NAMES), 0.5)
    RoomModel(names, part, here, {"split": "train"}).save(tmp_path / "m.json")
    back = RoomModel.load(tmp_path / "m.json")
    assert back.candidate.weights.shape == w.shape and back.fitted_on == {"split": "train"}
    RoomModel(names, here, here, {}).save(tmp_path / "narrow.json")
    with pytest.raises(ValueError, match="shape"):
        RoomModel.load(tmp_path / "narrow.json")
    describer = SemanticDescriber(rooms=str(tmp_path / "m.json"))
    sem = np.zeros((4, 8, 8), np.int32)
    obs = {"semantic": sem, "depth": np.full((4, 8, 8, 1), 2.0, np.float32), "rgb": np.zeros((4, 8, 8, 3), np.uint8),
           "candidates": np.array([[0.0, 2.0, 1.0]])}
    assert [d.room for d in describer.describe(obs)] == ["kitchen"] and describer.describe_here(obs).room == "kitchen"
    given = describer.describe(obs, describer.describe_here(obs))  # the agent hands its own place over
    assert [(d.room, d.features.tolist()) for d in given] == [(d.room, d.features.tolist()) for d in describer.describe(obs)]
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(ValueError, match="fit_room_model"):
        RoomModel.load(tmp_path / "bad.json")
    f = len(names) - 1
    RoomModel(names[:-1], RoomClassifier(w[:, :2 * f], list(ROOM_NAMES), 0.5), RoomClassifier(w[:, :f], list(ROOM_NAMES), 0.5),
              {}).save(tmp_path / "old.json")
    with pytest.raises(ValueError, match="fit it again"):
        SemanticDescriber(rooms=str(tmp_path / "old.json"))


def test_fit_script_fits_on_train_only_and_writes_a_model_the_agent_loads(tmp_path, capsys):
    from scripts import fit_room_model

    assert fit_room_model.main(["--split", "val_unseen", "--out", str(tmp_path / "no.json"), "--quiet"]) == 2
    assert "train split only" in capsys.readouterr().err and not (tmp_path / "no.json").exists()
    out = tmp_path / "m.json"
    assert fit_room_model.main(["--episodes", "3", "--steps", "2", "--resolution", "32", "--out", str(out), "--quiet"]) == 0
    model = RoomModel.load(out)
    report = model.fitted_on["report"]["candidate"]
    assert report["rows"] > report["held_out_rows"] > 0 and set(report["learned"]) == {"right", "wrong", "unknown"}
    from agents.cog_ga.agent import CogGAAgent

    agent = CogGAAgent(llm="scripted", planner="rules", rooms=str(out), cache=None, embedder="hash")
    assert agent.describer.room_model.candidate.threshold == model.candidate.threshold
    assert str(out) in map(str, CogGAAgent.weight_files({"rooms": str(out)}))
