"""Shared numba settings: fast maths that still honours NaN and infinity.

``nnan``/``ninf`` are left out of the fast-math flags because the kernels test for
missing data with ``x != x``; ``error_model="numpy"`` drops Python's division checks.
"""

from __future__ import annotations

from numba import njit

FASTMATH = {"nsz", "arcp", "contract", "afn", "reassoc"}
OPTIONS = {"cache": True, "fastmath": FASTMATH, "error_model": "numpy"}


def kernel(parallel: bool = False, inline: bool = False):
    """``numba.njit`` with the project's options."""
    return njit(parallel=parallel, inline="always" if inline else "never", **OPTIONS)
