"""Features and the biomimetic score on cases with known answers."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from lure import RingArena, SquareArena, Trajectory
from lure.features import feature_samples, pair_distances, polarisation
from lure.score import Bins, Scorer, default_bins, hellinger, similarity

FPS = 15.0


def group(headings, n=120, speed=0.1, spacing=0.05):
    """Agents on parallel lines moving with the given constant headings."""
    t = np.arange(n) / FPS
    pos = []
    for i, h in enumerate(headings):
        start = np.array([0.5, 0.3 + i * spacing])
        pos.append(start + speed * t[:, None] * np.array([np.cos(h), np.sin(h)]))
    return Trajectory(np.stack(pos, 1), FPS, SquareArena())


def test_aligned_group_polarisation_one():
    s = feature_samples(group([0.2, 0.2, 0.2]), focal=None)
    np.testing.assert_allclose(s["P"], 1.0)


def test_opposed_pair_polarisation_zero():
    s = feature_samples(group([0.0, np.pi]), focal=None)
    np.testing.assert_allclose(s["P"], 0.0, atol=1e-12)


def test_polarisation_skips_unknown_headings():
    h = np.array([[0.0, 0.0, np.nan], [0.0, np.nan, np.nan]])
    p = polarisation(h)
    assert p[0] == pytest.approx(1.0) and np.isnan(p[1])


def test_pair_distances_known():
    pos = np.array([[[0, 0], [3, 4], [0, 1]]], float)
    np.testing.assert_allclose(pair_distances(pos), [[5.0, 1.0, np.sqrt(9 + 9)]])


def test_speed_and_wall_samples():
    tr = group([0.0], speed=0.08, n=30)
    s = feature_samples(tr, focal=None)
    np.testing.assert_allclose(s["L"], 0.08)
    np.testing.assert_allclose(s["W"], 0.3)  # y = 0.3 is the nearest wall distance


def test_ring_wall_samples():
    ring = RingArena((0.5, 0.5), 0.2, 0.3)
    t = np.arange(300) / FPS
    r = 0.28
    xy = np.stack([0.5 + r * np.cos(0.4 * t), 0.5 + r * np.sin(0.4 * t)], -1)
    s = feature_samples(Trajectory(xy[:, None], FPS, ring), focal=None)
    np.testing.assert_allclose(s["W"], 0.02, atol=1e-12)


def test_focal_robot_scores_own_speed_and_group_distances():
    tr = group([0.0, 0.0, 0.0]).with_roles(("fish", "robot", "fish"))
    s = feature_samples(tr)
    assert len(s["L"]) == tr.n_frames  # only the robot's speeds
    assert len(s["D"]) == 3 * tr.n_frames  # every pair of the group


hist = st.lists(st.integers(0, 50), min_size=5, max_size=5).filter(lambda v: sum(v) > 0)


@given(hist, hist)
def test_hellinger_bounds_and_symmetry(p, q):
    h = hellinger(np.array(p), np.array(q))
    assert 0.0 <= h <= 1.0
    assert h == pytest.approx(hellinger(np.array(q), np.array(p)))
    assert hellinger(np.array(p), np.array(p)) == pytest.approx(0.0, abs=1e-7)


def test_hellinger_disjoint_is_one():
    assert hellinger(np.array([1, 0]), np.array([0, 3])) == pytest.approx(1.0)


def test_empty_histogram_raises():
    with pytest.raises(ValueError):
        hellinger(np.zeros(3), np.ones(3))


@settings(max_examples=30, deadline=None)
@given(st.integers(0, 10_000))
def test_score_of_itself_is_one(seed):
    rng = np.random.default_rng(seed)
    pos = np.cumsum(rng.normal(0, 0.005, (200, 3, 2)), 0) + 0.5
    tr = Trajectory(pos, FPS, SquareArena())
    sc = Scorer([tr])
    s = sc.score(tr, focal=None)
    for k, v in s.items():
        assert v == pytest.approx(1.0), k


def test_similarity_is_symmetric_and_bounded():
    rng = np.random.default_rng(3)
    a = {k: rng.integers(0, 9, 30).astype(float) + 0.1 for k in "DLAPW"}
    b = {k: rng.integers(0, 9, 30).astype(float) + 0.1 for k in "DLAPW"}
    sab, sba = similarity(a, b), similarity(b, a)
    for k in sab:
        assert sab[k] == pytest.approx(sba[k])
        assert 0.0 <= sab[k] <= 1.0


def test_out_of_range_values_are_clipped_not_dropped():
    bins = default_bins(SquareArena())
    c = bins.counts({"D": [5.0], "L": [9.0], "A": [-99.0], "P": [0.5], "W": [-0.1]})
    assert c["L"][-1] == 1 and c["A"][0] == 1 and c["D"][-1] == 1 and c["W"][0] == 1


def test_bins_validation():
    with pytest.raises(ValueError):
        Bins({"D": (0, 1), "L": (0, 1), "A": (0, 1), "P": (0, 1)})
    with pytest.raises(ValueError):
        Bins({k: (1, 1) for k in "DLAPW"})


def test_faster_robot_scores_lower():
    fish = [group([0.0, 0.1, -0.1], speed=0.1, n=200)]
    sc = Scorer(fish)
    slow = group([0.0, 0.1, -0.1], speed=0.1, n=200).with_roles(("robot", "fish", "fish"))
    fast = group([0.0, 0.1, -0.1], speed=0.25, n=200).with_roles(("robot", "fish", "fish"))
    assert sc.score(fast)["L"] < sc.score(slow)["L"]
