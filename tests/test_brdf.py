"""The BRDF table handed to raster cameras: sound values, and the same pixels as SAPIEN's own."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import vlnce_gym  # noqa: F401  (registers the env)
from vlnce_gym.scene.builder import build_scene
from vlnce_gym.sensors.brdf import brdf_lut, give_brdf_table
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


def _house_scene():
    env = gym.make("VLNCE-Waypoint-v0", split="val_unseen", render=False).unwrapped
    env.reset(options={"episode_index": 0})
    return env, build_scene(env.house, "raster")


def _plain_camera(built, rig, pack: str, table: bool):
    """A camera beside view 0 of the rig, with the given shader pack and SAPIEN's table or ours."""
    import sapien

    before = sapien.render.get_camera_shader_dir()
    sapien.render.set_camera_shader_dir(pack)
    cam = built.scene.add_camera(f"plain_{pack}", rig.cameras[0].width, rig.cameras[0].height,
                                 rig.cameras[0].fovy, 0.05, 50.0)
    sapien.render.set_camera_shader_dir(before)
    if table:
        give_brdf_table(cam)
    cam.entity.set_pose(rig.cameras[0].entity.pose)
    built.scene.update_render()
    cam.take_picture()
    return cam


def _color(cam) -> np.ndarray:
    return (np.clip(cam.get_picture("Color")[..., :3], 0, 1) * 255 + 0.5).astype(np.uint8)


def test_rig_renders_the_same_pixels_as_sapiens_own_table():
    env, built = _house_scene()
    rig = PanoramaRig(built, 32, 32, num_views=2, shader="raster")
    ours = rig.capture(env.pose)
    plain = _plain_camera(built, rig, rig.shader_pack, table=False)  # SAPIEN computes its own
    color = _color(plain)
    assert color.std() > 0  # a real view of the house, not a blank frame
    np.testing.assert_array_equal(ours["rgb"][0], color)
    packed = plain.get_picture("PositionSegmentation")
    np.testing.assert_allclose(ours["depth"][0, ..., 0], np.clip(-packed[..., 2] / 1000.0, 0, 10.0),
                               atol=1e-6)
    env.close()


def test_minimal_pack_matches_sapiens_default_pack():
    """The rig's one-pass raster pack gives the deferred default pack's pixels (depth to 1 mm)."""
    env, built = _house_scene()
    rig = PanoramaRig(built, 48, 48, num_views=2, shader="raster")
    assert rig.shader_pack == "minimal"
    ours = rig.capture(env.pose)
    deferred = _plain_camera(built, rig, "default", table=True)
    color = _color(deferred)
    differing = np.any(ours["rgb"][0] != color, axis=-1).mean()
    assert differing < 0.005, f"{differing:.4f} of the pixels differ"
    depth = np.clip(-deferred.get_picture("Position")[..., 2], 0, 10.0)
    assert np.abs(ours["depth"][0, ..., 0] - depth).max() <= 0.0011
    ids = deferred.get_picture("Segmentation")[..., 1].astype(np.int64)
    np.testing.assert_array_equal(ours["semantic"][0], built.semantic_lut[ids])
    env.close()
