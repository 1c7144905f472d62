"""Tests for vlnce_gym.metrics with hand-computed values."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vlnce_gym import metrics as m


def _dtw_reference(p: np.ndarray, r: np.ndarray) -> float:
    """Plain O(NM) DTW, written independently of the module."""
    n, k = len(p), len(r)
    acc = np.full((n + 1, k + 1), np.inf)
    acc[0, 0] = 0.0
    for i in range(1, n + 1):
        for j in range(1, k + 1):
            c = float(np.linalg.norm(p[i - 1] - r[j - 1]))
            acc[i, j] = c + min(acc[i - 1, j], acc[i, j - 1], acc[i - 1, j - 1])
    return float(acc[n, k])


# ---------------------------------------------------------------- tl / ne / sr


def test_tl_345_path() -> None:
    """TL sums Euclidean segments: 3 + 4 and a single 3-4-5 hypotenuse."""
    assert m.tl([[0, 0], [3, 0], [3, 4]]) == pytest.approx(7.0)
    assert m.tl([[0, 0, 0], [3, 4, 0]]) == pytest.approx(5.0)


def test_tl_single_point() -> None:
    """A one-point path has zero length."""
    assert m.tl([[1.5, -2.0, 0.3]]) == 0.0


def test_ne_and_success_radius() -> None:
    """NE is the final geodesic; SR needs stop and a distance strictly under the radius."""
    assert m.ne(2.9) == pytest.approx(2.9)
    assert m.success(2.9, True) == 1.0
    assert m.success(3.1, True) == 0.0
    assert m.success(2.9, False) == 0.0  # close but never stopped
    assert m.success(3.0, True) == 0.0  # strict inequality
    assert m.success(3.1, True, radius=3.5) == 1.0


def test_oracle_success_passes_through_then_leaves() -> None:
    """OSR counts a pass within 3 m even if the agent leaves again."""
    assert m.oracle_success([8.0, 5.0, 2.5, 4.0, 9.0]) == 1.0
    assert m.oracle_success([8.0, 5.0, 3.0, 4.0]) == 0.0
    assert m.oracle_success([8.0, 5.0, 2.5], radius=2.0) == 0.0


# ---------------------------------------------------------------------- spl


def test_spl_hand_cases() -> None:
    """SPL = succ * l / max(l, p) on hand cases, including l = 0."""
    assert m.spl(1.0, 10.0, 12.5) == pytest.approx(0.8)
    assert m.spl(1.0, 10.0, 8.0) == pytest.approx(1.0)  # shorter than geodesic: capped
    assert m.spl(0.0, 10.0, 12.5) == 0.0
    assert m.spl(1.0, 0.0, 4.0) == 1.0
    assert m.spl(0.0, 0.0, 4.0) == 0.0


# ---------------------------------------------------------------------- dtw


def test_dtw_hand_computed() -> None:
    """DTW on tiny sequences whose cost matrix is worked out by hand."""
    # cost rows (P vs R): [0,2], [1,1], [2,0]
    # D = [[0,2],[1,1],[3,1]] -> 1
    p = [[0, 0], [1, 0], [2, 0]]
    r = [[0, 0], [2, 0]]
    assert m.dtw(p, r) == pytest.approx(1.0)
    assert m.dtw(r, p) == pytest.approx(1.0)
    # single point vs path: sum of distances to every reference point
    assert m.dtw([[0, 0]], [[0, 0], [3, 4], [6, 8]]) == pytest.approx(0 + 5 + 10)
    assert m.dtw([[0, 0]], [[3, 4]]) == pytest.approx(5.0)


@pytest.mark.parametrize("seed", [0, 1, 2, 3, 4])
def test_dtw_matches_plain_reference(seed: int) -> None:
    """The vectorized DTW equals a plain O(NM) double loop."""
    rng = np.random.default_rng(seed)
    n, k = rng.integers(1, 25, size=2)
    p = rng.normal(size=(n, 3)) * 2.0
    r = np.cumsum(rng.normal(size=(k, 3)), axis=0)
    assert m.dtw(p, r) == pytest.approx(_dtw_reference(p, r), rel=1e-9, abs=1e-9)


# --------------------------------------------------------------- ndtw / sdtw


def test_ndtw_identical_is_one() -> None:
    """The nDTW is exactly 1.0 when the path equals the reference."""
    r = np.array([[0.0, 0.0], [1.0, 0.5], [2.0, 1.5], [4.0, 1.5]])
    assert m.ndtw(r, r) == 1.0
    assert m.ndtw(r.copy(), r, threshold=0.1) == 1.0


def test_ndtw_hand_value_and_monotone_shift() -> None:
    """The nDTW matches hand values and drops as the path shifts away."""
    p = [[0, 0], [1, 0], [2, 0]]
    r = [[0, 0], [2, 0]]
    assert m.ndtw(p, r) == pytest.approx(math.exp(-1.0 / 6.0))
    ref = np.stack([np.linspace(0, 10, 21), np.zeros(21)], axis=1)
    scores = [m.ndtw(ref + [0.0, s], ref) for s in (0.0, 0.5, 1.0, 2.0, 4.0)]
    assert scores[0] == 1.0
    assert all(a > b for a, b in zip(scores, scores[1:], strict=False))
    # constant lateral shift s: DTW = 21 * s, nDTW = exp(-s / 3)
    assert scores[2] == pytest.approx(math.exp(-1.0 / 3.0))


def test_sdtw() -> None:
    """SDTW is zero on failure and nDTW on success."""
    assert m.sdtw(0.0, 0.9) == 0.0
    assert m.sdtw(1.0, 0.9) == pytest.approx(0.9)


# --------------------------------------------------------- episode / summary


def _episode(**over: object) -> dict:
    kw = dict(
        path=np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]]),
        reference_path=np.array([[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]]),
        geodesics=[6.0, 4.0, 2.0],
        start_geodesic=5.6,
        called_stop=True,
        steps=12,
        collisions=1,
    )
    kw.update(over)
    return m.episode_metrics(**kw)


def test_episode_metrics_hand_episode() -> None:
    """A hand-made successful episode yields the expected metrics."""
    ep = _episode()
    assert list(ep) == list(m.METRIC_KEYS)
    assert ep["ne"] == pytest.approx(2.0)
    assert ep["tl"] == pytest.approx(7.0)
    assert ep["sr"] == 1.0 and ep["osr"] == 1.0
    assert ep["spl"] == pytest.approx(0.8)  # 5.6 / max(5.6, 7)
    assert ep["ndtw"] == 1.0 and ep["sdtw"] == 1.0
    assert ep["steps"] == 12 and isinstance(ep["steps"], int)
    assert ep["collisions"] == 1 and isinstance(ep["collisions"], int)
    assert all(math.isfinite(float(v)) for v in ep.values())


def test_episode_metrics_failure() -> None:
    """An episode that never stops fails SR, SPL and SDTW but keeps OSR."""
    ep = _episode(called_stop=False, geodesics=[6.0, 2.0, 3.5])
    assert ep["ne"] == pytest.approx(3.5)
    assert ep["sr"] == 0.0 and ep["osr"] == 1.0
    assert ep["spl"] == 0.0 and ep["sdtw"] == 0.0
    assert 0.0 < ep["ndtw"] <= 1.0


def test_summarize_means() -> None:
    """Summaries average every key and count episodes."""
    a = _episode()
    b = _episode(called_stop=False, steps=20, collisions=4)
    s = m.summarize([a, b])
    assert s["episodes"] == 2
    assert s["sr"] == pytest.approx(0.5)
    assert s["spl"] == pytest.approx(0.4)
    assert s["steps"] == pytest.approx(16.0)
    assert s["collisions"] == pytest.approx(2.5)
    assert set(s) == set(m.METRIC_KEYS) | {"episodes"}


def test_summarize_empty_raises() -> None:
    """Summarizing no episodes is an error with a clear message."""
    with pytest.raises(ValueError, match="no episodes"):
        m.summarize([])


def test_validation_errors() -> None:
    """Bad inputs raise ValueError with a helpful sentence."""
    with pytest.raises(ValueError, match="geodesics has 2 values but path has 3 points"):
        _episode(geodesics=[1.0, 2.0])
    with pytest.raises(ValueError, match="empty"):
        m.tl(np.zeros((0, 3)))
    with pytest.raises(ValueError, match="NaN or inf"):
        m.tl([[0.0, 0.0], [np.nan, 1.0]])
    with pytest.raises(ValueError, match="NaN or inf"):
        m.oracle_success([1.0, np.inf])
    with pytest.raises(ValueError, match="finite"):
        m.success(float("nan"), True)
    with pytest.raises(ValueError, match="same coordinates"):
        m.dtw([[0.0, 0.0]], [[0.0, 0.0, 0.0]])
    with pytest.raises(ValueError, match="2-D"):
        m.tl([0.0, 1.0, 2.0])
    with pytest.raises(ValueError, match="non-negative integer"):
        _episode(steps=-1)
    with pytest.raises(ValueError, match="positive"):
        m.ndtw([[0.0]], [[0.0]], threshold=0.0)
    with pytest.raises(ValueError, match="same metrics"):
        m.summarize([{"sr": 1.0}, {"spl": 1.0}])
