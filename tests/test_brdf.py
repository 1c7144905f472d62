"""The BRDF table handed to raster cameras: sound values, and the same pixels as SAPIEN's own."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import vlnce_gym  # noqa: F401  (registers the env)
from vlnce_gym.scene.builder import build_scene
from vlnce_gym.sensors.brdf import brdf_lut
from vlnce_gym.sensors.panorama import PanoramaRig


def test_table_values_follow_the_split_sum_integral():
    lut = brdf_lut(32, 256)
    assert lut.shape == (32, 32, 2) and lut.dtype == np.float32
    assert np.isfinite(lut).all() and (lut >= 0).all()
    # A mirror-smooth surface seen head-on reflects everything through the Fresnel scale.
    smooth_head_on = lut[-1, 0]
    assert smooth_head_on[0] == pytest.approx(1.0, abs=0.01)
    assert smooth_head_on[1] == pytest.approx(0.0, abs=0.01)
    # The bias (the Fresnel rise toward grazing angles) grows as the view grazes.
    assert lut[0, 16, 1] > lut[16, 16, 1] > lut[31, 16, 1]
    # More samples converge on the same table.
    fine = brdf_lut(32, 1024)
    assert np.abs(fine - lut).max() < 0.05


def test_rig_renders_the_same_pixels_as_sapiens_own_table():
    env = gym.make("VLNCE-Waypoint-v0", split="val_unseen", render=False).unwrapped
    env.reset(options={"episode_index": 0})
    built = build_scene(env.house, "raster")
    rig = PanoramaRig(built, 32, 32, num_views=2, shader="raster")
    plain = built.scene.add_camera("plain", 32, 32, rig.cameras[0].fovy, 0.05, 50.0)  # SAPIEN's table
    ours = rig.capture(env.pose)
    plain.entity.set_pose(rig.cameras[0].entity.pose)
    built.scene.update_render()
    plain.take_picture()
    color = (np.clip(plain.get_picture("Color")[..., :3], 0, 1) * 255 + 0.5).astype(np.uint8)
    assert color.std() > 0  # a real view of the house, not a blank frame
    np.testing.assert_array_equal(ours["rgb"][0], color)
    np.testing.assert_allclose(ours["depth"][0, ..., 0],
                               np.clip(-plain.get_picture("Position")[..., 2], 0, 10.0), atol=1e-6)
    env.close()
