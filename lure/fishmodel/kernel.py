"""Numba kernel of the burst-and-coast model: exact event-driven kicks, sampled per frame.

State, per replica ``r`` and fish ``i`` (arrays of shape ``(R, N)``): the time ``t0`` and
position ``(px, py)`` at which the current kick started, its heading ``phi``, peak speed
``v0`` and duration ``tau``. Between kicks a fish glides along ``phi`` with speed
``v0 exp(-(t - t0)/tau0)``, so its position at any time is known in closed form; kicks of
different fish are processed in time order, each fish perceiving the others where they
are at that instant. Randomness comes from one splitmix64 stream per replica (``rng``),
so results do not depend on how replicas are batched or stepped.

Other agents (robots, lures) are ``(R, M, 2)`` positions at time ``t_start`` and
velocities, extrapolated linearly within the step; NaN positions mean "absent".
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .params import KERNEL_ORDER

_EXPECTED = ("v_mean", "v_min", "v_cut", "p_mem", "p_copy", "tau_min", "tau_mean", "tau0",
             "gamma_rand", "alpha_wall", "gamma_wall", "l_wall", "gamma_att", "d0_att",
             "d1_att", "l_att", "gamma_ali", "l_ali", "n_neighbours", "margin", "noise")
if KERNEL_ORDER != _EXPECTED:  # the indices below are compile-time constants
    raise ImportError("FishParams fields changed: update lure/fishmodel/kernel.py")
(V_MEAN, V_MIN, V_CUT, P_MEM, P_COPY, TAU_MIN, TAU_MEAN, TAU0, G_RAND, ALPHA_W, G_WALL,
 L_WALL, G_ATT, D0_ATT, D1_ATT, L_ATT, G_ALI, L_ALI, N_NEIGH, MARGIN, NOISE) = range(21)

SQUARE, RING = 0, 1
ITER_MAX = 100  # kick redraws before a fish gives up and stays put for one kick
ITER_TANGENT = 50  # after this many redraws, turn along the nearest wall
_GOLDEN = np.uint64(0x9E3779B97F4A7C15)
_MIX1 = np.uint64(0xBF58476D1CE4E5B9)
_MIX2 = np.uint64(0x94D049BB133111EB)


@njit(cache=True)
def uniform(rng: np.ndarray, r: int) -> float:
    """Next number in (0, 1] of replica ``r``'s splitmix64 stream."""
    z = rng[r] + _GOLDEN
    rng[r] = z
    z = (z ^ (z >> np.uint64(30))) * _MIX1
    z = (z ^ (z >> np.uint64(27))) * _MIX2
    z = z ^ (z >> np.uint64(31))
    return ((z >> np.uint64(11)) + np.uint64(1)) * (1.0 / 9007199254740992.0)


@njit(cache=True)
def _gauss(rng: np.ndarray, r: int) -> float:
    return np.sqrt(-2.0 * np.log(uniform(rng, r))) * np.cos(2.0 * np.pi * uniform(rng, r))


@njit(cache=True)
def _wrap(a: float) -> float:
    return (a + np.pi) % (2.0 * np.pi) - np.pi


@njit(cache=True)
def _glide(v: float, s: float, tau0: float) -> float:
    """Distance covered ``s`` seconds into a kick of peak speed ``v``."""
    return v * tau0 * (1.0 - np.exp(-s / tau0))


@njit(cache=True)
def _seg_centre_dist(x: float, y: float, dx: float, dy: float, cx: float, cy: float) -> float:
    """Smallest distance from ``(cx, cy)`` to the segment from (x, y) to (x+dx, y+dy)."""
    ll = dx * dx + dy * dy
    s = 0.0 if ll <= 0.0 else ((cx - x) * dx + (cy - y) * dy) / ll
    s = min(max(s, 0.0), 1.0)
    return np.hypot(x + s * dx - cx, y + s * dy - cy)


@njit(cache=True)
def segment_inside(kind: int, geo: np.ndarray, x: float, y: float, dx: float, dy: float,
                   m: float) -> bool:
    """Whether the whole straight segment stays at least ``m`` from every wall."""
    ex, ey = x + dx, y + dy
    if kind == SQUARE:
        return (geo[0] + m <= ex <= geo[2] - m) and (geo[1] + m <= ey <= geo[3] - m)
    if np.hypot(ex - geo[0], ey - geo[1]) > geo[3] - m:
        return False
    return _seg_centre_dist(x, y, dx, dy, geo[0], geo[1]) >= geo[2] + m


