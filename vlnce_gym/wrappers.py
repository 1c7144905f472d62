"""Wrappers: VLN metrics at episode end, and token ids for libraries that reject Text spaces.

Every wrapper of the package records its constructor arguments (so ``env.spec`` recreates the
stack and Gymnasium's ``check_env`` passes) and forwards ``action_masks()`` from the env below
(sb3-contrib's MaskablePPO reads it through ``get_wrapper_attr`` or directly).
"""

from __future__ import annotations

import functools
import inspect

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from vlnce_gym import tokenizer
from vlnce_gym.metrics import episode_metrics

_METRIC_INPUTS = frozenset(inspect.signature(episode_metrics).parameters)


class PackageWrapper(gym.utils.RecordConstructorArgs):
    """Mixin of the package's wrappers: records constructor arguments, forwards ``action_masks``.

    A subclass's ``__init__`` is wrapped so that every argument but ``env`` is recorded for
    :class:`gymnasium.utils.RecordConstructorArgs` (``env.spec`` can then rebuild the wrapper);
    list it after the Gymnasium wrapper base, as Gymnasium does: ``class W(gym.Wrapper, PackageWrapper)``.
    """

    def __init_subclass__(cls, **kwargs) -> None:
        super().__init_subclass__(**kwargs)
        init = cls.__dict__.get("__init__")
        if init is None:
            return
        signature = inspect.signature(init)

        @functools.wraps(init)
        def recording_init(self, *args, **kw) -> None:
            bound = signature.bind(self, *args, **kw)
            bound.apply_defaults()
            saved = {}
            for name, value in list(bound.arguments.items())[1:]:
                if name == "env":
                    continue
                if signature.parameters[name].kind is inspect.Parameter.VAR_KEYWORD:
                    saved.update(value)
                elif signature.parameters[name].kind is not inspect.Parameter.VAR_POSITIONAL:
                    saved[name] = value
            gym.utils.RecordConstructorArgs.__init__(self, **saved)  # the outermost class records
            init(self, *args, **kw)

        cls.__init__ = recording_init

    def action_masks(self) -> np.ndarray:
        """Valid actions (bool, (K+1,), index 0 = STOP) of the current step, from the env below."""
        return np.asarray(self.env.get_wrapper_attr("action_masks")(), dtype=bool)


class VLNMetrics(gym.Wrapper, PackageWrapper):
    """Writes ``info["vln"]`` (ne, tl, sr, osr, spl, ndtw, sdtw, steps, collisions) at every step.

    ``info["vln"]`` is the path so far scored as if the episode ended at that step (as habitat's
    measures update every step; ~1 ms), so whatever ends an episode (STOP, the env's budget,
    ``max_episode_steps`` or a ``TimeLimit`` of your own on top) its last info carries the
    episode's metrics, and ``info["is_success"]`` (SB3's success-rate logging reads it there). Every agent is scored by this one wrapper, from the trajectory the env
    recorded; a second ``VLNMetrics`` over a first leaves its figures alone.
    """

    def __init__(self, env: gym.Env, success_distance: float | None = None) -> None:
        """Wrap an env whose ``unwrapped`` provides ``episode_record()``."""
        super().__init__(env)
        self.success_distance = success_distance or env.unwrapped.config.success_distance

    def step(self, action):
        """Step; add the metrics of the path so far."""
        obs, reward, terminated, truncated, info = self.env.step(action)
        if "vln" not in info:
            record = self.env.unwrapped.episode_record()
            info["vln"] = episode_metrics(**{k: v for k, v in record.items() if k in _METRIC_INPUTS},
                                          radius=self.success_distance)
        info["is_success"] = bool(info["vln"]["sr"] > 0.5)
        return obs, reward, terminated, truncated, info


class TokenizeInstruction(gym.ObservationWrapper, PackageWrapper):
    """Replaces the ``instruction`` Text with padded WordPiece ids (Box int64; vlnce_gym.tokenizer).

    SB3 rejects Text spaces and one-hot encodes Discrete ones, so token ids travel as a Box; cast
    them back with ``.long()`` inside a policy (SB3 hands Box observations over as float32).
    """

    def __init__(self, env: gym.Env, max_tokens: int = tokenizer.MAX_INSTRUCTION_TOKENS) -> None:
        """Wrap; ``max_tokens`` is the padded length (longer instructions are cut)."""
        super().__init__(env)
        self.max_tokens = max_tokens
        parts = dict(env.observation_space.spaces)
        parts["instruction"] = spaces.Box(0, tokenizer.vocab_size() - 1, (max_tokens,), np.int64)
        self.observation_space = spaces.Dict(parts)

    def observation(self, observation: dict) -> dict:
        """Swap the text for its ids ([CLS] ... [SEP], then 0 = padding)."""
        out = dict(observation)
        out["instruction"] = tokenizer.encode_instruction(observation["instruction"], self.max_tokens)
        return out
