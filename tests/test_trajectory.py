"""Derived quantities on hand-made trajectories with known answers."""

import numpy as np
import pytest

from lure import SquareArena, Trajectory
from lure.trajectory import interpolate_gaps, wrap_angle

FPS = 15.0


def line(speed=0.1, n=100, heading=0.3):
    t = np.arange(n) / FPS
    xy = np.stack([0.2 + speed * t * np.cos(heading), 0.2 + speed * t * np.sin(heading)], -1)
    return Trajectory(xy[:, None, :], FPS, SquareArena())


def circle(radius=0.1, omega=1.5, n=200):
    t = np.arange(n) / FPS
    xy = np.stack([0.5 + radius * np.cos(omega * t), 0.5 + radius * np.sin(omega * t)], -1)
    return Trajectory(xy[:, None, :], FPS, SquareArena())


def test_straight_line_speed_and_heading():
    tr = line(speed=0.12, heading=0.3)
    np.testing.assert_allclose(tr.speed, 0.12, rtol=1e-9)
    np.testing.assert_allclose(tr.heading, 0.3, atol=1e-9)
    np.testing.assert_allclose(tr.angular_speed, 0.0, atol=1e-9)


def test_circle_angular_speed():
    tr = circle(radius=0.1, omega=1.5)
    # central differences: the chord speed and the exact turn rate in the interior
    inner = slice(2, -2)
    np.testing.assert_allclose(tr.angular_speed[inner], 1.5, rtol=1e-6)
    v_chord = 0.1 * np.sin(1.5 / FPS) * FPS
    np.testing.assert_allclose(tr.speed[inner], v_chord, rtol=1e-9)


def test_clockwise_circle_is_negative():
    tr = circle(omega=-2.0)
    np.testing.assert_allclose(tr.angular_speed[2:-2], -2.0, rtol=1e-6)


def test_heading_wraps_across_pi():
    # a path heading west and turning across +-pi: no 2*pi jump in angular speed
    t = np.arange(60) / FPS
    omega = 0.8
    xy = np.stack([0.5 + 0.1 * np.cos(omega * t + np.pi / 2),
                   0.5 + 0.1 * np.sin(omega * t + np.pi / 2)], -1)
    tr = Trajectory(xy[:, None], FPS)
    assert np.nanmax(np.abs(tr.angular_speed[2:-2] - omega)) < 1e-6


def test_wrap_angle_range():
    a = np.linspace(-20, 20, 1001)
    w = wrap_angle(a)
    assert np.all(w > -np.pi) and np.all(w <= np.pi)
    np.testing.assert_allclose(np.cos(w), np.cos(a), atol=1e-12)
    assert wrap_angle(np.array([-np.pi]))[0] == np.pi


def test_short_gaps_interpolated_long_gaps_stay_nan():
    tr = line(n=60)
    pos = tr.positions.copy()
    pos[10:13] = np.nan  # 3 frames
    pos[30:45] = np.nan  # 15 frames
    filled = interpolate_gaps(pos, max_gap=5)
    np.testing.assert_allclose(filled[10:13], tr.positions[10:13], atol=1e-12)
    assert np.isnan(filled[30:45]).all()
    gappy = Trajectory(filled, FPS, SquareArena())
    # NaN propagates into the stencil; it is never turned into zero
    assert np.isnan(gappy.speed[29:46]).all()
    assert np.isfinite(gappy.speed[:29]).all()


def test_leading_gap_is_not_extrapolated():
    pos = line(n=30).positions.copy()
    pos[:3] = np.nan
    assert np.isnan(interpolate_gaps(pos, 10)[:3]).all()


def test_bad_shapes_and_roles_rejected():
    with pytest.raises(ValueError):
        Trajectory(np.zeros((10, 2)), FPS)
    with pytest.raises(ValueError):
        Trajectory(np.zeros((10, 2, 2)), FPS, roles=("fish", "shark"))
    with pytest.raises(ValueError):
        Trajectory(np.zeros((10, 2, 2)), 0.0)


def test_no_identities_refuses_speeds():
    tr = Trajectory(np.zeros((10, 2, 2)), FPS, identities=False)
    with pytest.raises(ValueError, match="identities"):
        _ = tr.speed
