"""Wall distance and direction in both arenas, and the ring fit."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lure import RingArena, SquareArena, fit_arena, fit_ring
from lure.arena import arena_from_dict


def test_square_wall_distance_and_direction():
    a = SquareArena()
    xy = np.array([[0.5, 0.5], [0.1, 0.5], [0.5, 0.95], [0.98, 0.02], [-0.1, 0.5]])
    np.testing.assert_allclose(a.wall_distance(xy), [0.5, 0.1, 0.05, 0.02, -0.1])
    np.testing.assert_allclose(a.wall_direction(xy[1:3]), [[-1, 0], [0, 1]])
    assert a.contains(xy).tolist() == [True, True, True, True, False]


def test_ring_wall_distance_and_direction():
    a = RingArena(centre=(0.5, 0.5), r_inner=0.2, r_outer=0.3)
    xy = np.array([[0.72, 0.5], [0.5, 0.79], [0.5, 0.5], [0.5, 0.85]])
    np.testing.assert_allclose(a.wall_distance(xy), [0.02, 0.01, -0.2, -0.05], atol=1e-12)
    np.testing.assert_allclose(a.wall_direction(xy[:2]), [[-1, 0], [0, 1]], atol=1e-12)
    assert a.contains(xy).tolist() == [True, True, False, False]
    assert a.max_wall_distance == pytest.approx(0.05)


@given(st.floats(-2, 2), st.floats(-2, 2))
def test_clamp_lands_inside(x, y):
    for a in (SquareArena(), RingArena((0.5, 0.5), 0.2, 0.3)):
        p = a.clamp(np.array([x, y]), margin=0.01)
        assert a.wall_distance(p) >= 0.01 - 1e-9


def test_vectorised_shapes():
    a = RingArena((0.5, 0.5), 0.2, 0.3)
    xy = np.random.default_rng(0).uniform(0, 1, (7, 5, 2))
    assert a.wall_distance(xy).shape == (7, 5)
    assert a.wall_direction(xy).shape == (7, 5, 2)


def test_fit_ring_recovers_annulus():
    rng = np.random.default_rng(1)
    r = rng.uniform(0.185, 0.295, 50_000)
    th = rng.uniform(-np.pi, np.pi, r.size)
    pts = np.stack([0.57 + r * np.cos(th), 0.58 + r * np.sin(th)], -1)
    ring = fit_arena(pts)
    assert isinstance(ring, RingArena)
    assert ring.centre == pytest.approx((0.57, 0.58), abs=2e-3)
    assert ring.r_inner == pytest.approx(0.18, abs=3e-3)
    assert ring.r_outer == pytest.approx(0.30, abs=3e-3)
    assert fit_ring(pts).to_dict() == ring.to_dict()


def test_fit_square_for_filled_tank():
    pts = np.random.default_rng(2).uniform(0.01, 0.99, (20_000, 2))
    sq = fit_arena(pts)
    assert isinstance(sq, SquareArena)
    assert sq.size == pytest.approx(0.99, abs=0.005)  # points span 0.98 m, + body margins


def test_round_trip_dict():
    for a in (SquareArena(), RingArena((0.5, 0.4), 0.1, 0.2)):
        assert arena_from_dict(a.to_dict()) == a