@njit(cache=True)
def _wall_one(d: float, normal: float, phi: float, gamma: float, lw: float) -> float:
    th = _wrap(phi - normal)  # heading relative to the direction of the wall
    return gamma * np.exp(-(d / lw) ** 2) * np.sin(th) * (1.0 + 0.7 * np.cos(2.0 * th))


@njit(cache=True)
def wall_turn(kind: int, geo: np.ndarray, x: float, y: float, phi: float, gamma: float,
              lw: float) -> tuple[float, float, float]:
    """Wall-avoidance turn summed over walls, f_w of the nearest wall, and its direction."""
    if kind == SQUARE:
        d0, d1, d2, d3 = x - geo[0], geo[2] - x, y - geo[1], geo[3] - y
        turn = (_wall_one(d0, np.pi, phi, gamma, lw) + _wall_one(d1, 0.0, phi, gamma, lw)
                + _wall_one(d2, -0.5 * np.pi, phi, gamma, lw)
                + _wall_one(d3, 0.5 * np.pi, phi, gamma, lw))
        dmin, nmin = d0, np.pi
        if d1 < dmin:
            dmin, nmin = d1, 0.0
        if d2 < dmin:
            dmin, nmin = d2, -0.5 * np.pi
        if d3 < dmin:
            dmin, nmin = d3, 0.5 * np.pi
    else:
        rad = np.hypot(x - geo[0], y - geo[1])
        a = np.arctan2(y - geo[1], x - geo[0])
        d_out, d_in = geo[3] - rad, rad - geo[2]
        turn = _wall_one(d_out, a, phi, gamma, lw) + _wall_one(d_in, a + np.pi, phi, gamma, lw)
        dmin, nmin = (d_out, a) if d_out <= d_in else (d_in, a + np.pi)
    return turn, np.exp(-(max(dmin, 0.0) / lw) ** 2), nmin


@njit(cache=True)
def _draw_speed(prm: np.ndarray, rng: np.ndarray, r: int) -> float:
    for _ in range(100):
        g3 = -np.log(uniform(rng, r) * uniform(rng, r) * uniform(rng, r)) / 3.0
        v = prm[V_MIN] + prm[V_MEAN] * g3
        if v <= prm[V_CUT]:
            return v
    return prm[V_CUT]


