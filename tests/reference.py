"""Plain per-sample numpy implementations the fused kernels are checked against."""

import numpy as np


def perceive(p, heading, v, v_prev, w, w_prev, others, others_heading, arena, norm):
    c, s = np.cos(heading), np.sin(heading)
    rows = []
    for q, h in zip(others, others_heading, strict=True):
        if not np.all(np.isfinite(q)):
            rows.append((np.inf, [0.0, 0.0, 1.0, 0.0, 0.0]))
            continue
        d = np.linalg.norm(q - p)
        a = np.arctan2(q[1] - p[1], q[0] - p[0]) - heading
        al = [np.cos(h - heading), np.sin(h - heading)] if np.isfinite(h) else [0.0, 0.0]
        rows.append((d, [np.cos(a), np.sin(a), d / norm.distance, *al]))
    rows.sort(key=lambda r: r[0])
    x = [v for _, r in rows for v in r]
    dw = float(arena.wall_distance(p))
    n = arena.wall_direction(p)
    x += [n[0] * c + n[1] * s, n[1] * c - n[0] * s, dw / norm.wall]
    x += [v / norm.speed, v_prev / norm.speed, w / norm.angular_speed,
          w_prev / norm.angular_speed]
    return np.array(x)


def mlp(weights, x):
    h = np.tanh(weights["W1"] @ x + weights["b1"])
    return np.tanh(weights["W2"] @ h + weights["b2"])


def esn(weights, wres, leak, x, r, y_prev):
    pre = weights["Win"] @ x + wres @ r + weights["Wfb"] @ y_prev
    r = (1 - leak) * r + leak * np.tanh(pre)
    y = np.tanh(weights["Wout"] @ r + weights["Woo"] @ y_prev + weights["bout"])
    return r, y
