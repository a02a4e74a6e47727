"""Shared numba settings: the fast-math flags that keep results reproducible.

Only ``nsz`` is kept. Left out: ``nnan``/``ninf`` (the kernels test for missing data with
``x != x``), and ``contract``, ``reassoc``, ``arcp``, ``afn``: with them LLVM fuses
multiply-adds, reorders sums and approximates differently in a kernel compiled in this
process and the same kernel loaded from numba's cache (measured: paths differing by
1e-16..3e-8, which a closed loop amplifies into different scores), so worker processes
would not reproduce the main process. Where a kernel wants fused multiply-adds it asks
for them explicitly with ``fma`` (one rounding, defined by IEEE 754, the same bits on
every machine), and its sums run in an order written in the code. ``error_model="numpy"``
drops Python's division checks.
"""

from __future__ import annotations

import hashlib
from pathlib import Path

from llvmlite import ir
from numba import njit, types
from numba.core import cgutils
from numba.extending import intrinsic

FASTMATH = {"nsz"}
OPTIONS = {"cache": True, "fastmath": FASTMATH, "error_model": "numpy"}


def _sources_stamp() -> str:
    """A hash of every source file of the package. numba's cache checks only the stamp
    of the file defining a kernel, so an edited helper inlined from another file would
    leave stale machine code; naming each cache after this hash rules that out."""
    h = hashlib.sha1()
    for f in sorted(Path(__file__).parent.rglob("*.py")):
        h.update(f.read_bytes())
    return h.hexdigest()[:10]


STAMP = _sources_stamp()


def kernel(parallel: bool = False, inline: bool = False):
    """``numba.njit`` with the project's options, cached under a name that changes with
    any source file of the package."""
    jit = njit(parallel=parallel, inline="always" if inline else "never", **OPTIONS)

    def wrap(fn):
        fn.__qualname__ = f"{fn.__qualname__}__{STAMP}"
        return jit(fn)

    return wrap


@intrinsic
def fma(typingctx, a, b, c):
    """``a * b + c`` rounded once (``llvm.fma``; vectorised inside loops). All three
    arguments must have the same float type."""
    if not (a == b == c and isinstance(a, types.Float)):
        return None

    def codegen(context, builder, signature, args):
        ty = context.get_value_type(a)
        name = "llvm.fma.f32" if a.bitwidth == 32 else "llvm.fma.f64"
        fn = cgutils.get_or_insert_function(builder.module, ir.FunctionType(ty, [ty] * 3), name)
        return builder.call(fn, args)

    return a(a, b, c), codegen
