"""Mesh scenes: paths, frames, the walkable grid of exports, episodes checked at load.

Modules: vlnce_gym.scene.mesh_scene, scene.export, scripts.export_scenes.
"""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import vlnce_gym  # noqa: F401
from vlnce_gym.export_scenes import export
from vlnce_gym.episodes.r2r import read_dataset
from vlnce_gym.scene.house import generate_house
from vlnce_gym.scene.mesh_scene import (
    MeshScene,
    SceneNotFoundError,
    load_triangles,
    resolve_scene_path,
    up_axis,
)


@pytest.fixture(scope="module")
def exported(tmp_path_factory) -> dict:
    """The first 2 val_unseen episodes exported (2 houses)."""
    return export("val_unseen", 2, tmp_path_factory.mktemp("export"))


def test_missing_scene_names_the_path_searched(tmp_path) -> None:
    """A missing scene file says where it was looked for; no scenes_dir says to pass one."""
    with pytest.raises(SceneNotFoundError) as err:
        resolve_scene_path("mp3d/abc/abc.glb", tmp_path)
    assert str(tmp_path / "mp3d/abc/abc.glb") in str(err.value) and "--scenes-dir" in str(err.value)
    with pytest.raises(SceneNotFoundError, match="no scenes_dir was given"):
        resolve_scene_path("mp3d/abc/abc.glb", None)
    (tmp_path / "mp3d/abc").mkdir(parents=True)
    (tmp_path / "mp3d/abc/abc.glb").write_bytes(b"")
    assert (
        resolve_scene_path("data/scene_datasets/mp3d/abc/abc.glb", tmp_path)
        == tmp_path / "mp3d/abc/abc.glb"
    )


def test_up_axis_rules() -> None:
    """mp3d scenes, .ply and .obj are z-up; other glTF files y-up; an explicit choice wins."""
    assert up_axis(Path("d/mp3d/x/x.glb")) == "z"
    assert up_axis(Path("d/other/x.glb")) == "y" and up_axis(Path("x.gltf")) == "y"
    assert up_axis(Path("x.ply")) == "z" and up_axis(Path("x.obj")) == "z"
    assert up_axis(Path("d/other/x.glb"), "z") == "z"
    with pytest.raises(ValueError, match="scene_up"):
        up_axis(Path("x.glb"), "x")


@pytest.mark.parametrize("suffix", [".glb", ".obj", ".ply"])
def test_formats_load_z_up(tmp_path, suffix) -> None:
    """A 3 m tall column stored y-up in a .glb, or z-up in .obj/.ply, loads 3 m tall in z."""
    import trimesh

    m = trimesh.creation.box([0.5, 0.5, 3.0])
    m.apply_translation([1.0, 2.0, 1.5])
    if suffix == ".glb":
        m.apply_transform(
            trimesh.transformations.rotation_matrix(-np.pi / 2, [1, 0, 0])
        )  # z-up -> y-up
    path = tmp_path / f"col{suffix}"
    m.export(path)
    v, f = load_triangles(path, up_axis(path))
    assert len(f) == 12
    assert v.min(0) == pytest.approx([0.75, 1.75, 0.0], abs=1e-5)
    assert v.max(0) == pytest.approx([1.25, 2.25, 3.0], abs=1e-5)


def test_exported_files(exported) -> None:
    """The export writes habitat's layout, episodes in the habitat frame with mp3d scene ids."""
    ds = read_dataset(exported["episodes"])
    assert ds.gt is not None and len(ds.episodes) == 2
    e = ds.episodes[0]
    scan = Path(e.scene_id).stem
    folder = Path(exported["scenes_dir"]) / "mp3d" / scan
    for name in (f"{scan}.glb", f"{scan}_semantic.ply", f"{scan}.house", f"{scan}_objects.json"):
        assert (folder / name).is_file(), name
    with gzip.open(exported["episodes"], "rt") as f:
        raw = json.load(f)["episodes"][0]
    assert raw["scene_id"] == f"mp3d/{scan}/{scan}.glb"
    assert raw["start_position"][1] == 0.0  # y is the height in habitat's frame
    assert raw["start_position"][2] == pytest.approx(-e.start_position[1])


def test_mesh_grid_matches_the_procedural_grid(exported) -> None:
    """The export's free cells agree with the procedural grid's but for under 1% each way.

    What remains is real geometry the plan's rectangles do not follow: door jambs and paintings
    (mesh tighter), round plants and lamps, chairs around tables (plan tighter).
    """
    e = read_dataset(exported["episodes"]).episodes[0]
    house = generate_house(int(e.info["source_scene_id"].rsplit("_", 1)[1]))
    path = resolve_scene_path(e.scene_id, exported["scenes_dir"])
    mesh = MeshScene(e.scene_id, path, "z", anchors=[e.start_position]).grid(0.18)
    proc = house.grid(0.18)
    xy = proc.to_world(np.argwhere(proc.free))
    inside = mesh.is_free(xy)
    assert inside.mean() >= 0.99
    extra = mesh.to_world(np.argwhere(mesh.free))
    assert (~proc.is_free(extra)).mean() < 0.01
    assert np.nanmax(np.abs(mesh.floor_height[mesh.free])) <= 0.011  # rugs are 1 cm thick


