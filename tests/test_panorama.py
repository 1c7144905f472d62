"""The panorama rig with the ray tracer (lavapipe runs it on a CPU too, slowly): same geometry."""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import vlnce_gym  # noqa: F401  (registers the env)
from vlnce_gym.scene.builder import build_scene
from vlnce_gym.sensors.panorama import PanoramaRig


def test_ray_traced_views_see_what_the_raster_views_see():
    env = gym.make("VLNCE-Waypoint-v0", split="val_unseen", render=False).unwrapped
    env.reset(options={"episode_index": 0})
    raster = PanoramaRig(build_scene(env.house, "raster"), 24, 24, num_views=2, shader="raster")
    traced = PanoramaRig(build_scene(env.house, "rt"), 24, 24, num_views=2, shader="rt",
                         rt_samples_per_pixel=1)
    assert (raster.shader, traced.shader) == ("raster", "rt")
    a, b = raster.capture(env.pose), traced.capture(env.pose)
    assert b["rgb"].shape == a["rgb"].shape and b["rgb"].std() > 5  # lit, not blank
    # Depth and semantics come from the same scene: equal but for the ray tracer's jittered
    # sample inside each pixel (24 px views: a pixel spans 3.8 degrees) and object edges.
    hit = a["depth"] > 0
    assert np.median(np.abs(a["depth"] - b["depth"])[hit] / a["depth"][hit]) < 0.05
    assert (a["semantic"] == b["semantic"]).mean() > 0.9
    env.close()


def test_rig_leaves_sapiens_camera_shader_setting_as_it_found_it():
    import sapien

    env = gym.make("VLNCE-Waypoint-v0", split="val_unseen", render=False).unwrapped
    env.reset(options={"episode_index": 0})
    before = sapien.render.get_camera_shader_dir()
    rig = PanoramaRig(build_scene(env.house, "raster"), 16, 16, num_views=1, shader="raster")
    assert sapien.render.get_camera_shader_dir() == before
    out = rig.capture(env.pose)  # reads the one-pass pack's packed picture: fails on another pack
    assert out["depth"].max() > 0 and "PositionSegmentation" in rig.cameras[0].get_picture_names()
    env.close()
