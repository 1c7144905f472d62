"""Tests of heatmap non-maximum suppression (vlnce_gym.waypoints.nms) on hand-made heatmaps."""

from __future__ import annotations

import numpy as np
import pytest

from vlnce_gym.waypoints.nms import DISTANCES, NUM_HEADINGS, heading_of_bin, nms


def blank() -> np.ndarray:
    """An all-zero (120, 12) heatmap."""
    return np.zeros((NUM_HEADINGS, len(DISTANCES)))


def test_bins_and_distances() -> None:
    """120 heading bins of 3 degrees; 12 distances from 0.25 to 3.0 m every 0.25 m."""
    assert NUM_HEADINGS == 120
    assert DISTANCES == pytest.approx(np.arange(1, 13) * 0.25)


def test_heading_of_bin_hand_values() -> None:
    """Bin 0 is ahead, bin 30 is +90 deg, bin 60 wraps to -180 deg, bin 119 is -3 deg."""
    got = heading_of_bin(np.array([0, 30, 60, 90, 119]))
    assert got == pytest.approx(np.deg2rad([0.0, 90.0, -180.0, -90.0, -3.0]))
    assert float(heading_of_bin(1)) == pytest.approx(np.deg2rad(3.0))


def test_single_peak() -> None:
    """One bump gives exactly its peak cell and score."""
    h = blank()
    h[30, 5] = 1.0
    h[29, 5] = h[31, 5] = h[30, 4] = 0.6
    assert nms(h, 5) == [(30, 5, 1.0)]


def test_close_peaks_keep_stronger() -> None:
    """Two peaks 2 heading bins apart (inside the 7-bin window) give only the stronger one."""
    h = blank()
    h[30, 5] = 0.8
    h[32, 6] = 1.0
    assert nms(h, 5) == [(32, 6, 1.0)]


def test_far_peaks_both_kept_strongest_first() -> None:
    """Peaks 10 heading bins apart are both returned, strongest first."""
    h = blank()
    h[30, 5] = 0.7
    h[40, 5] = 0.9
    assert nms(h, 5) == [(40, 5, 0.9), (30, 5, 0.7)]


def test_wraparound_neighbours_suppressed() -> None:
    """Bins 0 and 119 are neighbours across the wrap: only the stronger survives."""
    h = blank()
    h[0, 3] = 0.9
    h[119, 3] = 1.0
    assert nms(h, 5) == [(119, 3, 1.0)]
    h = blank()
    h[1, 3] = 1.0
    h[118, 3] = 0.9  # 3 bins apart across the wrap, still inside the window
    assert nms(h, 5) == [(1, 3, 1.0)]


def test_wraparound_beyond_window_kept() -> None:
    """Bins 2 and 117 are 5 bins apart across the wrap, outside a 7-bin window: both kept."""
    h = blank()
    h[2, 3] = 1.0
    h[117, 3] = 0.9
    assert nms(h, 5) == [(2, 3, 1.0), (117, 3, 0.9)]


def test_plateau_gives_one_peak() -> None:
    """A flat plateau of equal scores yields a single peak."""
    h = blank()
    h[50:53, 4:7] = 0.5
    out = nms(h, 5)
    assert len(out) == 1 and out[0][2] == 0.5
    assert 50 <= out[0][0] <= 52 and 4 <= out[0][1] <= 6


def test_k_limits_count() -> None:
    """k caps the number of peaks and keeps the strongest; k = 0 gives none."""
    h = blank()
    scores = [0.3, 0.9, 0.5, 0.7, 0.6]
    for n, s in enumerate(scores):
        h[n * 20, 6] = s
    assert nms(h, 3) == [(20, 6, 0.9), (60, 6, 0.7), (80, 6, 0.6)]
    assert len(nms(h, 10)) == 5
    assert nms(h, 0) == []


def test_threshold_removes_weak_peaks() -> None:
    """Peaks at or below the threshold are dropped."""
    h = blank()
    h[10, 2] = 0.04
    h[60, 2] = 0.05
    h[100, 2] = 0.2
    assert nms(h, 5) == [(100, 2, 0.2)]
    assert nms(h, 5, threshold=0.3) == []
    assert [p[0] for p in nms(h, 5, threshold=0.01)] == [100, 60, 10]


def test_all_zero_heatmap() -> None:
    """An empty heatmap has no peaks."""
    assert nms(blank(), 5) == []


def test_custom_window() -> None:
    """A narrower window keeps peaks that the default window merges."""
    h = blank()
    h[30, 5] = 1.0
    h[32, 5] = 0.8
    assert len(nms(h, 5)) == 1
    assert nms(h, 5, window=(3, 3)) == [(30, 5, 1.0), (32, 5, 0.8)]


def test_input_not_modified() -> None:
    """nms leaves its input heatmap untouched."""
    h = blank()
    h[30, 5] = 1.0
    before = h.copy()
    nms(h, 3)
    assert (h == before).all()


@pytest.mark.parametrize("shape", [(120,), (120, 12, 1), (2, 3, 4)])
def test_bad_shape_rejected(shape) -> None:
    """Heatmaps that are not 2-D raise ValueError."""
    with pytest.raises(ValueError, match="2-D"):
        nms(np.zeros(shape), 5)


def test_negative_k_rejected() -> None:
    """A negative k raises ValueError."""
    with pytest.raises(ValueError, match="k"):
        nms(blank(), -1)