def test_plan_geometry_export_gives_the_procedural_grid_exactly(tmp_path) -> None:
    """Exported as the plan sees it, the mesh's free cells are the procedural grid's, one for one.

    The footprint boxes' sides lie off the cell lattice, so this holds only if the height grid
    blocks exactly the cells whose centres a box covers (as ``build_grid`` does).
    """
    res = export("val_unseen", 1, tmp_path, geometry="plan")
    e = read_dataset(res["episodes"]).episodes[0]
    house = generate_house(int(e.info["source_scene_id"].rsplit("_", 1)[1]))
    path = resolve_scene_path(e.scene_id, res["scenes_dir"])
    mesh = MeshScene(e.scene_id, path, "z", anchors=[e.start_position]).grid(0.18)
    proc = house.grid(0.18)
    cells = np.argwhere(np.ones(proc.shape, dtype=bool))
    on_mesh = mesh.is_free(proc.to_world(cells)).reshape(proc.shape)
    assert proc.free.sum() > 10_000
    assert np.array_equal(on_mesh, proc.free)
    assert mesh.free.sum() == proc.free.sum()
    with pytest.raises(ValueError, match="geometry must be one of visual, plan"):
        export("val_unseen", 1, tmp_path / "bad", geometry="boxes")


def test_env_runs_exported_episodes(exported, tmp_path) -> None:
    """gym.make with dataset_path + scenes_dir: the oracle reaches both goals on the mesh."""
    env = gym.make(
        "VLNCE-Waypoint-v0",
        dataset_path=exported["episodes"],
        scenes_dir=exported["scenes_dir"],
        render=False,
        teacher=True,
        nav_cache_dir=str(tmp_path),
    )
    for i in range(2):
        obs, info = env.reset(options={"episode_index": i})
        done = False
        while not done:
            obs, r, term, trunc, info = env.step(info["oracle_action"])
            done = term or trunc
        assert info["vln"]["sr"] == 1.0
    env.close()


def test_episode_off_the_surface_is_refused_with_its_id(exported, tmp_path) -> None:
    """A goal 5 m up (or inside a wall) is refused when its scene loads, naming the episode."""
    from vlnce_gym.episodes.r2r import write_dataset

    ds = read_dataset(exported["episodes"])
    bad = ds.episodes[0]
    bad.goals = [dict(bad.goals[0], position=[*bad.goals[0]["position"][:2], 5.0])]
    path = tmp_path / "bad.json.gz"
    write_dataset(path, [bad])
    env = gym.make(
        "VLNCE-Waypoint-v0",
        dataset_path=str(path),
        scenes_dir=exported["scenes_dir"],
        render=False,
        nav_cache_dir=str(tmp_path),
    )
    with pytest.raises(ValueError) as err:
        env.reset(options={"episode_index": 0})
    assert f"episode {bad.episode_id!r}" in str(err.value) and "off the walkable surface" in str(
        err.value
    )


def test_cli_scenes_dir_flag() -> None:
    """vlnce-eval / vlnce-compare pass --scenes-dir on to the env."""
    import argparse

    from agents.cli import add_env_args, env_kwargs_from

    p = argparse.ArgumentParser()
    add_env_args(p)
    args = p.parse_args(
        ["--scenes-dir", "data/scene_datasets", "--env-kwargs", '{"dataset_path": "x.json.gz"}']
    )
    assert env_kwargs_from(args) == {
        "scenes_dir": "data/scene_datasets",
        "dataset_path": "x.json.gz",
    }


def test_stacked_storeys_warn(tmp_path) -> None:
    """A storey over another, joined by stairs, warns that the 2-D navigation keeps the lowest."""
    import trimesh

    from tests.test_heightgrid import box, merge, stairs

    v, f = merge(
        box(0, 0, -0.05, 8, 3, 0),
        box(0, 0, 2.65, 3, 3, 2.7),
        box(0, 3, 2.65, 8, 6, 2.7),
        stairs(3, 8, 0, 3, 0.0, 0.15, 18),
    )
    path = tmp_path / "stacked.obj"
    trimesh.Trimesh(v, f, process=False).export(path)
    scene = MeshScene("stacked.obj", path, "z", anchors=[[1.5, 1.5, 0.0]])
    with pytest.warns(UserWarning, match="stacked over"):
        grid = scene.grid(0.1)
    assert grid.height_at([1.5, 1.5]) == pytest.approx(0.0, abs=0.01)
