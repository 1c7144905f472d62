"""Wrappers: metrics at every episode end, recorded constructor args, action masks through them."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env
from gymnasium.wrappers import TimeLimit

import vlnce_gym
from vlnce_gym.sb3 import PanoramaImages
from vlnce_gym.wrappers import PackageWrapper, TokenizeInstruction, VLNMetrics

METRIC_KEYS = {"ne", "tl", "sr", "osr", "spl", "ndtw", "sdtw", "steps", "collisions"}


def _run(env: gym.Env, seed: int = 2) -> list[tuple[bool, bool, dict]]:
    """Step the first valid candidate until the episode ends; (terminated, truncated, info) per step."""
    obs, _ = env.reset(seed=seed)
    out = []
    while not out or not (out[-1][0] or out[-1][1]):
        valid = np.flatnonzero(obs["action_mask"][1:])
        obs, _, term, trunc, info = env.step(int(valid[0]) + 1 if len(valid) else 0)
        out.append((term, trunc, info))
    return out


@pytest.mark.parametrize("how", ["env budget", "max_episode_steps", "outer TimeLimit"])
def test_metrics_at_every_episode_end(how: str) -> None:
    """info['vln'] comes with the last step whatever cuts the episode (a bare outer TimeLimit
    included), scoring the path so far at every step."""
    if how == "env budget":
        env = gym.make(vlnce_gym.ENV_ID, render=False, max_steps=3)
    elif how == "max_episode_steps":
        env = gym.make(vlnce_gym.ENV_ID, render=False, max_episode_steps=3)
    else:
        env = TimeLimit(gym.make(vlnce_gym.ENV_ID, render=False), 3)
    steps = _run(env)
    assert len(steps) == 3 and steps[-1][1] and not steps[-1][0]
    assert [info["vln"]["steps"] for _, _, info in steps] == [1, 2, 3]
    vln = steps[-1][2]["vln"]
    assert set(vln) == METRIC_KEYS and vln["steps"] == 3 and vln["sr"] == 0.0
    assert steps[-1][2]["is_success"] is False


def test_gym_make_puts_metrics_outside_the_time_limit() -> None:
    """The registered stack: VLNMetrics outermost, then TimeLimit, order enforcing, checker, env."""
    env = gym.make(vlnce_gym.ENV_ID, render=False, max_episode_steps=4)
    chain = []
    while isinstance(env, gym.Wrapper):
        chain.append(type(env).__name__)
        env = env.env
    assert chain == ["VLNMetrics", "TimeLimit", "OrderEnforcing", "PassiveEnvChecker"]


def test_inner_metrics_are_kept_by_an_outer_copy() -> None:
    """A second VLNMetrics does not recompute what the inner one wrote (same dict)."""
    env = VLNMetrics(gym.make(vlnce_gym.ENV_ID, render=False, max_steps=2))
    inner_seen = []
    inner = env.env
    step = inner.step

    def spy(action):
        result = step(action)
        inner_seen.append(result[4].get("vln"))
        return result

    inner.step = spy
    steps = _run(env)
    assert steps[-1][2]["vln"] is inner_seen[-1]


def test_wrappers_pass_gymnasium_checker_and_rebuild_from_spec() -> None:
    """check_env passes on each package wrapper; env.spec records their arguments and rebuilds them."""
    env = TokenizeInstruction(gym.make(vlnce_gym.ENV_ID, render=False, max_steps=3), max_tokens=64)
    check_env(env, skip_render_check=True)
    names = [(w.name, w.kwargs) for w in env.spec.additional_wrappers]
    assert names == [("VLNMetrics", {"success_distance": None}), ("TokenizeInstruction", {"max_tokens": 64})]
    again = env.spec.make()
    assert isinstance(again, TokenizeInstruction) and again.max_tokens == 64
    assert again.observation_space == env.observation_space
    tiled = PanoramaImages(TokenizeInstruction(gym.make(vlnce_gym.ENV_ID, resolution=16, render=False)), cols=3)
    check_env(tiled, skip_render_check=True)
    assert tiled.spec.additional_wrappers[-1].kwargs == {"cols": 3}
    assert tiled.observation_space["rgb"].shape == (3, 64, 48)


def test_action_masks_on_the_env_and_through_every_wrapper() -> None:
    """action_masks() equals obs['action_mask'] on the raw env and on each package wrapper.

    get_wrapper_attr finds it from every layer (Gymnasium's own wrappers do not forward it).
    """
    env = PanoramaImages(TokenizeInstruction(gym.make(vlnce_gym.ENV_ID, resolution=16, render=False,
                                                      num_candidates=8)))
    with pytest.raises(RuntimeError, match="reset"):
        env.unwrapped.action_masks()
    layers = [env]
    while isinstance(layers[-1], gym.Wrapper):
        layers.append(layers[-1].env)
    own = [w for w in layers if isinstance(w, PackageWrapper)] + [env.unwrapped]
    assert [type(w).__name__ for w in own] == ["PanoramaImages", "TokenizeInstruction", "VLNMetrics",
                                              "VLNCEWaypointEnv"]
    seen_masked = False
    for i in range(8):
        obs, _ = env.reset(options={"episode_index": i})
        want = obs["action_mask"].astype(bool)
        seen_masked |= not want.all()
        for layer in layers:
            assert np.array_equal(layer.get_wrapper_attr("action_masks")(), want)
        for layer in own:
            assert np.array_equal(layer.action_masks(), want)
        if seen_masked:
            break
    assert seen_masked, "no start with a masked candidate in 8 episodes"
    obs, *_ = env.step(int(np.flatnonzero(want[1:])[0]) + 1)
    assert np.array_equal(env.action_masks(), obs["action_mask"].astype(bool))
