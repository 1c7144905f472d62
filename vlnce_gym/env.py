"""VLNCEWaypointEnv: follow an English instruction through a procedural house by waypoints.

Each step the agent sees a 12-view panorama and K candidate waypoints and picks one (or STOP).
The SAPIEN scene is built lazily and only when the episode's house changes; a new episode in the
same house only moves the agent. Metrics are computed from the recorded trajectory by the
:class:`~vlnce_gym.wrappers.VLNMetrics` wrapper (applied by ``gym.make``).

Reward (VLN-CE style): the decrease of geodesic distance to the goal, plus ``step_penalty`` each
step, plus ``success_reward`` on a STOP within ``success_distance``; a masked action earns
``invalid_action_penalty`` and does not move the agent.

Privileged ``info`` keys (for teachers and analysis, never for evaluated agents; the runner
strips them for every agent that does not declare ``privileged = True``): ``oracle_action`` (the
shortest-path teacher's action, computed only with ``teacher=True``, since it simulates K moves a
step), ``oracle_distances`` (with it: the goal's geodesic distance after each action, entry 0 =
STOP = where the agent stands, ``None`` for a masked candidate; DAgger data credits every move as
good as the teacher's), ``agent_pose`` (x, y, yaw) and ``reference_path`` (on reset).
"""

from __future__ import annotations

import os
import time
from dataclasses import dataclass
from dataclasses import field as dataclass_field
from typing import Any

import gymnasium as gym
import numpy as np

from vlnce_gym.candidates import valid_mask
from vlnce_gym.config import EnvConfig
from vlnce_gym.episodes.schema import Episode
from vlnce_gym.episodes.splits import EpisodeSource
from vlnce_gym.navigation.actuator import move_to_waypoint
from vlnce_gym.navigation.geodesic import GeodesicField
from vlnce_gym.scene.house import House
from vlnce_gym.scene.mesh_scene import MeshScene, MeshSceneCache, is_mesh_scene
from vlnce_gym.sensors.forking import check_same_process, note_render_context
from vlnce_gym.spaces import action_space, clean_instruction, observation_space
from vlnce_gym.waypoints.base import WaypointQuery, make_predictor

PRIVILEGED_INFO_KEYS = ("oracle_action", "oracle_distances", "agent_pose", "reference_path")
ORACLE_STOP_DISTANCE = 1.0
ORACLE_MIN_PROGRESS = 0.1
ORACLE_REVISIT_RADIUS = 0.5  # m: a candidate ending this close to a visited pose is a step back

@dataclass
class EpisodeState:
    """Everything that belongs to one episode; ``reset()`` replaces it whole."""

    episode: Episode | None = None
    index: int = -1
    house: House | None = None
    grid: Any = None  # OccupancyGrid of the house at the agent's radius
    field: GeodesicField | None = None
    pose: np.ndarray = dataclass_field(default_factory=lambda: np.zeros(3))
    start_geodesic: float = float("nan")
    trajectory: list = dataclass_field(default_factory=list)
    steps: int = 0
    collisions: int = 0
    invalid_actions: int = 0
    called_stop: bool = False
    done: bool = True
    candidates: np.ndarray = dataclass_field(default_factory=lambda: np.zeros((0, 3), np.float32))
    last_obs: dict | None = None
    clock: dict = dataclass_field(default_factory=lambda: {"render": 0.0, "candidates": 0.0})


