"""Environment configuration: typed, validated, JSON-safe, strict about unknown keys."""

from __future__ import annotations

import dataclasses
import math
import numbers
from dataclasses import dataclass, field, fields


def _strict(cls, data: dict, where: str):
    names = {f.name for f in fields(cls)}
    unknown = sorted(set(data) - names)
    if unknown:
        raise TypeError(f"unknown {where} option(s) {unknown}; valid options are {sorted(names)}.")
    return cls(**data)


_KINDS = {"int": "a whole number", "float": "a number", "bool": "true or false", "str": "a string"}


def _check_types(obj, where: str) -> None:
    """Each field has its declared type (``int``, ``float``, ``bool``, ``str``, ``X | None``).

    Raises TypeError naming the field, the expected type and the value given; floats must be
    finite. Ints are accepted for floats; bools are never accepted as numbers.
    """
    for f in fields(obj):
        kinds = [k.strip() for k in str(f.type).split("|")]
        value = getattr(obj, f.name)
        if value is None and "None" in kinds:
            continue
        kind = next((k for k in kinds if k in _KINDS), None)
        if kind is None:
            continue  # a nested config, checked by its own class
        ok = {"bool": isinstance(value, bool),
              "int": isinstance(value, numbers.Integral) and not isinstance(value, bool),
              "float": isinstance(value, numbers.Real) and not isinstance(value, bool),
              "str": isinstance(value, str)}[kind]
        if not ok:
            raise TypeError(f"{where} option {f.name!r} must be {_KINDS[kind]}"
                            f"{' or null' if 'None' in kinds else ''}, got {value!r} "
                            f"({type(value).__name__}).")
        if kind == "float" and not math.isfinite(value):
            raise ValueError(f"{where} option {f.name!r} must be a finite number, got {value!r}.")


@dataclass(frozen=True)
class SensorConfig:
    """Panorama sensor settings.

    Attributes:
        width: Pixels per view (tests use 64 or less).
        height: Pixels per view.
        num_views: Views around the agent (12 at 30 degrees in VLN-CE).
        hfov: Horizontal field of view of each view, degrees.
        camera_height: Eye height above the floor, metres.
        rgb: Unused switch kept for symmetry; RGB is always rendered.
        depth: Include the depth panorama.
        semantic: Include the semantic panorama (category ids).
        shader: "auto" (ray tracing when a CUDA device exists, else raster), "rt" or "raster".
        rt_samples_per_pixel: Ray-tracing samples per pixel.
    """

    width: int = 224
    height: int = 224
    num_views: int = 12
    hfov: float = 90.0
    camera_height: float = 1.25
    rgb: bool = True
    depth: bool = True
    semantic: bool = True
    shader: str = "auto"
    rt_samples_per_pixel: int = 4

    def __post_init__(self) -> None:
        """Validate types and values."""
        _check_types(self, "sensor")
        if not (8 <= self.width <= 2048 and 8 <= self.height <= 2048):
            raise ValueError(f"sensor width/height must be 8-2048 pixels, got {self.width}x{self.height}.")
        if self.num_views < 1 or not 10.0 <= self.hfov <= 170.0:
            raise ValueError("num_views must be >= 1 and hfov between 10 and 170 degrees.")
        if self.shader not in ("auto", "rt", "raster"):
            raise ValueError(f"shader must be 'auto', 'rt' or 'raster', got {self.shader!r}.")
        if not 1 <= self.rt_samples_per_pixel <= 1024:
            raise ValueError(f"rt_samples_per_pixel must be 1-1024, got {self.rt_samples_per_pixel}.")
        if not 0.1 <= self.camera_height <= 3.0:
            raise ValueError(f"camera_height must be 0.1-3.0 metres, got {self.camera_height}.")


def _square_sensor(resolution, sensor) -> dict:
    """``sensor`` (a dict, SensorConfig or None) with width = height = ``resolution``."""
    if isinstance(resolution, bool) or not isinstance(resolution, int):
        raise TypeError(f"resolution must be an int (pixels per side of each view), got {resolution!r}.")
    sensor = dataclasses.asdict(sensor) if isinstance(sensor, SensorConfig) else dict(sensor or {})
    for key in ("width", "height"):
        if sensor.get(key, resolution) != resolution:
            raise ValueError(f"resolution={resolution} conflicts with sensor {key}={sensor[key]}; "
                             "give either resolution or sensor width/height.")
    return {**sensor, "width": resolution, "height": resolution}


