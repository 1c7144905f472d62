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


def _case(res: dict):
    """(first episode, its scene file, its procedural house) of an export."""
    e = read_dataset(res["episodes"]).episodes[0]
    house = generate_house(int(e.info["source_scene_id"].rsplit("_", 1)[1]))
    return e, resolve_scene_path(e.scene_id, res["scenes_dir"]), house


def _cells_off(grid, house) -> int:
    """How many cells of the procedural grid a mesh grid calls free where it is not, or not."""
    proc = house.grid(0.18)
    cells = np.argwhere(np.ones(proc.shape, dtype=bool))
    on_mesh = grid.is_free(proc.to_world(cells)).reshape(proc.shape)
    return int((on_mesh != proc.free).sum()) + abs(int(grid.free.sum()) - int(proc.free.sum()))


def test_mesh_grid_matches_the_procedural_grid(exported) -> None:
    """The drawn mesh's free cells agree with the procedural grid's but for under 1% each way.

    What remains is real geometry the plan's rectangles do not follow: door jambs and paintings
    (mesh tighter), round plants and lamps, chairs around tables (plan tighter).
    """
    e = read_dataset(exported["episodes"]).episodes[0]
    house = generate_house(int(e.info["source_scene_id"].rsplit("_", 1)[1]))
    path = resolve_scene_path(e.scene_id, exported["scenes_dir"])
    scene = MeshScene(e.scene_id, path, "z", anchors=[e.start_position], navmesh=False)
    assert not scene.uses_navmesh and scene.nav_path == path
    mesh = scene.grid(0.18)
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
    mesh = MeshScene(e.scene_id, path, "z", anchors=[e.start_position], navmesh=False).grid(0.18)
    proc = house.grid(0.18)
    cells = np.argwhere(np.ones(proc.shape, dtype=bool))
    on_mesh = mesh.is_free(proc.to_world(cells)).reshape(proc.shape)
    assert proc.free.sum() > 10_000
    assert np.array_equal(on_mesh, proc.free)
    assert mesh.free.sum() == proc.free.sum()
    with pytest.raises(ValueError, match="geometry must be one of visual, plan"):
        export("val_unseen", 1, tmp_path / "bad", geometry="boxes")


def test_navmesh_beside_the_export_gives_the_procedural_grid_exactly(exported, tmp_path) -> None:
    """The default export's <scan>.navmesh.glb: the grid built from it is the procedural one.

    The drawn .glb (rendered) differs from the plan by some cells; the scene reads the nav mesh.
    """
    e, path, house = _case(exported)
    nav = path.with_name(path.stem + ".navmesh.glb")
    assert nav.is_file()
    anchors = [e.start_position]
    scene = MeshScene(e.scene_id, path, "z", nav_cache_dir=str(tmp_path), anchors=anchors)
    assert scene.uses_navmesh and scene.nav_path == nav
    grid = scene.grid(0.18)
    assert grid.free.sum() > 10_000 and _cells_off(grid, house) == 0
    drawn = MeshScene(e.scene_id, path, "z", nav_cache_dir=str(tmp_path), anchors=anchors,
                      navmesh=False)
    assert _cells_off(drawn.grid(0.18), house) > 50


def test_scene_without_navmesh_builds_from_its_own_mesh(exported, tmp_path) -> None:
    """A bare scene file (no nav mesh beside it) gets the grid of its rendered mesh, as before.

    An export with ``navmesh=False`` writes none and removes one left by an earlier export.
    """
    import shutil

    e, path, house = _case(exported)
    bare = tmp_path / "mp3d" / path.stem / path.name
    bare.parent.mkdir(parents=True)
    shutil.copy(path, bare)
    scene = MeshScene(e.scene_id, bare, "z", anchors=[e.start_position])
    assert not scene.uses_navmesh and scene.nav_path == bare
    drawn = MeshScene(e.scene_id, path, "z", anchors=[e.start_position], navmesh=False)
    assert np.array_equal(scene.grid(0.18).free, drawn.grid(0.18).free)
    assert _cells_off(scene.grid(0.18), house) > 50
    res = export("val_unseen", 1, tmp_path / "out")
    _, p2, _ = _case(res)
    assert p2.with_name(p2.stem + ".navmesh.glb").is_file()
    export("val_unseen", 1, tmp_path / "out", navmesh=False)
    assert not p2.with_name(p2.stem + ".navmesh.glb").exists()


def test_unreadable_navmesh_is_named(tmp_path) -> None:
    """A damaged nav mesh beside a scene is an error naming it and how to fall back."""
    import trimesh

    from tests.test_heightgrid import box

    glb = tmp_path / "room.glb"
    trimesh.Trimesh(*box(0, 0, -0.05, 4, 4, 0), process=False).export(glb)
    (tmp_path / "room.navmesh.glb").write_bytes(b"not a mesh")
    scene = MeshScene("room.glb", glb, "y", nav_cache_dir=str(tmp_path / "cache"))
    with pytest.raises(ValueError, match="navigation mesh beside scene room.glb is unusable"):
        scene.grid(0.18)


def test_nav_grid_cache_never_reuses_a_grid_of_another_mesh(exported, tmp_path) -> None:
    """The cache keys on the file the grid came from: nav mesh, render mesh, a user's own.

    Removing the nav mesh rebuilds from the render mesh; a user's nav mesh (here a .ply with a
    pillar added, read in the scene's frame) and then a changed copy of it are each rebuilt.
    """
    import shutil

    import trimesh

    from tests.test_heightgrid import box, merge

    e, path, house = _case(exported)
    folder = tmp_path / "mp3d" / path.stem
    folder.mkdir(parents=True)
    for f in (path, path.with_name(path.stem + ".navmesh.glb")):
        shutil.copy(f, folder / f.name)
    glb, cache = folder / path.name, tmp_path / "cache"

    def grid():
        return MeshScene(e.scene_id, glb, "z", nav_cache_dir=str(cache), anchors=[e.start_position])

    first = grid()
    assert first.uses_navmesh and _cells_off(first.grid(0.18), house) == 0
    assert grid().grid(0.18).free.sum() == first.grid(0.18).free.sum()  # cached
    assert len(list(cache.glob("*.npz"))) == 1
    (folder / f"{path.stem}.navmesh.glb").unlink()
    render = grid()
    assert not render.uses_navmesh and _cells_off(render.grid(0.18), house) > 50
    assert len(list(cache.glob("*.npz"))) == 2
    v, f = load_triangles(path.with_name(path.stem + ".navmesh.glb"), "z")
    x, y = e.start_position[:2]
    for size in (0.5, 1.0):  # a pillar at the start, then a bigger one in the same file
        user = folder / f"{path.stem}.navmesh.ply"
        trimesh.Trimesh(*merge((v, f), box(x - size, y - size, 0, x + size, y + size, 2.0)),
                        process=False).export(user)
        own = MeshScene(e.scene_id, glb, "z", nav_cache_dir=str(cache))
        assert own.nav_path == user
        g = own.grid(0.18)
        assert not g.is_free(np.array([x, y])) and not g.is_free(np.array([x + 0.8 * size, y]))
        assert _cells_off(g, house) > (2 * size / 0.05) ** 2 * 0.9
    assert len(list(cache.glob("*.npz"))) == 4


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
