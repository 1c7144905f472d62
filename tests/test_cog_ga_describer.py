"""Scene describer: directions, room inference from objects, descriptions from hand-made views."""

from __future__ import annotations

import numpy as np

from agents.cog_ga.describer import (
    DIRECTIONS,
    SemanticDescriber,
    direction_index,
    direction_name,
    infer_room,
    nearest_color,
)
from vlnce_gym.scene.objects import CATEGORY_ID, COLOR_NAMES


def test_eight_directions_counter_clockwise():
    assert [direction_name(k * np.pi / 4) for k in range(8)] == list(DIRECTIONS)
    assert direction_name(-np.pi / 2) == "Right" and direction_name(np.deg2rad(20)) == "Front"
    assert direction_index(0.0) == 1 and direction_index(np.pi) == 5


def test_room_inferred_from_what_is_visible():
    assert infer_room(["fridge", "stove"]) == "kitchen"
    assert infer_room(["bed", "nightstand"]) == "bedroom"
    assert infer_room(["toilet"]) == "bathroom"
    assert infer_room(["door"]) == "unknown"
    assert infer_room([]) == "unknown"


def test_nearest_color_tolerates_lighting():
    red = np.asarray(COLOR_NAMES["red"])
    assert nearest_color(red * 0.7, COLOR_NAMES) == "red"
    assert nearest_color(np.asarray(COLOR_NAMES["blue"]) * 0.8, COLOR_NAMES) == "blue"


def _obs(width=64, views=12):
    sem = np.full((views, width, width), CATEGORY_ID["wall"], np.int32)
    depth = np.full((views, width, width, 1), 4.0, np.float32)
    rgb = np.full((views, width, width, 3), 128, np.uint8)
    # a red sofa filling the middle of view 3 (90 deg left) at 2 m, a fridge in view 0's centre
    sem[3, 20:50, 24:40] = CATEGORY_ID["sofa"]
    depth[3, 20:50, 24:40] = 2.0
    rgb[3, 20:50, 24:40] = (np.asarray(COLOR_NAMES["red"]) * 255).astype(np.uint8)
    sem[0, 10:40, 28:36] = CATEGORY_ID["fridge"]
    depth[0, 10:40, 28:36] = 3.0
    cand = np.array([[np.pi / 2, 2.0, 1.0], [0.0, 2.5, 1.0], [0.0, 0.0, 0.0]], np.float32)
    return {"semantic": sem, "depth": depth, "rgb": rgb, "candidates": cand}


def test_descriptions_toward_each_valid_candidate():
    descs = SemanticDescriber().describe(_obs())
    assert len(descs) == 2  # the invalid third candidate is not described
    left, front = descs
    assert left.direction == "Left" and left.categories == ["sofa"] and left.objects == ["red sofa"]
    assert left.object_depth["sofa"] == 2.0 and left.room == "living room"
    assert front.categories == ["fridge"] and front.room == "kitchen"
    assert front.text() == "In Front, See: " + front.objects[0] + ", Is: kitchen"


def test_describe_here_uses_every_view():
    here = SemanticDescriber().describe_here(_obs(), radius=5.0)
    assert set(here.categories) == {"sofa", "fridge"}