@dataclass(frozen=True)
class EnvConfig:
    """Settings of ``VLNCE-Waypoint-v0`` (every field is a ``gym.make`` keyword).

    Attributes:
        split: "train", "val_seen", "val_unseen" or "test" (procedural houses).
        dataset_path: An R2R-VLNCE json.gz episode file to use instead of a procedural split.
        num_candidates: K, the most candidate waypoints offered per step.
        max_steps: Waypoint steps before truncation.
        success_distance: Metres from the goal that count as success.
        agent_radius: Agent radius for collisions and free space, metres.
        step_size: Actuator increment, metres.
        waypoint_predictor: "oracle" (ground truth free space) or a registered learned one.
        render: When False no panorama is rendered (zeros), for fast tests of navigation logic.
        teacher: Compute the privileged ``info["oracle_action"]`` (the shortest-path teacher's
            action) and ``info["oracle_distances"]`` (the goal's geodesic after each action) every
            step, for training and the oracle agent; it simulates K moves a step.
        success_reward: Reward for stopping within ``success_distance``.
        step_penalty: Reward added each step (negative).
        invalid_action_penalty: Reward for a masked action (which does not move the agent).
        sensor: Panorama settings (a dict or :class:`SensorConfig`).
        scenes_dir: Folder that scene ids of an episode file are relative to (habitat's
            ``data/scene_datasets``: ``mp3d/<scan>/<scan>.glb`` is looked up under it).
        dtw: nDTW's DTW: "exact", "fast" (fastdtw, VLN-CE's default) or "auto" (fast for episode
            files with a ``*_gt`` file, exact for procedural splits).
        scene_up: Up axis of mesh files: "auto" (z for Matterport3D ``mp3d/`` scenes, .ply and
            .obj; y for other .glb/.gltf, glTF's convention), "y" or "z".
        agent_height: Headroom a mesh scene's floor needs, metres (habitat's navmesh default).
        max_climb: Highest step between neighbouring floor cells of a mesh scene (stairs), metres.
        nav_cache_dir: Where mesh scenes' walkable grids are cached (default: a ``.vlnce_cache``
            folder beside each scene file, or the user cache when that is read-only).
    """

    split: str = "val_unseen"
    dataset_path: str | None = None
    num_candidates: int = 5
    max_steps: int = 15
    success_distance: float = 3.0
    agent_radius: float = 0.18
    step_size: float = 0.25
    waypoint_predictor: str = "oracle"
    render: bool = True
    teacher: bool = False
    success_reward: float = 2.5
    step_penalty: float = -0.01
    invalid_action_penalty: float = -0.1
    sensor: SensorConfig = field(default_factory=SensorConfig)
    scenes_dir: str | None = None
    dtw: str = "auto"
    scene_up: str = "auto"
    agent_height: float = 1.5
    max_climb: float = 0.2
    nav_cache_dir: str | None = None

    def __post_init__(self) -> None:
        """Validate values and coerce a sensor dict."""
        if isinstance(self.sensor, dict):
            object.__setattr__(self, "sensor", _strict(SensorConfig, self.sensor, "sensor"))
        if not isinstance(self.sensor, SensorConfig):
            raise TypeError(f"sensor must be a dict of sensor options or a SensorConfig, got {self.sensor!r}.")
        _check_types(self, "VLNCE-Waypoint-v0")
        if not 1 <= self.num_candidates <= 32:
            raise ValueError(f"num_candidates must be 1-32, got {self.num_candidates}.")
        if self.max_steps < 1:
            raise ValueError(f"max_steps must be >= 1, got {self.max_steps}.")
        if self.success_distance <= 0 or self.step_size <= 0:
            raise ValueError(f"success_distance and step_size must be > 0 metres, got "
                             f"{self.success_distance} and {self.step_size}.")
        if not 0 <= self.agent_radius <= 1.0:
            raise ValueError(f"agent_radius must be 0-1 metres, got {self.agent_radius}.")

    @classmethod
    def from_kwargs(cls, **kwargs) -> EnvConfig:
        """Build from ``gym.make`` keywords; unknown keys raise TypeError listing the valid ones.

        ``resolution=N`` is shorthand for ``sensor={"width": N, "height": N}`` (merged into a
        ``sensor`` given alongside, which must then not set another width or height).
        """
        if "resolution" in kwargs:
            kwargs["sensor"] = _square_sensor(kwargs.pop("resolution"), kwargs.get("sensor"))
        return _strict(cls, kwargs, "VLNCE-Waypoint-v0")

    def to_dict(self) -> dict:
        """JSON-safe dict (round-trips through :meth:`from_kwargs`)."""
        return dataclasses.asdict(self)
