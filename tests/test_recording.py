"""RecordEpisode (GIF through imageio) and the panorama strip's candidate marks."""

from __future__ import annotations

import gymnasium as gym
import imageio.v3 as iio
import numpy as np
import pytest

from agents.base import make_agent
from agents.runner import run_episode
from vlnce_gym.recording import CANDIDATE, CHOSEN, RecordEpisode, episode_frame, panorama_strip, write_video


def test_strip_marks_candidates_at_their_heading() -> None:
    """Heading 0 (front) is ticked at the strip's middle view, +90 deg (left) three views left."""
    rgb = np.zeros((12, 16, 16, 3), np.uint8)
    cands = np.array([[0.0, 2.0, 1.0], [np.pi / 2, 1.0, 1.0], [1.0, 1.0, 0.0]], np.float32)
    strip = panorama_strip(rgb, cands, chosen=2, labels=False)
    bar = strip[16:]
    cols = lambda c: np.flatnonzero(np.all(bar[0] == c, axis=-1))  # noqa: E731
    front, left = cols(CANDIDATE), cols(CHOSEN)
    assert abs(front.mean() - 6.5 * 16) < 3  # view 0 sits at position 6 of 12 (centre 6.5)
    assert abs(left.mean() - 3.5 * 16) < 3  # view 3 (90 deg left) sits at position 3
    assert len(cols(CANDIDATE)) < 8  # the invalid candidate is not marked
    assert strip.shape == (16 + bar.shape[0], 12 * 16, 3)


@pytest.mark.render
def test_record_episode_writes_gif(tmp_path) -> None:
    """One GIF per episode, one frame per reset/step, map above the panorama strip."""
    env = gym.make("VLNCE-Waypoint-v0", split="val_unseen", render_mode="rgb_array",
                   sensor={"width": 32, "height": 32})
    env = RecordEpisode(env, tmp_path, fps=4, width=320)
    r = run_episode(env, make_agent("forward", {"max_moves": 2}), 0)
    assert [p.name for p in env.written] == ["episode-00000.gif"]
    frames = iio.imread(env.written[0], index=None)
    assert frames.shape[0] == r["steps"] + 1 and frames.shape[2] == 320
    assert frames.std() > 10  # not a blank picture
    env.close()


def test_frame_and_writer_errors(tmp_path) -> None:
    """Frames get an even height; unknown formats and empty videos explain themselves."""
    frame = episode_frame(np.zeros((33, 50, 3), np.uint8), np.zeros((5, 100, 3), np.uint8), width=64)
    assert frame.shape[1] == 64 and frame.shape[0] % 2 == 0
    with pytest.raises(ValueError, match="gif or .mp4"):
        write_video(tmp_path / "x.avi", [frame])
    with pytest.raises(ValueError, match="no frames"):
        write_video(tmp_path / "x.gif", [])
    with pytest.raises(ValueError, match="'gif' or 'mp4'"):
        RecordEpisode(gym.make("VLNCE-Waypoint-v0", render=False), tmp_path, fmt="webm")