class VLNCEWaypointEnv(gym.Env):
    """The VLN-CE waypoint environment (see the module docstring)."""

    metadata = {"render_modes": ["rgb_array"], "render_fps": 2}

    def __init__(self, render_mode: str | None = None, **kwargs: Any) -> None:
        """Create the env from :class:`EnvConfig` keywords (unknown ones raise TypeError)."""
        self.config = EnvConfig.from_kwargs(**kwargs)
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}.")
        self.render_mode = render_mode
        self.observation_space = observation_space(self.config)
        self.action_space = action_space(self.config)
        self.episodes = EpisodeSource(self.config.split, self.config.dataset_path, self.config.agent_radius)
        self.episodes.dtw_method(self.config.dtw)  # an unknown dtw name fails here, not at the end
        self.predictor = make_predictor(self.config.waypoint_predictor)
        c = self.config
        self.meshes = MeshSceneCache(c.scenes_dir, c.scene_up, c.nav_cache_dir, c.agent_height, c.max_climb)
        self._built = None
        self._rig = None
        self._scene_id: str | None = None
        self._scene_pid = os.getpid()
        self.state = EpisodeState()  # every per-episode field, replaced by each reset()
        self.scene_builds = 0

    @property
    def pose(self) -> np.ndarray:
        """The agent's (x, y, yaw) now (privileged; evaluated agents get observations only)."""
        return self.state.pose

    @property
    def episode(self) -> Episode | None:
        """The current episode (None before the first reset)."""
        return self.state.episode

    @property
    def house(self) -> House | None:
        """The current episode's house (None before the first reset)."""
        return self.state.house

    @property
    def grid(self):
        """The occupancy grid of the current house (for analysis and tests; None before reset)."""
        return self.state.grid

    # ------------------------------------------------------------------ scene
    def _scene_of(self, episode: Episode) -> House | MeshScene:
        """The episode's procedural house, or its mesh scene (every episode of it checked once)."""
        if is_mesh_scene(episode.scene_id):
            return self.meshes.get(episode.scene_id, self.episodes.episodes_in_scene(episode.scene_id),
                                   self.config.agent_radius)
        return self.episodes.house_of(episode)

    def _ensure_scene(self, house: House | MeshScene) -> None:
        if not self.config.render or self._scene_id == house.scene_id:
            return
        from vlnce_gym.scene.builder import build_scene
        from vlnce_gym.scene.mesh_builder import build_mesh_scene
        from vlnce_gym.sensors.device import resolve_shader
        from vlnce_gym.sensors.panorama import PanoramaRig

        note_render_context()  # a forked child must not render (see vlnce_gym.sensors.forking)
        s = self.config.sensor
        # Build the new scene before the old one is released, so SAPIEN keeps its shared render
        # resources (re-creating them cost ~6 s on lavapipe until the rig supplied the BRDF table
        # SAPIEN used to compute; now a house change costs ~0.5 s either way).
        if isinstance(house, MeshScene):
            built = build_mesh_scene(house, resolve_shader(s.shader), s.semantic)
        else:
            built = build_scene(house, resolve_shader(s.shader))
        rig = PanoramaRig(built, s.width, s.height, s.num_views, s.hfov, s.camera_height,
                          s.depth, s.semantic, s.shader, s.rt_samples_per_pixel)
        self._built, self._rig = built, rig
        self._scene_id = house.scene_id
        self._scene_pid = os.getpid()
        self.scene_builds += 1

    # ------------------------------------------------------------------ api
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        """Start an episode.

        Args:
            seed: Seeds the env's generator, which picks the episode when options name none.
            options: ``{"episode_index": i}`` (0-based index into the split) or
                ``{"episode_id": id}``.

        Returns:
            (observation, info).
        """
        super().reset(seed=seed)
        options = dict(options or {})
        unknown = set(options) - {"episode_index", "episode_id"}
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; use 'episode_index' or 'episode_id'.")
        if "episode_index" in options:
            index = options["episode_index"]
            if isinstance(index, bool) or not isinstance(index, (int, np.integer)):
                raise ValueError(f"reset option episode_index must be a whole number, got {index!r}.")
            index = int(index)
            if not 0 <= index < len(self.episodes):
                raise ValueError(f"reset option episode_index={index} is out of range: this split "
                                 f"holds episodes 0..{len(self.episodes) - 1}.")
        elif "episode_id" in options:
            index = self._index_of(options["episode_id"])
        else:
            index = int(self.np_random.integers(len(self.episodes)))
        episode = self.episodes[index]
        st = self.state = EpisodeState(episode=episode, index=index, house=self._scene_of(episode))
        self._ensure_scene(st.house)
        st.grid = st.house.grid(self.config.agent_radius)
        start = np.asarray(episode.start_position[:2], dtype=np.float64)
        goal = episode.goal_position[:2]
        if isinstance(st.house, MeshScene):  # onto the mesh's free floor (checked at load)
            start = st.house.place(episode.start_position, st.grid, "start", episode.episode_id)
            goal = st.house.place(episode.goal_position, st.grid, "goal", episode.episode_id)
        st.field = GeodesicField(st.grid, goal)
        st.pose = np.array([start[0], start[1], episode.start_yaw])
        st.start_geodesic = float(st.field.distance(start))
        if not np.isfinite(st.start_geodesic):
            raise ValueError(
                f"episode {episode.episode_id} ({episode.scene_id}): the goal cannot be reached from the "
                f"start {start.round(2).tolist()} (start or goal outside the free space, or walled off); "
                "fix or drop this episode in the episode file.")
        st.trajectory = [st.pose.copy()]
        st.done = False
        # A stateful predictor (the learned one remembers failed moves) starts each episode afresh.
        getattr(self.predictor, "reset", lambda: None)()
        self.state.last_obs = self._observe()
        info = self._info(invalid=False)
        # Privileged, for teachers and Cog-GA's reflection on the train split only.
        info["reference_path"] = np.asarray(self.state.episode.reference_path, dtype=float)[:, :2].tolist()
        return self._copy_obs(self.state.last_obs), info

    def step(self, action):
        """Take action 0 (STOP) or i (go to candidate i - 1)."""
        if self.state.done:
            raise RuntimeError("the episode has ended; call reset() before step().")
        if isinstance(action, np.ndarray) and action.shape in ((), (1,)):
            action = action.reshape(()).item()
        if not isinstance(action, (int, np.integer)) or isinstance(action, bool) \
                or not self.action_space.contains(int(action)):
            raise ValueError(f"action {action!r} is outside Discrete({self.action_space.n}); "
                             f"use 0 for STOP or 1..{self.action_space.n - 1} for a candidate.")
        action = int(action)
        d_before = float(self.state.field.distance(self.state.pose[:2]))
        terminated = False
        invalid = not bool(self.state.last_obs["action_mask"][action])
        moved = False
        if invalid:
            self.state.invalid_actions += 1
            reward = self.config.invalid_action_penalty
        elif action == 0:
            self.state.called_stop = True
            terminated = True
            reward = self.config.success_reward if d_before < self.config.success_distance else 0.0
        else:
            heading, dist, _ = self.state.candidates[action - 1]
            result = move_to_waypoint(self.state.grid, self.state.pose, float(heading), float(dist), self.config.step_size)
            self.state.collisions += int(result.collided)
            self.state.trajectory.extend(p.copy() for p in result.poses)
            self.state.pose = result.poses[-1].copy()
            moved = True
            reward = d_before - float(self.state.field.distance(self.state.pose[:2]))
        reward += self.config.step_penalty
        self.state.steps += 1
        truncated = not terminated and self.state.steps >= self.config.max_steps
        self.state.done = terminated or truncated
        if moved:
            self.state.last_obs = self._observe()
        return self._copy_obs(self.state.last_obs), float(reward), terminated, truncated, self._info(invalid)

    def action_masks(self) -> np.ndarray:
        """Valid actions of the current step (bool, (K+1,), index 0 = STOP), as in ``obs["action_mask"]``.

        sb3-contrib's MaskablePPO reads it (through ``get_wrapper_attr`` under any wrapper).
        """
        if self.episode is None:
            raise RuntimeError("action_masks() needs an episode; call reset() first.")
        return self.state.last_obs["action_mask"].astype(bool)

    def render(self):
        """Top-down map (rgb_array) of the house, reference path, trajectory and candidates."""
        if self.render_mode != "rgb_array" or self.state.episode is None:
            return None
        return self.topdown()

    def topdown(self) -> np.ndarray:
        """The top-down map of the current episode as an RGB image, whatever the render mode."""
        from vlnce_gym.sensors.topdown import draw_topdown

        st = self.state
        if st.episode is None:
            raise RuntimeError("no episode has started; call reset() before topdown().")
        return draw_topdown(st.house, st.episode, np.array(st.trajectory), st.pose, st.candidates,
                            self.config.agent_radius)

    def close(self) -> None:
        """Release the SAPIEN scene."""
        self._rig = None
        self._built = None
        self._scene_id = None

    # ------------------------------------------------------------------ helpers
    def _index_of(self, episode_id) -> int:
        for i in range(len(self.episodes)):
            if str(self.episodes[i].episode_id) == str(episode_id):
                return i
        raise ValueError(f"no episode with id {episode_id!r} in this split.")

    def _observe(self) -> dict:
        depth = None
        t = time.perf_counter()
        if self._rig is not None:
            check_same_process(self._scene_pid)
            if isinstance(self.state.house, MeshScene):  # the eye follows the mesh's floor height
                self._rig.camera_height = (self.config.sensor.camera_height
                                           + self.state.grid.height_at(self.state.pose[:2]))
            obs = self._rig.capture(self.state.pose)
            depth = obs.get("depth")
        else:
            obs = {k: np.zeros(sp.shape, sp.dtype) for k, sp in self.observation_space.spaces.items()
                   if k in ("rgb", "depth", "semantic")}
        t1 = time.perf_counter()
        self.state.clock["render"] += t1 - t
        query = WaypointQuery(self.state.pose.copy(), self.state.grid, self.state.house.layout, depth)
        self.state.candidates = self.predictor.predict(query, self.config.num_candidates)
        self.state.clock["candidates"] += time.perf_counter() - t1
        mask = np.zeros(self.config.num_candidates + 1, dtype=np.int8)
        mask[0] = 1
        mask[1:] = valid_mask(self.state.candidates)
        obs["candidates"] = self.state.candidates.astype(np.float32)
        obs["action_mask"] = mask
        obs["instruction"] = clean_instruction(self.state.episode.instruction_text)
        return obs

    @staticmethod
    def _copy_obs(obs: dict) -> dict:
        return {k: (v.copy() if isinstance(v, np.ndarray) else v) for k, v in obs.items()}

    def oracle_action(self, ends: list | None = None) -> int:
        """The shortest-path teacher's action (privileged: reads the goal's geodesic field).

        STOP within ``ORACLE_STOP_DISTANCE`` of the goal; otherwise the candidate whose end is nearest
        the goal along the geodesic. When no candidate gets nearer by ``ORACLE_MIN_PROGRESS``, it
        prefers a candidate ending away from where the agent has already been (at least
        ``ORACLE_REVISIT_RADIUS`` from every pose of the trajectory), so it explores out of a dead
        end instead of shuttling between two poses until ``max_steps``. ``ends``: this step's
        :meth:`_candidate_ends`, when already simulated.
        """
        d = float(self.state.field.distance(self.state.pose[:2]))
        if d < ORACLE_STOP_DISTANCE:
            return 0
        ends = self._candidate_ends() if ends is None else ends
        if not ends:
            return 0
        best, best_d, _ = min(ends, key=lambda e: e[1])
        if best_d < d - ORACLE_MIN_PROGRESS:
            return best
        if d < self.config.success_distance:
            return 0
        visited = np.asarray(self.state.trajectory, dtype=float)[:, :2]  # only at a dead end
        fresh = [e for e in ends if np.min(np.linalg.norm(visited - e[2], axis=1)) >= ORACLE_REVISIT_RADIUS]
        return min(fresh, key=lambda e: e[1])[0] if fresh else best

    def _candidate_ends(self) -> list[tuple[int, float, np.ndarray]]:
        """(action, the goal's geodesic distance from its end, the end's position) per valid candidate."""
        ends = []
        for i, ((heading, dist, _), ok) in enumerate(zip(self.state.candidates, valid_mask(self.state.candidates), strict=True)):
            if not ok:
                continue
            end = move_to_waypoint(self.state.grid, self.state.pose, float(heading), float(dist),
                                   self.config.step_size).poses[-1][:2]
            ends.append((i + 1, float(self.state.field.distance(end)), end))
        return ends

    def oracle_distances(self, ends: list | None = None) -> list[float | None]:
        """The goal's geodesic distance after each action: entry 0 (STOP) where the agent stands,
        entry k+1 from candidate k's end, ``None`` where candidate k is masked (privileged)."""
        out: list[float | None] = [round(float(self.state.field.distance(self.state.pose[:2])), 3)]
        out += [None] * len(self.state.candidates)
        for action, dist, _ in self._candidate_ends() if ends is None else ends:
            out[action] = round(dist, 3)
        return out

    def _info(self, invalid: bool) -> dict:
        ep = self.state.episode
        info = {
            "episode_id": ep.episode_id,
            "episode_index": self.state.index,
            "scene_id": ep.scene_id,
            "instruction": ep.instruction_text,
            "distance_to_goal": float(self.state.field.distance(self.state.pose[:2])),
            "steps": self.state.steps,
            "collisions": self.state.collisions,
            "invalid_action": bool(invalid),
            "invalid_actions": self.state.invalid_actions,
            "agent_pose": self.state.pose.astype(float).tolist(),
        }
        if self.config.teacher and self.state.done:
            info["oracle_action"], info["oracle_distances"] = 0, []
        elif self.config.teacher:
            ends = self._candidate_ends()  # simulated once for both keys
            info["oracle_action"], info["oracle_distances"] = self.oracle_action(ends), self.oracle_distances(ends)
        return info

    def episode_record(self) -> dict:
        """Everything the metrics need, from the recorded trajectory (see ``metrics.episode_metrics``)."""
        st = self.state
        if st.episode is None or st.field is None:
            raise RuntimeError("no episode has started; call reset() before episode_record().")
        path = np.array(st.trajectory)[:, :2]
        reference = self.episodes.ndtw_reference(st.episode)[:, :2]
        geodesics = st.field.distance(path)
        if isinstance(st.house, MeshScene):  # 3-D points as VLN-CE's measures use (stairs)
            path = np.c_[path, [st.grid.height_at(p) for p in path]]
            reference = self.episodes.ndtw_reference(st.episode)[:, :3]
        return {
            "path": path,
            "reference_path": reference,
            "dtw_method": self.episodes.dtw_method(self.config.dtw),
            "geodesics": geodesics,
            "start_geodesic": st.start_geodesic,
            "called_stop": st.called_stop,
            "steps": st.steps,
            "collisions": st.collisions,
            "timing": dict(st.clock),
        }
