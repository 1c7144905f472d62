"""Colour naming: pixels placed in the world, regions labelled from the house, palettes."""

from __future__ import annotations

import numpy as np
import pytest

from agents.cog_ga.describer import SemanticDescriber, color_palettes, nearest_color
from scripts.color_naming import accuracy, collect, fit_palette, pixel_world_xy
from vlnce_gym.scene.layout import FLOOR_COLORS


def test_pixels_land_ahead_and_to_the_right():
    depth = np.full((4, 5), 2.0)
    xy = pixel_world_xy(depth, np.array([1.0, 1.0, 0.0]), view_yaw=0.0, hfov_deg=90.0)
    np.testing.assert_allclose(xy[0, 2], [3.0, 1.0])          # centre column: straight ahead
    assert xy[0, 4, 1] < 1.0 < xy[0, 0, 1]                    # right of centre = -y when facing +x
    left = pixel_world_xy(depth, np.array([0.0, 0.0, 0.0]), view_yaw=np.pi / 2, hfov_deg=90.0)
    np.testing.assert_allclose(left[0, 2], [0.0, 2.0], atol=1e-12)


@pytest.fixture(scope="module")
def regions():
    return collect("val_unseen", houses=2, poses=2, resolution=32, progress=False)


def test_regions_carry_the_houses_own_colour_words(regions):
    kinds = {k for k, _, _ in regions}
    assert kinds == {"floor", "object"}
    floor_words = {w for k, w, _ in regions if k == "floor"}
    assert floor_words <= set(FLOOR_COLORS) and floor_words
    assert all(0.0 <= v <= 1.0 for _, _, rgb in regions for v in rgb)


def test_fitted_palette_names_its_own_regions_better_than_material_colours(regions):
    fitted = fit_palette(regions)
    material = dict(zip(("floor", "object"), color_palettes("material")))
    assert accuracy(regions, fitted)["floor"] > accuracy(regions, material)["floor"]
    assert accuracy(regions, fitted)["floor"] > 0.9


def test_shipped_palette_covers_every_word_and_the_describer_uses_it():
    floor, objects = color_palettes("rendered")
    assert set(floor) == set(FLOOR_COLORS)
    assert len(objects) >= 10
    d = SemanticDescriber()
    assert d.floor_palette == floor and d.object_palette == objects
    # A floor rendered as the fitted "black" is named black, though it is far from material black.
    assert nearest_color(np.array(floor["black"]), floor) == "black"
    assert nearest_color(np.array(floor["black"]), FLOOR_COLORS) != "black"


def test_unreadable_palette_says_what_to_pass(tmp_path):
    with pytest.raises(ValueError, match="colors='material', 'rendered'"):
        color_palettes(str(tmp_path / "missing.json"))
