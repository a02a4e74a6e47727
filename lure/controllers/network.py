"""Numba kernels of the two controllers, for one individual (fused into rollouts) or
a whole population at once (``step_batch``).

Genome layouts (flat float64 vectors; "T" means stored transposed so the inner loops
run over contiguous memory):

- MLP, ``H`` hidden tanh units: ``W1T (n_in, H) | b1 (H) | W2 (2, H) | b2 (2)``;
  ``y = tanh(W2 tanh(W1 x + b1) + b2)``.
- ESN, ``R`` reservoir units, fixed reservoir ``Wres`` (not in the genome), leak ``a``:
  ``WinT (n_in, R) | WfbT (2, R) | Wout (2, R) | Woo (2, 2) | bout (2)``;
  ``r <- (1 - a) r + a tanh(Win x + Wres r + Wfb y_prev)``,
  ``y = tanh(Wout r + Woo y_prev + bout)``.

Arithmetic is float32 (weights are cast once per rollout with ``as_weights``): twice
the SIMD width of float64, and far more precision than evolved weights carry. ``tanh``
is a rational minimax approximation (Eigen's) that vectorises; its absolute error is
below 1e-6 against ``numpy.tanh``.
"""

from __future__ import annotations

import numpy as np

from ..jit import kernel

MLP, ESN = 0, 1
N_OUT = 2
WEIGHT_DTYPE = np.float32


def as_weights(a: np.ndarray) -> np.ndarray:
    """The contiguous float32 copy the kernels compute with."""
    return np.ascontiguousarray(a, dtype=WEIGHT_DTYPE)


def n_params(kind: int, n_in: int, n_hidden: int) -> int:
    if kind == MLP:
        return n_in * n_hidden + n_hidden + N_OUT * n_hidden + N_OUT
    return n_in * n_hidden + N_OUT * n_hidden + N_OUT * n_hidden + N_OUT * N_OUT + N_OUT


@kernel(inline=True)
def fast_tanh(x):
    x = min(max(x, np.float32(-7.90531110763549805)), np.float32(7.90531110763549805))
    x2 = x * x
    p = x2 * np.float32(-2.76076847742355e-16) + np.float32(2.00018790482477e-13)
    p = x2 * p + np.float32(-8.60467152213735e-11)
    p = x2 * p + np.float32(5.12229709037114e-08)
    p = x2 * p + np.float32(1.48572235717979e-05)
    p = x2 * p + np.float32(6.37261928875436e-04)
    p = x2 * p + np.float32(4.89352455891786e-03)
    p = x * p
    q = x2 * np.float32(1.19825839466702e-06) + np.float32(1.18534705686654e-04)
    q = x2 * q + np.float32(2.26843463243900e-03)
    q = x2 * q + np.float32(4.89352518554385e-03)
    return p / q


@kernel()
def mlp_step(g: np.ndarray, n_in: int, hdim: int, x: np.ndarray, h: np.ndarray,
             y: np.ndarray) -> None:
    b1 = n_in * hdim
    for k in range(hdim):
        h[k] = g[b1 + k]
    for i in range(n_in):
        xi = np.float32(x[i])
        base = i * hdim
        for k in range(hdim):
            h[k] += xi * g[base + k]
    for k in range(hdim):
        h[k] = fast_tanh(h[k])
    w2 = b1 + hdim
    b2 = w2 + N_OUT * hdim
    for o in range(N_OUT):
        acc = np.float32(g[b2 + o])
        base = w2 + o * hdim
        for k in range(hdim):
            acc += g[base + k] * h[k]
        y[o] = fast_tanh(acc)


@kernel()
def esn_step(g: np.ndarray, n_in: int, rdim: int, x: np.ndarray, wres_t: np.ndarray,
             leak: float, r: np.ndarray, pre: np.ndarray, y: np.ndarray) -> None:
    """Advance the reservoir ``r`` and overwrite ``y`` (which holds y_prev on entry)."""
    for k in range(rdim):
        pre[k] = 0.0
    for i in range(n_in):
        xi = np.float32(x[i])
        base = i * rdim
        for k in range(rdim):
            pre[k] += xi * g[base + k]
    fb = n_in * rdim
    for o in range(N_OUT):
        yo = np.float32(y[o])
        base = fb + o * rdim
        for k in range(rdim):
            pre[k] += yo * g[base + k]
    for j in range(rdim):
        rj = r[j]
        for k in range(rdim):
            pre[k] += rj * wres_t[j, k]
    a = np.float32(leak)
    for k in range(rdim):
        r[k] = (np.float32(1.0) - a) * r[k] + a * fast_tanh(pre[k])
    wout = fb + N_OUT * rdim
    woo = wout + N_OUT * rdim
    bout = woo + N_OUT * N_OUT
    y0, y1 = np.float32(y[0]), np.float32(y[1])
    for o in range(N_OUT):
        acc = g[bout + o] + g[woo + 2 * o] * y0 + g[woo + 2 * o + 1] * y1
        base = wout + o * rdim
        for k in range(rdim):
            acc += g[base + k] * r[k]
        y[o] = fast_tanh(acc)


@kernel(inline=True)
def step(kind: int, g: np.ndarray, n_in: int, hdim: int, x: np.ndarray, wres_t: np.ndarray,
         leak: float, r: np.ndarray, buf: np.ndarray, y: np.ndarray) -> None:
    """One controller step; ``r`` is the recurrent state (unused by the MLP)."""
    if kind == MLP:
        mlp_step(g, n_in, hdim, x, buf, y)
    else:
        esn_step(g, n_in, hdim, x, wres_t, leak, r, buf, y)


@kernel()
def step_batch(kind: int, genomes: np.ndarray, n_in: int, hdim: int, x: np.ndarray,
               wres_t: np.ndarray, leak: float, r: np.ndarray, y: np.ndarray) -> None:
    """One step for a population: ``x`` (P, n_in), ``r`` (P, hdim), ``y`` (P, 2) in place.

    ``genomes``, ``wres_t`` and ``r`` are float32 (``as_weights``).
    """
    for i in range(genomes.shape[0]):
        buf = np.empty(hdim, dtype=np.float32)
        step(kind, genomes[i], n_in, hdim, x[i], wres_t, leak, r[i], buf, y[i])
