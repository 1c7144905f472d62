"""The Agent protocol every evaluated policy meets, and a registry of agents by name.

An agent sees observations only. ``reset(obs, info)`` may read the non-privileged info keys
(episode_id, scene_id, instruction); agents that declare ``privileged = True`` (the oracle, a
teacher) are also handed ``info`` on every ``act`` and are never reported as fair results.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Callable, Protocol, runtime_checkable

import numpy as np

from vlnce_gym.registry import Registry, import_path


@runtime_checkable
class Agent(Protocol):
    """A navigation policy: ``reset`` at the start of an episode, then ``act`` each step."""

    def reset(self, obs: dict, info: dict) -> None:
        """Start a new episode."""

    def act(self, obs: dict) -> int:
        """The action: 0 = STOP, i = go to candidate i - 1."""


class AgentBase:
    """Convenience base with an SB3-style ``predict`` so ``evaluate_policy``-like loops work."""

    privileged = False

    def reset(self, obs: dict, info: dict) -> None:
        """Nothing to reset by default."""

    def act(self, obs: dict) -> int:  # pragma: no cover - abstract
        """Subclasses choose the action."""
        raise NotImplementedError

    def predict(self, observation: dict, state=None, episode_start=None, deterministic: bool = True):
        """SB3 ``predict`` protocol: (action, state)."""
        return np.asarray(self.act(observation)), state


def weights_fingerprint(cls, kwargs: dict) -> str | None:
    """A short hash of the weight files an agent class says it loads with ``kwargs``
    (``cls.weight_files(kwargs)``), so a resumed run can tell a retrained checkpoint or adapter
    behind the same path; None for agents that load none."""
    import hashlib

    files = getattr(cls, "weight_files", None)
    paths = [Path(p) for p in (files(kwargs) if files else [])]
    paths = [p for p in paths if p.is_file()]
    if not paths:
        return None
    h = hashlib.sha256()
    for p in paths:  # in the order the class names them, so the hash does not depend on where they are
        h.update(p.name.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


AGENTS = Registry("agent")
for _name, _path in {
    "random": "agents.simple:RandomAgent",
    "oracle": "agents.simple:OracleAgent",
    "forward": "agents.simple:ForwardAgent",
    "cog-ga": "agents.cog_ga.agent:CogGAAgent",
    "cog-ga-rules": "agents.cog_ga.agent:CogGARulesAgent",
    "cma": "baselines.cma.agent:CMAAgent",
}.items():
    AGENTS.add(_name, _path)  # lazy: an agent's module (and torch) is imported when first used


def register_agent(name: str, target: Any = None):
    """Register an agent under a short name.

    ``register_agent("mine", "pkg.mod:Class")`` (imported on first use), or as a class decorator
    ``@register_agent("mine")``. A name already taken by another agent raises.
    """
    if target is None:
        return AGENTS.register(name)
    return AGENTS.add(name, target)


def resolve_agent_class(spec: str) -> Callable[..., Any]:
    """A registered name or an import path 'package.module:ClassName' -> the class."""
    if spec in AGENTS:
        return AGENTS.get(spec)
    if ":" not in spec:
        raise ValueError(f"unknown agent {spec!r}; use one of {sorted(AGENTS)} or an import path "
                         "like 'my_pkg.my_agent:MyAgent'.")
    return import_path(spec, f"agent {spec!r}")


def make_agent(spec: str, kwargs: dict | str | None = None, seed: int = 0) -> Any:
    """Build an agent from its name/path and JSON kwargs; checks it meets the protocol."""
    if isinstance(kwargs, str):
        try:
            kwargs = json.loads(kwargs) if kwargs.strip() else {}
        except json.JSONDecodeError as err:
            raise ValueError(f"--agent-kwargs is not valid JSON ({err}); e.g. '{{\"seed\": 1}}'.") from err
    kwargs = dict(kwargs or {})
    cls = resolve_agent_class(spec)
    try:
        agent = cls(seed=seed, **kwargs) if _accepts_seed(cls) else cls(**kwargs)
    except TypeError as err:
        raise ValueError(f"cannot build agent {spec!r} with kwargs {kwargs}: {err}") from err
    if not callable(getattr(agent, "act", None)) or not callable(getattr(agent, "reset", None)):
        raise TypeError(f"{spec!r} does not meet the Agent protocol: it needs reset(obs, info) and act(obs).")
    return agent


def _accepts_seed(cls) -> bool:
    import inspect

    try:
        return "seed" in inspect.signature(cls).parameters
    except (TypeError, ValueError):
        return False
