"""Vector envs: Gymnasium's sync and async, SB3's SubprocVecEnv, and fork after rendering.

Async runs with its defaults after the parent rendered (the hang of issue 15); a child forked
from a rendering process fails with a clear error instead of hanging.
"""

from __future__ import annotations

import functools
import multiprocessing as mp

import gymnasium as gym
import numpy as np
import pytest

import vlnce_gym
from vlnce_gym.sb3 import make_sb3_env

pytestmark = pytest.mark.render
KW = {"resolution": 16, "max_steps": 2}


def _serial_first_obs(seeds: list[int]) -> list[dict]:
    env = gym.make(vlnce_gym.ENV_ID, **KW)
    return [env.reset(seed=s)[0] for s in seeds]


def _run_vector(vec) -> dict:
    """Reset with seeds 0, 1, take candidate 1 (or STOP) until both episodes ended; final infos."""
    obs, _ = vec.reset(seed=[0, 1])
    first = obs
    ended = np.zeros(2, bool)
    for _ in range(3):
        actions = np.where(obs["action_mask"][:, 1] > 0, 1, 0)
        obs, _, term, trunc, info = vec.step(actions)
        live = ~ended  # an env that ended last step was reset (its info is the reset's)
        if live.any():  # the path so far is scored at every step
            assert np.all(info["_vln"][live]) and np.all(info["vln"]["steps"][(term | trunc) & live] >= 1)
        ended |= term | trunc
    assert ended.all()
    return first


def test_sync_vector_env_scores_each_episode() -> None:
    """SyncVectorEnv: batched obs equal single-env obs; every episode end carries info['vln']."""
    vec = gym.make_vec(vlnce_gym.ENV_ID, 2, vectorization_mode="sync", **KW)
    first = _run_vector(vec)
    for i, single in enumerate(_serial_first_obs([0, 1])):
        assert np.array_equal(first["rgb"][i], single["rgb"])
    vec.close()


@pytest.mark.timeout(240)
def test_async_vector_env_with_defaults_after_the_parent_rendered() -> None:
    """The issue's hang: the parent renders, then make_vec(async) with default settings.

    The default context is first fixed to fork the way a tqdm progress bar fixes it (its lock).
    """
    from vlnce_gym.sensors import forking

    mp.set_start_method("fork", force=True)
    mp.RLock()
    forking._CONTEXT_PID = None  # as in a process that has not rendered yet
    serial = _serial_first_obs([0, 1])  # this process now holds a SAPIEN render context
    assert mp.get_start_method() == "forkserver"
    vec = gym.make_vec(vlnce_gym.ENV_ID, 2, vectorization_mode="async", **KW)
    try:
        first = _run_vector(vec)
    finally:
        vec.close()
    for i in range(2):
        assert np.array_equal(first["rgb"][i], serial[i]["rgb"])  # same pixels in the workers


def _forked_child(queue) -> None:
    env = gym.make(vlnce_gym.ENV_ID, **KW)
    try:
        env.reset(seed=0)
        queue.put("rendered")
    except Exception as err:  # noqa: BLE001 - the type and message travel back to the test
        queue.put(f"{type(err).__name__}: {err}")


@pytest.mark.timeout(120)
def test_explicit_fork_after_rendering_fails_clearly() -> None:
    """A child forked anyway gets ForkedRenderContextError naming the fix, instead of hanging."""
    _serial_first_obs([0])
    ctx = mp.get_context("fork")
    queue = ctx.Queue()
    child = ctx.Process(target=_forked_child, args=(queue,))
    child.start()
    child.join(60)
    assert not child.is_alive()
    message = queue.get(timeout=5)
    assert message.startswith("ForkedRenderContextError") and "forkserver" in message


@pytest.mark.timeout(240)
def test_sb3_subproc_vec_env_with_masks() -> None:
    """SB3 SubprocVecEnv of make_sb3_env: image obs, masks through env_method, episode infos."""
    from sb3_contrib.common.maskable.utils import get_action_masks
    from stable_baselines3.common.vec_env import SubprocVecEnv

    vec = SubprocVecEnv([functools.partial(make_sb3_env, **KW)] * 2)
    try:
        obs = vec.reset()
        assert obs["rgb"].shape == (2, 3, 48, 64) and obs["rgb"].dtype == np.uint8
        assert obs["semantic"].shape == (2, 1, 48, 64) and obs["rgb"].max() > 0
        masks = get_action_masks(vec)
        assert np.array_equal(masks, obs["action_mask"].astype(bool))
        done_infos = []
        for _ in range(3):
            obs, _, dones, infos = vec.step(np.where(masks[:, 1], 1, 0))
            masks = get_action_masks(vec)
            done_infos += [info for d, info in zip(dones, infos, strict=True) if d]
        assert len(done_infos) >= 2
        assert all("vln" in info and "terminal_observation" in info for info in done_infos)
    finally:
        vec.close()
