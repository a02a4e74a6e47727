"""Shared numba settings: the fast-math flags that keep results reproducible.

Only ``nsz`` is kept. Left out: ``nnan``/``ninf`` (the kernels test for missing data with
``x != x``), and ``contract``, ``reassoc``, ``arcp``, ``afn``: with them LLVM fuses
multiply-adds, reorders sums and approximates differently in a kernel compiled in this
process and the same kernel loaded from numba's cache (measured: paths differing by
1e-16..3e-8, which a closed loop amplifies into different scores), so worker processes
would not reproduce the main process. Reproducibility across executors costs about a
third of the kinematic throughput. ``error_model="numpy"``
drops Python's division checks.
"""

from __future__ import annotations

from numba import njit

FASTMATH = {"nsz"}
OPTIONS = {"cache": True, "fastmath": FASTMATH, "error_model": "numpy"}


def kernel(parallel: bool = False, inline: bool = False):
    """``numba.njit`` with the project's options."""
    return njit(parallel=parallel, inline="always" if inline else "never", **OPTIONS)
