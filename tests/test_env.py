"""The registered environment: API checks, determinism, oracle, bad input, scene reuse."""

from __future__ import annotations

import gzip
import math

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import vlnce_gym
from vlnce_gym.wrappers import TokenizeInstruction

pytestmark = pytest.mark.render


def make(**kw):
    """A small env."""
    kw.setdefault("sensor", {"width": 32, "height": 32})
    return gym.make("VLNCE-Waypoint-v0", **kw)


def test_gymnasium_check_env() -> None:
    """Gymnasium's checker (spaces, seeding determinism, fresh obs objects) passes."""
    env = make()
    check_env(env.unwrapped, skip_render_check=True)
    check_env(env, skip_render_check=True)


def test_sb3_check_env_on_tokenized_env() -> None:
    """SB3's checker accepts the tokenized wrapper."""
    from stable_baselines3.common.env_checker import check_env as sb3_check

    env = TokenizeInstruction(make(max_steps=3))
    sb3_check(env, warn=False, skip_render_check=True)
    obs, _ = env.reset(seed=1)
    assert obs["instruction"].dtype == np.int64 and obs["instruction"].max() > 1


def test_module_prefix_make_imports_package() -> None:
    """`vlnce_gym:VLNCE-Waypoint-v0` resolves; the id is registered once."""
    env = gym.make("vlnce_gym:VLNCE-Waypoint-v0", render=False)
    assert isinstance(env.unwrapped, vlnce_gym.env.VLNCEWaypointEnv)
    assert list(gym.registry).count("VLNCE-Waypoint-v0") == 1


def test_observation_contract() -> None:
    """Shapes, dtypes and the mask follow DESIGN.md."""
    env = make()
    obs, info = env.reset(seed=3)
    assert obs["rgb"].shape == (12, 32, 32, 3) and obs["rgb"].dtype == np.uint8
    assert obs["depth"].shape == (12, 32, 32, 1) and obs["depth"].dtype == np.float32
    assert obs["semantic"].shape == (12, 32, 32) and obs["semantic"].dtype == np.int32
    assert obs["candidates"].shape == (5, 3)
    assert obs["action_mask"][0] == 1
    assert np.array_equal(obs["action_mask"][1:], (obs["candidates"][:, 2] > 0.5).astype(np.int8))
    assert obs["depth"].max() > 0.5  # walls and furniture are seen
    assert len(np.unique(obs["semantic"])) >= 3  # wall, floor, ceiling at least
    for key in ("episode_id", "scene_id", "instruction", "distance_to_goal"):
        assert key in info
    assert obs["instruction"] == info["instruction"]


def test_same_seed_same_episode_and_observations() -> None:
    """Two envs reset with one seed agree on episode, instruction and pixels."""
    a, b = make(), make()
    oa, ia = a.reset(seed=11)
    ob, ib = b.reset(seed=11)
    assert ia["episode_id"] == ib["episode_id"] and oa["instruction"] == ob["instruction"]
    for k in ("rgb", "depth", "semantic", "candidates"):
        assert np.array_equal(oa[k], ob[k])
    act = int(np.flatnonzero(oa["action_mask"][1:])[0]) + 1
    sa, sb = a.step(act)[0], b.step(act)[0]
    assert np.array_equal(sa["rgb"], sb["rgb"])


def test_oracle_succeeds_and_random_does_not() -> None:
    """The shortest-path oracle reaches SR >= 0.95 on 20 val_unseen episodes; random far below."""
    env = make(render=False, teacher=True)
    rng = np.random.default_rng(0)
    sr = {"oracle": [], "random": []}
    for name in sr:
        for i in range(20):
            obs, info = env.reset(options={"episode_index": i})
            done = False
            while not done:
                if name == "oracle":
                    a = info["oracle_action"]
                else:
                    a = int(rng.choice(np.flatnonzero(obs["action_mask"])))
                obs, _, term, trunc, info = env.step(a)
                done = term or trunc
            vln = info["vln"]
            assert all(math.isfinite(v) for v in vln.values())
            sr[name].append(vln["sr"])
    assert np.mean(sr["oracle"]) >= 0.95
    assert np.mean(sr["random"]) <= 0.3


def test_teacher_explores_out_of_a_dead_end() -> None:
    """Where no candidate gets nearer the goal, the teacher steps somewhere new instead of
    shuttling: val_unseen episodes 19-21 (the old teacher looped there until max_steps) succeed."""
    env = make(render=False, teacher=True)
    detours = 0
    for i in (19, 20, 21):
        obs, info = env.reset(options={"episode_index": i})
        done = False
        while not done:
            before = info["distance_to_goal"]
            action = info["oracle_action"]
            obs, _, term, trunc, info = env.step(action)
            done = term or trunc
            detours += int(action > 0 and info["distance_to_goal"] >= before - 0.1)
        assert info["vln"]["sr"] == 1.0, f"episode {i}"
    assert detours >= 1  # the episodes do reach a dead end