@njit(cache=True)
def _kick(r: int, i: int, t: float, t0: np.ndarray, px: np.ndarray, py: np.ndarray,
          phi: np.ndarray, v0: np.ndarray, tau: np.ndarray, rng: np.ndarray, prm: np.ndarray,
          kind: int, geo: np.ndarray, oxy: np.ndarray, ov: np.ndarray, t_ref: float,
          infl: np.ndarray, turn: np.ndarray, nspd: np.ndarray) -> None:
    """Start a new kick of fish ``i`` of replica ``r`` at time ``t``."""
    n, m_oth = t0.shape[1], oxy.shape[1]
    tau0 = prm[TAU0]
    ph = phi[r, i]
    s = _glide(v0[r, i], t - t0[r, i], tau0)
    x, y = px[r, i] + s * np.cos(ph), py[r, i] + s * np.sin(ph)
    # social influences of every perceived agent
    for j in range(n + m_oth):
        infl[j] = -1.0
        if j == i:
            continue
        if j < n:
            sj = _glide(v0[r, j], t - t0[r, j], tau0)
            phj = phi[r, j]
            xj, yj = px[r, j] + sj * np.cos(phj), py[r, j] + sj * np.sin(phj)
            spd, has_heading = v0[r, j], True
        else:
            k = j - n
            vx, vy = ov[r, k, 0], ov[r, k, 1]
            xj, yj = oxy[r, k, 0] + vx * (t - t_ref), oxy[r, k, 1] + vy * (t - t_ref)
            if not (np.isfinite(xj) and np.isfinite(yj)):
                continue
            spd = np.hypot(vx, vy)
            has_heading = spd > 1e-6
            phj = np.arctan2(vy, vx) if has_heading else 0.0
        dx, dy = xj - x, yj - y
        d = np.hypot(dx, dy)
        if d < 1e-9:
            continue
        if kind == RING and _seg_centre_dist(x, y, dx, dy, geo[0], geo[1]) < geo[2]:
            continue  # hidden behind the inner wall
        psi = _wrap(np.arctan2(dy, dx) - ph)
        dphi = (prm[G_ATT] * ((d - prm[D0_ATT]) / prm[D1_ATT]) / (1.0 + (d / prm[L_ATT]) ** 2)
                * np.sin(psi) * (1.0 + np.cos(psi)))
        if has_heading:
            da = _wrap(phj - ph)
            dphi += (prm[G_ALI] * np.exp(-(d / prm[L_ALI]) ** 2) * np.sin(da)
                     * (1.0 + 0.3 * np.cos(2.0 * da))
                     * (1.0 + 0.6 * np.cos(psi) - 0.32 * np.cos(2.0 * psi)))
        turn[j], infl[j], nspd[j] = dphi, abs(dphi), spd
    social, lead_speed = 0.0, -1.0
    for q in range(int(prm[N_NEIGH])):
        jb, best = -1, -0.5
        for j in range(n + m_oth):
            if infl[j] > best:
                jb, best = j, infl[j]
        if jb < 0:
            break
        social += turn[jb]
        if q == 0:
            lead_speed = nspd[jb]
        infl[jb] = -1.0
    wall, fw, n_wall = wall_turn(kind, geo, x, y, ph, prm[G_WALL], prm[L_WALL])
    # draw the kick, redrawing it while it would cross a wall
    base, steer = ph, social + wall
    v_old = v0[r, i]
    noise_amp = prm[G_RAND] * max(1.0 - prm[ALPHA_W] * fw, 0.0)
    for it in range(ITER_MAX):
        if it == ITER_TANGENT:  # stuck: swim along the nearest wall instead
            t1, t2 = n_wall + 0.5 * np.pi, n_wall - 0.5 * np.pi
            base = t1 if abs(_wrap(t1 - ph)) < abs(_wrap(t2 - ph)) else t2
            steer = 0.0
        u = uniform(rng, r)
        v = -1.0
        if u < prm[P_MEM]:
            v = lead_speed if (u < prm[P_MEM] * prm[P_COPY] and lead_speed > 0) else v_old
        if not (0.0 < v <= prm[V_CUT]):
            v = _draw_speed(prm, rng, r)
        if it >= ITER_TANGENT:
            v *= 0.5 ** ((it - ITER_TANGENT) / 10.0)
        g2 = -np.log(uniform(rng, r) * uniform(rng, r)) / 2.0
        tt = prm[TAU_MIN] + max(prm[TAU_MEAN] - prm[TAU_MIN], 0.0) * g2
        phn = base + steer + noise_amp * _gauss(rng, r)
        ell = _glide(v, tt, tau0)
        if segment_inside(kind, geo, x, y, ell * np.cos(phn), ell * np.sin(phn), prm[MARGIN]):
            break
    else:
        v, phn, tt = 0.0, ph, prm[TAU_MIN]
    t0[r, i], px[r, i], py[r, i] = t, x, y
    phi[r, i], v0[r, i], tau[r, i] = _wrap(phn), v, tt


@njit(cache=True)
def advance(t0: np.ndarray, px: np.ndarray, py: np.ndarray, phi: np.ndarray, v0: np.ndarray,
            tau: np.ndarray, rng: np.ndarray, prm: np.ndarray, kind: int, geo: np.ndarray,
            oxy: np.ndarray, ov: np.ndarray, t_start: float, dt: float,
            out: np.ndarray) -> None:
    """Advance every replica by ``out.shape[0]`` frames from ``t_start``, in place.

    ``out[f, r, i]`` receives fish ``i``'s position at ``t_start + (f + 1) * dt``.
    """
    n_rep, n = t0.shape
    m_oth = oxy.shape[1]
    infl, turn, nspd = np.empty(n + m_oth), np.empty(n + m_oth), np.empty(n + m_oth)
    tau0 = prm[TAU0]
    for r in range(n_rep):
        for f in range(out.shape[0]):
            t_end = t_start + (f + 1) * dt
            while True:
                i_next, t_next = -1, np.inf
                for i in range(n):
                    tk = t0[r, i] + tau[r, i]
                    if tk < t_next:
                        i_next, t_next = i, tk
                if i_next < 0 or t_next > t_end:
                    break
                _kick(r, i_next, t_next, t0, px, py, phi, v0, tau, rng, prm, kind, geo,
                      oxy, ov, t_start, infl, turn, nspd)
            for i in range(n):
                s = _glide(v0[r, i], t_end - t0[r, i], tau0)
                out[f, r, i, 0] = px[r, i] + s * np.cos(phi[r, i])
                out[f, r, i, 1] = py[r, i] + s * np.sin(phi[r, i])
