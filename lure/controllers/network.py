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
below 1e-6 against ``numpy.tanh``. Every sum runs in an order fixed by the code (input
rows one after another, output layers by a pairwise tree), never one the compiler picks,
so a controller gives the same bits in every process, compiled or loaded from cache.
"""

from __future__ import annotations

import numpy as np

from ..jit import fma, kernel

MLP, ESN = 0, 1
N_OUT = 2
WEIGHT_DTYPE = np.float32


def as_weights(a: np.ndarray) -> np.ndarray:
    """The contiguous float32 copy the kernels compute with."""
    return np.ascontiguousarray(a, dtype=WEIGHT_DTYPE)


@kernel(inline=True)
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


@kernel(inline=True)
def scratch_size(hdim: int) -> int:
    """Length of the float32 scratch buffer of one controller: ``hdim`` activations and
    two output-product buffers padded to a power of two (their tails stay zero)."""
    pad = 8
    while pad < hdim:
        pad *= 2
    return hdim + 2 * pad


@kernel(inline=True)
def accumulate(acc: np.ndarray, w: np.ndarray, off: int, x: np.ndarray, n: int,
               width: int) -> None:
    """``acc[k] += sum_j x[j] * w[off + j * width + k]`` for ``j < n``, ``k < width``.

    Rows are added one after another, in order, each as a fused multiply-add, three per
    pass over ``acc`` (a third of the loads and stores of one pass per row).
    """
    j = 0
    while j + 3 <= n:
        x0, x1, x2 = np.float32(x[j]), np.float32(x[j + 1]), np.float32(x[j + 2])
        o0 = off + j * width
        o1 = o0 + width
        o2 = o1 + width
        for k in range(width):
            acc[k] = fma(x2, w[o2 + k], fma(x1, w[o1 + k], fma(x0, w[o0 + k], acc[k])))
        j += 3
    while j < n:
        x0 = np.float32(x[j])
        o0 = off + j * width
        for k in range(width):
            acc[k] = fma(x0, w[o0 + k], acc[k])
        j += 1


@kernel(inline=True)
def tree_sums(p: np.ndarray, q: np.ndarray, n: int) -> tuple[np.float32, np.float32]:
    """Sums of ``p[:n]`` and ``q[:n]`` (``n`` a power of two >= 8) by pairwise halving in
    place down to eight lanes, then a fixed tree: an order that vectorises without letting
    the compiler reassociate."""
    w = n // 2
    while w >= 8:
        for k in range(w):
            p[k] += p[k + w]
            q[k] += q[k + w]
        w //= 2
    return (((p[0] + p[4]) + (p[2] + p[6])) + ((p[1] + p[5]) + (p[3] + p[7])),
            ((q[0] + q[4]) + (q[2] + q[6])) + ((q[1] + q[5]) + (q[3] + q[7])))


@kernel(inline=True)
def mlp_step(g: np.ndarray, n_in: int, hdim: int, x: np.ndarray, buf: np.ndarray,
             y: np.ndarray) -> None:
    """Overwrite ``y``; ``buf`` is float32 of ``scratch_size(hdim)``, zeroed once."""
    b1 = n_in * hdim
    w2 = b1 + hdim
    b2 = w2 + N_OUT * hdim
    pad = (buf.shape[0] - hdim) // 2
    h, p, q = buf[:hdim], buf[hdim:hdim + pad], buf[hdim + pad:]
    for k in range(hdim):
        h[k] = g[b1 + k]
    accumulate(h, g, 0, x, n_in, hdim)
    for k in range(hdim):
        t = fast_tanh(h[k])
        p[k] = g[w2 + k] * t
        q[k] = g[w2 + hdim + k] * t
    s0, s1 = tree_sums(p, q, pad)
    y[0] = fast_tanh(g[b2] + s0)
    y[1] = fast_tanh(g[b2 + 1] + s1)


@kernel(inline=True)
def esn_step(g: np.ndarray, n_in: int, rdim: int, x: np.ndarray, wres: np.ndarray,
             leak: float, r: np.ndarray, buf: np.ndarray, y: np.ndarray) -> None:
    """Advance the reservoir ``r`` and overwrite ``y`` (which holds y_prev on entry);
    ``wres`` is the transposed reservoir flattened, ``buf`` as in ``mlp_step``."""
    fb = n_in * rdim
    wout = fb + N_OUT * rdim
    woo = wout + N_OUT * rdim
    bout = woo + N_OUT * N_OUT
    pad = (buf.shape[0] - rdim) // 2
    pre, p, q = buf[:rdim], buf[rdim:rdim + pad], buf[rdim + pad:]
    for k in range(rdim):
        pre[k] = 0.0
    accumulate(pre, g, 0, x, n_in, rdim)
    accumulate(pre, g, fb, y, N_OUT, rdim)
    accumulate(pre, wres, 0, r, rdim, rdim)
    a = np.float32(leak)
    for k in range(rdim):
        rk = (np.float32(1.0) - a) * r[k] + a * fast_tanh(pre[k])
        r[k] = rk
        p[k] = g[wout + k] * rk
        q[k] = g[wout + rdim + k] * rk
    y0, y1 = np.float32(y[0]), np.float32(y[1])
    s0, s1 = tree_sums(p, q, pad)
    y[0] = fast_tanh((g[bout] + g[woo] * y0 + g[woo + 1] * y1) + s0)
    y[1] = fast_tanh((g[bout + 1] + g[woo + 2] * y0 + g[woo + 3] * y1) + s1)


@kernel(inline=True)
def step(kind: int, g: np.ndarray, n_in: int, hdim: int, x: np.ndarray, wres: np.ndarray,
         leak: float, r: np.ndarray, buf: np.ndarray, y: np.ndarray) -> None:
    """One controller step; ``r`` is the recurrent state (unused by the MLP), ``wres``
    the flattened transposed reservoir, ``buf`` as in ``mlp_step``."""
    if kind == MLP:
        mlp_step(g, n_in, hdim, x, buf, y)
    else:
        esn_step(g, n_in, hdim, x, wres, leak, r, buf, y)


@kernel()
def step_batch(kind: int, genomes: np.ndarray, n_in: int, hdim: int, x: np.ndarray,
               wres_t: np.ndarray, leak: float, r: np.ndarray, y: np.ndarray) -> None:
    """One step for a population: ``x`` (P, n_in), ``r`` (P, hdim), ``y`` (P, 2) in place.

    ``genomes``, ``wres_t`` and ``r`` are float32 (``as_weights``).
    """
    if genomes.shape[1] != n_params(kind, n_in, hdim) or x.shape[1] != n_in:
        raise ValueError("genome length or input count does not match the architecture")
    wres = wres_t.reshape(-1)
    buf = np.zeros(scratch_size(hdim), dtype=np.float32)
    for i in range(genomes.shape[0]):
        step(kind, genomes[i], n_in, hdim, x[i], wres, leak, r[i], buf, y[i])