def test_trajectory_never_leaves_free_space() -> None:
    """Every recorded pose is in free space and each move segment avoids obstacles."""
    env = make(render=False, max_steps=10)
    rng = np.random.default_rng(5)
    for i in range(6):
        obs, _ = env.reset(options={"episode_index": i})
        done = False
        while not done:
            valid = np.flatnonzero(obs["action_mask"][1:]) + 1
            a = int(rng.choice(valid)) if len(valid) else 0
            obs, _, term, trunc, _ = env.step(a)
            done = term or trunc
        raw = env.unwrapped
        path = np.asarray(raw.episode_record()["path"])  # the public record of the walk
        assert raw.grid.is_free(path).all()
        assert all(raw.grid.segment_free(p, q) for p, q in zip(path[:-1], path[1:]))


def test_masked_action_is_refused_and_counted() -> None:
    """A masked candidate does not move the agent and is counted in info."""
    env = make(render=False, num_candidates=8)
    for i in range(30):
        obs, info = env.reset(options={"episode_index": i})
        masked = np.flatnonzero(obs["action_mask"] == 0)
        if len(masked):
            break
    else:
        pytest.fail("no episode start with fewer than 8 candidates found in 30 episodes")
    pose = list(info["agent_pose"])
    _, reward, term, _, info = env.step(int(masked[0]))
    assert info["invalid_action"] and info["invalid_actions"] == 1
    assert info["agent_pose"] == pose and not term
    assert reward < 0


def test_out_of_space_action_raises() -> None:
    """An action outside Discrete(K+1) raises ValueError saying what is valid."""
    env = make(render=False)
    env.reset(seed=0)
    with pytest.raises(ValueError, match="outside Discrete"):
        env.step(99)
    with pytest.raises(ValueError):
        env.step(-1)


def test_bad_config_and_split_errors() -> None:
    """Unknown split, unknown keys and bad values give clear errors."""
    with pytest.raises(ValueError, match="unknown split"):
        make(split="val_unknown")
    with pytest.raises(TypeError, match="valid options"):
        make(no_such_key=1)
    with pytest.raises(TypeError, match="sensor option"):
        make(sensor={"widht": 64})
    with pytest.raises(ValueError, match="num_candidates"):
        make(num_candidates=0)


def test_corrupt_episode_file_names_the_file(tmp_path) -> None:
    """A corrupt dataset file fails with its path in the message."""
    bad = tmp_path / "broken.json.gz"
    bad.write_bytes(gzip.compress(b"{not json"))
    with pytest.raises(ValueError, match="broken.json.gz"):
        make(dataset_path=str(bad))


def test_scene_rebuilt_only_when_house_changes() -> None:
    """Episodes in one house reuse the SAPIEN scene; a new house builds a new one."""
    env = make()
    raw = env.unwrapped
    houses = len(raw.episodes.spec.house_seeds)
    env.reset(options={"episode_index": 0})
    env.reset(options={"episode_index": houses})  # same house, next episode
    assert raw.scene_builds == 1
    env.reset(options={"episode_index": 1})
    assert raw.scene_builds == 2


def test_truncation_and_metrics_at_end() -> None:
    """max_steps truncates; info['vln'] scores the path so far at each step, every metric at the end."""
    env = make(render=False, max_steps=2)
    obs, _ = env.reset(seed=2)
    infos = []
    for _ in range(2):
        a = int(np.flatnonzero(obs["action_mask"][1:])[0]) + 1
        obs, _, term, trunc, info = env.step(a)
        infos.append((term, trunc, info))
    assert infos[0][2]["vln"]["steps"] == 1 and infos[1][1] and not infos[1][0] and not infos[0][1]
    assert set(infos[1][2]["vln"]) == {"ne", "tl", "sr", "osr", "spl", "ndtw", "sdtw", "steps", "collisions"}
    assert infos[1][2]["vln"]["sr"] == 0.0  # no STOP, no success
    with pytest.raises(RuntimeError, match="reset"):
        env.step(0)


def test_render_topdown_map() -> None:
    """render_mode='rgb_array' returns a top-down RGB map."""
    env = make(render=False, render_mode="rgb_array")
    env.reset(seed=4)
    img = env.render()
    assert img.ndim == 3 and img.shape[2] == 3 and img.dtype == np.uint8
    assert len(np.unique(img.reshape(-1, 3), axis=0)) > 5


def test_missing_vulkan_device_gives_one_clear_sentence(monkeypatch) -> None:
    """Without a Vulkan device the error names the package to install."""
    import sapien

    from vlnce_gym.sensors import device

    def broken(*a, **k):
        raise RuntimeError("failed to find a rendering device")

    device.ensure_render_device.cache_clear()
    monkeypatch.setattr(sapien.render, "RenderSystem", broken)
    try:
        with pytest.raises(device.RenderDeviceError, match="mesa-vulkan-drivers"):
            device.ensure_render_device()
    finally:
        monkeypatch.undo()
        device.ensure_render_device.cache_clear()
